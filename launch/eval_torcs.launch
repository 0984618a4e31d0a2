<!-- Runs a checkpoint's subpolicies and their aggregate for 5000 steps without noise on Aalborg, CG1
     and CG2 (on past the first lap; leaving the track ends a drive) and prints Tables 4-6 as
     Markdown (and JSON into `out`).
     roslaunch bamddpg eval_torcs.launch checkpoint:=FILE out:=DIR -->
<launch>
  <arg name="checkpoint" default="$(find bamddpg)/policies/aalborg_actors.ckpt" doc="the actors to evaluate"/>
  <!-- A checkpoint that stores its policy (every one a run writes) drives with it: brake_mapping
       and the settings' gearbox, pedals and observation are then for older files. -->
  <arg name="brake_mapping" default="" doc="for a checkpoint that stores no policy: how the brake output becomes the pedal, positive_part or affine (empty: the settings', positive_part in torcs_policy.yaml)"/>
  <arg name="settings" default="" doc="a YAML file of settings over the defaults: for a checkpoint that stores no policy, the one it trained with (its gearbox); for any, its track_angles, which the bridge asks for unless the checkpoint stores them"/>
  <arg name="out" default="" doc="directory for table4.md/json (empty: print only)"/>
  <arg name="port" default="3001" doc="UDP port of the races"/>
  <arg name="tracks" default="[road/aalborg, road/g-track-1, road/g-track-2]" doc="the tracks to drive, a YAML list"/>
  <arg name="steps" default="5000" doc="control steps per drive (0.08 s each): Tables 4-6's 5000, or a drive's time limit"/>
  <arg name="laps" default="0" doc="each drive ends after this many laps (0: it drives all the steps)"/>
  <!-- 5000 steps (400 s of simulated time) never run out of a 15-lap race -->
  <include file="$(find bamddpg)/launch/torcs_env.launch">
    <arg name="port" value="$(arg port)"/><arg name="laps" value="15"/><arg name="settings" value="$(arg settings)"/>
    <arg name="policy_checkpoint" value="$(arg checkpoint)"/>
  </include>
  <node pkg="bamddpg" type="evaluator_node" name="evaluator" output="screen" required="true">
    <rosparam command="load" file="$(find bamddpg)/config/train_torcs.yaml"/>
    <rosparam command="load" file="$(find bamddpg)/config/torcs_policy.yaml"/>
    <rosparam if="$(eval arg('settings') != '')" command="load" file="$(arg settings)"/>
    <param name="checkpoint" value="$(arg checkpoint)"/>
    <param name="output_dir" value="$(arg out)"/>
    <rosparam param="eval_tracks" subst_value="true">$(arg tracks)</rosparam>
    <param name="eval_steps" value="$(arg steps)"/>
    <param name="eval_laps" value="$(arg laps)"/>
    <param if="$(eval arg('brake_mapping') != '')" name="brake_mapping" value="$(arg brake_mapping)"/>
  </node>
</launch>
