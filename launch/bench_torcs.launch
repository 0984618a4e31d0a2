<!-- The TORCS loop through ROS, timed: a headless race (many laps, so it does not end), the bridge
     in sync mode, and either a constant policy (policy:=constant) or torcs_inference_node on a
     checkpoint (policy:=FILE) answering every packet. torcs_loop_bench prints packets per second
     and the bridge's packet-to-command latency.
     roslaunch bamddpg bench_torcs.launch policy:=constant seconds:=20 -->
<launch>
  <arg name="policy" default="constant"/>
  <arg name="seconds" default="20"/>
  <arg name="port" default="3091"/>
  <arg name="sync" default="true"/>
  <param name="/use_sim_time" value="false"/>
  <include file="$(find bamddpg)/launch/torcs_env.launch">
    <arg name="port" value="$(arg port)"/><arg name="laps" value="1000"/><arg name="sync" value="$(arg sync)"/>
  </include>
  <node unless="$(eval policy == 'constant')" pkg="bamddpg" type="torcs_inference_node" name="driver" ns="env0">
    <rosparam command="load" file="$(find bamddpg)/config/torcs_policy.yaml"/>
    <param name="checkpoint" value="$(arg policy)"/>
  </node>
  <node pkg="bamddpg" type="torcs_loop_bench" name="bench" ns="env0" output="screen" required="true">
    <param name="seconds" value="$(arg seconds)"/>
    <param name="warmup" value="2.0"/>
    <param name="answer" value="$(eval policy == 'constant')"/>
  </node>
</launch>
