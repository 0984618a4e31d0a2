<!-- Drives a TORCS car with a trained ensemble: a headless race, torcs_bridge_node and
     torcs_inference_node publishing the aggregated command (mean of the members' actions). The
     launch ends after `races` races, or when the car gets nowhere (config/torcs_driver.yaml).
     roslaunch bamddpg drive_torcs.launch checkpoint:=FILE track:=road/aalborg laps:=1 record:=false rviz:=false -->
<launch>
  <arg name="checkpoint" default="$(find bamddpg)/policies/aalborg_actors.ckpt" doc="the actors to drive (the shipped Aalborg policy by default)"/>
  <arg name="track" default="road/aalborg" doc="TORCS track, category/name"/>
  <arg name="laps" default="1" doc="laps of the race"/>
  <arg name="port" default="3001" doc="UDP port of the race"/>
  <arg name="record" default="false" doc="true: rosbag record the drive into out"/>
  <!-- A checkpoint that stores its policy (every one a run writes) drives with it: brake_mapping
       and the settings' gearbox, pedals and observation are then for older files. -->
  <arg name="brake_mapping" default="" doc="for a checkpoint that stores no policy: how the brake output becomes the pedal, positive_part or affine (empty: the settings', positive_part in torcs_policy.yaml)"/>
  <arg name="settings" default="" doc="a YAML file of settings over the defaults: for a checkpoint that stores no policy, the one it trained with (its gearbox); for any, its track_angles, which the bridge asks for unless the checkpoint stores them"/>
  <arg name="out" default="$(env HOME)/.ros/bamddpg_torcs" doc="directory of the bag"/>
  <arg name="give_up_after" default="" doc="s of simulated time without 2 m of progress that end the drive (empty: config/torcs_driver.yaml's 30; 0: never)"/>
  <arg name="use_sim_time" default="true" doc="run ROS time from the simulated clock"/>
  <arg name="rviz" default="false" doc="true: open rviz on the car, the track and its rays (rviz/torcs.rviz; Debian's rviz package)"/>
  <!-- A race runs many times faster than real time: one would be over before rviz is up. -->
  <arg name="races" default="$(eval '0' if arg('rviz') else '')" doc="races to drive (each of `laps` laps), then the launch ends (empty: config/torcs_driver.yaml's 1; 0: on and on, the default with rviz)"/>
  <arg name="diagnostics" default="true" doc="true: diagnostic_aggregator groups /diagnostics into /diagnostics_agg (config/diagnostics.yaml)"/>
  <param name="/use_sim_time" value="$(arg use_sim_time)"/>

  <include file="$(find bamddpg)/launch/torcs_env.launch">
    <arg name="track" value="$(arg track)"/>
    <arg name="laps" value="$(arg laps)"/>
    <arg name="port" value="$(arg port)"/>
    <arg name="publish_clock" value="$(arg use_sim_time)"/>
    <arg name="settings" value="$(arg settings)"/>
    <arg name="policy_checkpoint" value="$(arg checkpoint)"/>
  </include>
  <node pkg="bamddpg" type="torcs_inference_node" name="driver" ns="env0" output="screen" required="true">
    <rosparam command="load" file="$(find bamddpg)/config/torcs_policy.yaml"/>
    <rosparam command="load" file="$(find bamddpg)/config/torcs_driver.yaml"/>
    <rosparam if="$(eval arg('settings') != '')" command="load" file="$(arg settings)"/>
    <param name="checkpoint" value="$(arg checkpoint)"/>
    <param if="$(eval arg('give_up_after') != '')" name="give_up_after" value="$(arg give_up_after)"/>
    <param if="$(eval arg('races') != '')" name="races" value="$(arg races)"/>
    <param name="wait_for_recorder" value="$(arg record)"/>
    <param if="$(eval arg('brake_mapping') != '')" name="brake_mapping" value="$(arg brake_mapping)"/>
  </node>
  <include if="$(arg diagnostics)" file="$(find bamddpg)/launch/diagnostics.launch"/>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find bamddpg)/rviz/torcs.rviz"/>
  <include if="$(arg record)" file="$(find bamddpg)/launch/recorder.launch">
    <arg name="dir" value="$(arg out)"/><arg name="name" value="drive.bag"/>
    <arg name="topics" value="/env0/car_state /env0/car_command /env0/spread /diagnostics /clock"/>
  </include>
</launch>
