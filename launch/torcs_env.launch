<!-- One TORCS environment in namespace `ns`: torcs_bridge_node, which starts a headless TORCS race
     on `port` (3001 + index), the next one loading on `port` + 100, and bridges its car to
     car_state (and car_step) / car_command. Also the launch file
     for a remote worker machine: see torcs_worker.launch. -->
<launch>
  <arg name="ns" default="env0" doc="namespace of this environment (env0, env1, ...); also its frames prefix"/>
  <arg name="port" default="3001" doc="UDP port of its races (3001 + index)"/>
  <arg name="track" default="road/aalborg" doc="TORCS track, category/name"/>
  <arg name="laps" default="1" doc="laps of each race"/>
  <arg name="sync" default="true" doc="true: wait for the command of every packet (training); false: answer window"/>
  <arg name="publish_clock" default="false" doc="publish /clock from the simulated time"/>
  <arg name="driver_dir" default="" doc="directory of bamddpg_scr.so (empty: the one built beside the nodes)"/>  <!-- empty: the bamddpg_scr.so built beside the nodes -->
  <!-- the next race loads on this port while one is driven (0: none) -->
  <arg name="spare_port" default="$(eval int(arg('port')) + 100)" doc="the next race loads on this port while one is driven (0: none)"/>
  <arg name="node" default="true" doc="true: start torcs_bridge_node; false: only its parameters, for a bridge in trainer_node (bridges_in_trainer)"/>
  <arg name="settings" default="" doc="the policy's settings file (its track_angles, the sensors the bridge asks for; empty: torcs_policy.yaml's)"/>
  <arg name="policy_checkpoint" default="" doc="the actors file the bridge's car is driven with: the bridge asks for the track_angles its stored policy has, over the settings' (empty: the settings')"/>
  <!-- The bridge's parameters, where torcs_bridge_node (and a bridge hosted by trainer_node) reads them. -->
  <group ns="$(arg ns)/torcs_bridge">
    <rosparam command="load" file="$(find bamddpg)/config/torcs_bridge.yaml"/>
    <!-- The track sensors' angles are the policy's (its track_angles): the bridge reads only those of these two. -->
    <rosparam command="load" file="$(find bamddpg)/config/torcs_policy.yaml"/>
    <rosparam if="$(eval arg('settings') != '')" command="load" file="$(arg settings)"/>
    <param name="port" value="$(arg port)"/>
    <param name="track" value="$(arg track)"/>
    <param name="laps" value="$(arg laps)"/>
    <param name="sync" value="$(arg sync)"/>
    <param name="publish_clock" value="$(arg publish_clock)"/>
    <param name="race_script" value="$(find bamddpg)/scripts/torcs_race.sh"/>
    <param name="driver_dir" value="$(arg driver_dir)"/>
    <param name="spare_port" value="$(arg spare_port)"/>
    <param name="policy_checkpoint" value="$(arg policy_checkpoint)"/>
    <!-- one car per namespace, so one pair of frames each -->
    <param name="odom_frame" value="$(arg ns)/odom"/>
    <param name="base_frame" value="$(arg ns)/base_link"/>
  </group>
  <group ns="$(arg ns)">
    <node if="$(arg node)" pkg="bamddpg" type="torcs_bridge_node" name="torcs_bridge" output="screen" required="true"/>
  </group>
</launch>
