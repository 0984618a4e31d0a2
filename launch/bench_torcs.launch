<!-- The TORCS loop through ROS, timed: a headless race (many laps, so it does not end), the bridge
     in sync mode, and one of: a constant policy (policy:=constant), torcs_inference_node on a
     checkpoint (policy:=FILE), or trainer_node learning from scratch with config/train_torcs.yaml
     (policy:=train; it restarts the race every episode and updates 3 members every step).
     torcs_loop_bench prints packets per second (4 packets make a control step) and the bridge's
     packet-to-command latency.
     roslaunch bamddpg bench_torcs.launch policy:=constant seconds:=20 -->
<launch>
  <arg name="policy" default="constant" doc="constant (a fixed command), or train (trainer_node learning)"/>
  <arg name="seconds" default="20" doc="measuring time after the warm-up"/>
  <!-- training: past the first 1000 transitions, when the updates begin -->
  <arg name="warmup" default="$(eval 15.0 if policy == 'train' else 2.0)" doc="s before measuring (training: past the first 1000 transitions, when updates begin)"/>
  <arg name="port" default="3091" doc="UDP port of the benchmark race"/>
  <arg name="sync" default="true" doc="true: the bridge waits for every command"/>
  <param name="/use_sim_time" value="false"/>
  <include file="$(find bamddpg)/launch/torcs_env.launch">
    <arg name="port" value="$(arg port)"/><arg name="laps" value="1000"/><arg name="sync" value="$(arg sync)"/>
  </include>
  <node if="$(eval policy not in ('constant', 'train'))" pkg="bamddpg" type="torcs_inference_node" name="driver"
        ns="env0">
    <rosparam command="load" file="$(find bamddpg)/config/torcs_policy.yaml"/>
    <rosparam command="load" file="$(find bamddpg)/config/torcs_driver.yaml"/>
    <param name="checkpoint" value="$(arg policy)"/>
    <!-- a benchmark drives until it is stopped -->
    <param name="races" value="0"/>
    <param name="give_up_after" value="0"/>
  </node>
  <node if="$(eval policy == 'train')" pkg="bamddpg" type="trainer_node" name="trainer" output="screen">
    <rosparam command="load" file="$(find bamddpg)/config/train_torcs.yaml"/>
    <rosparam command="load" file="$(find bamddpg)/config/torcs_policy.yaml"/>
    <param name="episodes" value="100000"/>
    <param name="check_every" value="0"/>
    <param name="output_dir" value="/tmp/bamddpg_bench_trainer"/>
    <param name="force" value="true"/>  <!-- the directory of the previous run is reused -->
    <rosparam param="eval_tracks">[]</rosparam>
  </node>
  <node pkg="bamddpg" type="torcs_loop_bench" name="bench" ns="env0" output="screen" required="true">
    <param name="seconds" value="$(arg seconds)"/>
    <param name="warmup" value="$(arg warmup)"/>
    <param name="answer" value="$(eval policy == 'constant')"/>
  </node>
</launch>
