<!-- Runs a checkpoint's subpolicies and their aggregate on the same arm episodes; prints Table 1.
     roslaunch bamddpg eval_arm.launch checkpoint:=DIR/ensemble.ckpt episodes:=100 -->
<launch>
  <arg name="checkpoint" doc="the ensemble checkpoint to evaluate (required)"/>
  <arg name="episodes" default="100" doc="evaluation episodes per policy"/>
  <arg name="seed" default="12345" doc="seed of the evaluation episodes"/>
  <arg name="out" default="" doc="directory for table1.md/json (empty: print only)"/>
  <include file="$(find bamddpg)/launch/arm_env.launch"><arg name="publish_clock" value="false"/></include>
  <node pkg="bamddpg" type="evaluator_node" name="evaluator" output="screen" required="true">
    <param name="task" value="arm"/>
    <param name="checkpoint" value="$(arg checkpoint)"/>
    <param name="eval_episodes" value="$(arg episodes)"/>
    <param name="eval_seed" value="$(arg seed)"/>
    <param name="step_timeout" value="5.0"/>
    <param name="output_dir" value="$(arg out)"/>
  </node>
</launch>
