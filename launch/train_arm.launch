<!-- Trains BAMDDPG on the arm over ROS, then prints Table 1.
     roslaunch bamddpg train_arm.launch members:=3 episodes:=500 envs:=1 seed:=1 record:=false out:=DIR
     envs:=1: the members take turns; envs:=members (up to 4): member k drives env k. -->
<launch>
  <arg name="members" default="3" doc="ensemble members N"/>
  <arg name="episodes" default="500" doc="training episodes"/>
  <arg name="envs" default="1" doc="1: members take turns; N = members: member k drives env k"/>
  <arg name="seed" default="1" doc="seed of the whole run"/>
  <arg name="record" default="false" doc="true: rosbag record the run into out"/>
  <arg name="out" default="$(env HOME)/.ros/bamddpg_arm" doc="run directory (learning curve, checkpoints, tables)"/>
  <arg name="eval_episodes" default="100" doc="Table 1 episodes after training (0: none)"/>
  <arg name="use_sim_time" default="true" doc="run ROS time from the simulated clock"/>
  <arg name="resume" default="false" doc="go on from out's last checkpoint (run.ckpt) instead of starting"/>
  <arg name="force" default="false" doc="start over in an out that holds a run (else the trainer refuses)"/>
  <arg name="accept_changed_settings" default="false" doc="resume:=true with settings other than the run's settings.yaml: go on with them (else refused)"/>
  <arg name="publish_transitions" default="$(arg record)" doc="publish every transition (for rosbag)"/>
  <arg name="diagnostics" default="true" doc="true: diagnostic_aggregator groups /diagnostics into /diagnostics_agg (config/diagnostics.yaml)"/>

  <param name="/use_sim_time" value="$(arg use_sim_time)"/>

  <include file="$(find bamddpg)/launch/arm_env.launch"><arg name="ns" value="env0"/></include>
  <include file="$(find bamddpg)/launch/arm_env.launch" if="$(eval int(arg('envs')) > 1)">
    <arg name="ns" value="env1"/><arg name="publish_clock" value="false"/>
  </include>
  <include file="$(find bamddpg)/launch/arm_env.launch" if="$(eval int(arg('envs')) > 2)">
    <arg name="ns" value="env2"/><arg name="publish_clock" value="false"/>
  </include>
  <include file="$(find bamddpg)/launch/arm_env.launch" if="$(eval int(arg('envs')) > 3)">
    <arg name="ns" value="env3"/><arg name="publish_clock" value="false"/>
  </include>

  <node pkg="bamddpg" type="trainer_node" name="trainer" output="screen" required="true">
    <rosparam command="load" file="$(find bamddpg)/config/train_arm.yaml"/>
    <param name="members" value="$(arg members)"/>
    <param name="episodes" value="$(arg episodes)"/>
    <param name="envs" value="$(arg envs)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="eval_episodes" value="$(arg eval_episodes)"/>
    <param name="output_dir" value="$(arg out)"/>
    <param name="resume" value="$(arg resume)"/>
    <param name="force" value="$(arg force)"/>
    <param name="accept_changed_settings" value="$(arg accept_changed_settings)"/>
    <param name="publish_transitions" value="$(arg publish_transitions)"/>
    <param name="wait_for_recorder" value="$(arg record)"/>
  </node>

  <include if="$(arg record)" file="$(find bamddpg)/launch/recorder.launch">
    <arg name="dir" value="$(arg out)"/><arg name="name" value="arm.bag"/>
    <arg name="topics" value="-e '/env[0-9]+/(observation|command|joint_states|transition)|/trainer/episode|/tf|/tf_static|/clock'"/>
  </include>
  <include if="$(arg diagnostics)" file="$(find bamddpg)/launch/diagnostics.launch"/>
</launch>
