<!-- Watches a trained ensemble drive the arm in real time (10 Hz):
     roslaunch bamddpg view_arm.launch checkpoint:=DIR/ensemble.ckpt rviz:=true
     (rviz comes from Debian's `rviz` package, which the set-up script does not install.) -->
<launch>
  <arg name="checkpoint" doc="the ensemble checkpoint to drive the arm (required)"/>
  <arg name="rviz" default="false" doc="true: open rviz on the arm"/>
  <arg name="diagnostics" default="true" doc="true: diagnostic_aggregator groups /diagnostics into /diagnostics_agg (config/diagnostics.yaml)"/>
  <param name="/use_sim_time" value="false"/>
  <include file="$(find bamddpg)/launch/arm_env.launch">
    <arg name="real_time" value="true"/>
    <arg name="publish_link_tf" value="false"/>
    <arg name="publish_clock" value="false"/>
    <arg name="frame_prefix" value=""/>  <!-- robot_state_publisher names the links without one -->
  </include>
  <group ns="env0">
    <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher"/>
    <node pkg="bamddpg" type="inference_node" name="inference" output="screen" required="true">
      <param name="checkpoint" value="$(arg checkpoint)"/>
    </node>
  </group>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find bamddpg)/rviz/arm.rviz"/>
  <include if="$(arg diagnostics)" file="$(find bamddpg)/launch/diagnostics.launch"/>
</launch>
