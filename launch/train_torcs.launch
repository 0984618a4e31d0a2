<!-- Trains BAMDDPG on TORCS over ROS: one headless TORCS per environment, each behind a
     torcs_bridge_node, and trainer_node; then the Tables 4 / 6 laps on Aalborg, CG1 and CG2.
     roslaunch bamddpg train_torcs.launch track:=road/aalborg members:=3 episodes:=300 envs:=3
     track:=road/forza,road/street-1: the episodes take the tracks in turn (env k begins at the k-th).
     envs:=members (up to 3, the default): member k drives env k, on port port+k; envs:=1: the members take turns.
     remote_envs:=true starts no environment here: run torcs_worker.launch on other machines. -->
<launch>
  <arg name="track" default="" doc="TORCS track of the training races; a comma-separated list: the episodes take them in turn (empty: the settings', road/aalborg in train_torcs.yaml)"/>
  <!-- A bridge starts on its environment's first track; the trainer asks for every race's, so a
       bridge that starts on another than the settings' first only loads one race more. -->
  <arg name="first_track" value="$(eval arg('track').split(',')[0].strip() or 'road/aalborg')"/>
  <arg name="members" default="3" doc="ensemble members N"/>
  <arg name="episodes" default="" doc="training episodes (empty: the settings', 300 in train_torcs.yaml)"/>
  <arg name="envs" default="3" doc="N = members (up to 3): member k drives env k; 1: members take turns"/>
  <arg name="seed" default="1" doc="seed of the whole run"/>
  <arg name="record" default="false" doc="true: rosbag record the run into out"/>
  <arg name="out" default="$(env HOME)/.ros/bamddpg_torcs" doc="run directory (learning curve, lap checks, checkpoints, tables)"/>
  <arg name="evaluate" default="true" doc="after training: the Tables 4-6 drives on Aalborg, CG1, CG2"/>
  <arg name="use_sim_time" default="true" doc="run ROS time from the simulated clock"/>
  <arg name="resume" default="false" doc="go on from out's last checkpoint (run.ckpt) instead of starting"/>
  <arg name="force" default="false" doc="start over in an out that holds a run (else the trainer refuses)"/>
  <arg name="accept_changed_settings" default="false" doc="resume:=true with settings other than the run's settings.yaml: go on with them (else refused)"/>
  <arg name="remote_envs" default="false" doc="true: start no environment here (torcs_worker.launch on other machines)"/>
  <arg name="port" default="3001" doc="UDP port of env0; env k races on port + k"/>  <!-- env k races on port + k -->
  <!-- true: each environment's next race loads on port + k + 100 while one is driven -->
  <arg name="spare_races" default="true" doc="true: each environment's next race loads on port + k + 100 while one is driven"/>
  <arg name="settings" default="" doc="a YAML file of settings over the defaults: $(find bamddpg)/config/racing.yaml is the racing configuration"/>
  <!-- In one process the steps pass without sockets or roscpp's network thread (0.92 of in-process
       training's speed against 0.68 as nodes, docs/experiments/speed.md); a failing bridge ends the
       launch either way (its node is required). Remote workers' bridges run where their TORCS is. -->
  <arg name="bridges_in_trainer" default="$(eval not arg('remote_envs'))" doc="true (unless remote_envs): the bridges run inside trainer_node, steps pass within one process; false: torcs_bridge_node per environment"/>
  <arg name="diagnostics" default="true" doc="true: diagnostic_aggregator groups /diagnostics into /diagnostics_agg (config/diagnostics.yaml)"/>

  <param name="/use_sim_time" value="$(arg use_sim_time)"/>
  <group unless="$(arg remote_envs)">
    <!-- Training races run ten laps: the step limit ends an episode, not the race. -->
    <include file="$(find bamddpg)/launch/torcs_env.launch">
      <arg name="ns" value="env0"/><arg name="port" value="$(arg port)"/>
      <arg name="spare_port" value="$(eval (int(arg('port')) + 0 + 100) if arg('spare_races') else 0)"/><arg name="track" value="$(arg first_track)"/>
      <arg name="laps" value="10"/><arg name="settings" value="$(arg settings)"/><arg name="publish_clock" value="$(arg use_sim_time)"/>
      <arg name="node" value="$(eval not arg('bridges_in_trainer'))"/>
    </include>
    <include file="$(find bamddpg)/launch/torcs_env.launch" if="$(eval int(arg('envs')) > 1)">
      <arg name="ns" value="env1"/><arg name="port" value="$(eval int(arg('port')) + 1)"/>
      <arg name="spare_port" value="$(eval (int(arg('port')) + 1 + 100) if arg('spare_races') else 0)"/><arg name="track" value="$(arg first_track)"/>
      <arg name="laps" value="10"/><arg name="settings" value="$(arg settings)"/><arg name="node" value="$(eval not arg('bridges_in_trainer'))"/>
    </include>
    <include file="$(find bamddpg)/launch/torcs_env.launch" if="$(eval int(arg('envs')) > 2)">
      <arg name="ns" value="env2"/><arg name="port" value="$(eval int(arg('port')) + 2)"/>
      <arg name="spare_port" value="$(eval (int(arg('port')) + 2 + 100) if arg('spare_races') else 0)"/><arg name="track" value="$(arg first_track)"/>
      <arg name="laps" value="10"/><arg name="settings" value="$(arg settings)"/><arg name="node" value="$(eval not arg('bridges_in_trainer'))"/>
    </include>
  </group>

  <node pkg="bamddpg" type="trainer_node" name="trainer" output="screen" required="true">
    <rosparam command="load" file="$(find bamddpg)/config/train_torcs.yaml"/>
    <rosparam command="load" file="$(find bamddpg)/config/torcs_policy.yaml"/>
    <rosparam if="$(eval arg('settings') != '')" command="load" file="$(arg settings)"/>
    <param name="members" value="$(arg members)"/>
    <param if="$(eval arg('episodes') != '')" name="episodes" value="$(arg episodes)"/>
    <param name="envs" value="$(arg envs)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="output_dir" value="$(arg out)"/>
    <param name="resume" value="$(arg resume)"/>
    <param name="force" value="$(arg force)"/>
    <param name="accept_changed_settings" value="$(arg accept_changed_settings)"/>
    <param if="$(eval arg('track') != '')" name="track" value="$(arg track)"/>
    <param name="wait_for_recorder" value="$(arg record)"/>
    <param name="bridges_in_trainer" value="$(eval arg('bridges_in_trainer') and not arg('remote_envs'))"/>
    <rosparam param="eval_tracks" unless="$(arg evaluate)">[]</rosparam>
  </node>

  <include if="$(arg diagnostics)" file="$(find bamddpg)/launch/diagnostics.launch"/>
  <include if="$(arg record)" file="$(find bamddpg)/launch/recorder.launch">
    <arg name="dir" value="$(arg out)"/><arg name="name" value="torcs.bag"/>
    <arg name="topics" value="-e '/env[0-9]+/(car_state|car_step|car_command)|/trainer/episode|/diagnostics|/clock'"/>
  </include>
</launch>
