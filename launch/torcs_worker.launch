<!-- A TORCS environment for a trainer on another machine (one ROS master for all):
       trainer machine:  export ROS_IP=<its address>; roscore &
                         roslaunch bamddpg train_torcs.launch remote_envs:=true envs:=3 members:=3
       each worker k:    export ROS_MASTER_URI=http://<trainer machine>:11311 ROS_IP=<worker address>
                         roslaunch bamddpg torcs_worker.launch index:=k
     The worker runs its own headless TORCS and bridge in namespace env<k>; only ROS topics cross
     the network (the SCR link stays on the worker's loopback). Worker 0 publishes /clock. -->
<launch>
  <arg name="index" default="0" doc="environment index k: namespace envk, port base_port + k"/>
  <arg name="base_port" default="3001" doc="UDP port of env0's races; env k races on base_port + k (its spare on + 100)"/>
  <arg name="track" default="road/aalborg" doc="TORCS track, category/name"/>
  <arg name="laps" default="10" doc="laps of each race"/>
  <arg name="settings" default="" doc="the trainer's settings file, for its track_angles (empty: torcs_policy.yaml's)"/>
  <include file="$(find bamddpg)/launch/torcs_env.launch">
    <arg name="ns" value="env$(arg index)"/>
    <arg name="port" value="$(eval int(arg('base_port')) + int(arg('index')))"/>
    <arg name="track" value="$(arg track)"/>
    <arg name="laps" value="$(arg laps)"/>
    <arg name="publish_clock" value="$(eval int(arg('index')) == 0)"/>
    <arg name="settings" value="$(arg settings)"/>
  </include>
</launch>
