<!-- Runs a checkpoint's subpolicies and their aggregate for one lap (or max_steps) of Aalborg, CG1
     and CG2 and prints Tables 4 / 6 as Markdown (and JSON into `out`).
     roslaunch bamddpg eval_torcs.launch checkpoint:=FILE out:=DIR -->
<launch>
  <arg name="checkpoint" default="$(find bamddpg)/policies/aalborg_actors.ckpt"/>
  <arg name="out" default=""/>
  <arg name="port" default="3001"/>
  <include file="$(find bamddpg)/launch/torcs_env.launch"><arg name="port" value="$(arg port)"/></include>
  <node pkg="bamddpg" type="evaluator_node" name="evaluator" output="screen" required="true">
    <rosparam command="load" file="$(find bamddpg)/config/train_torcs.yaml"/>
    <rosparam command="load" file="$(find bamddpg)/config/torcs_policy.yaml"/>
    <param name="checkpoint" value="$(arg checkpoint)"/>
    <param name="output_dir" value="$(arg out)"/>
  </node>
</launch>
