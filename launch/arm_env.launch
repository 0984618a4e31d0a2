<!-- One arm environment in namespace `ns`: the URDF as robot_description and arm_sim_node. -->
<launch>
  <arg name="ns" default="env0" doc="namespace of this environment (env0, env1, ...)"/>
  <arg name="real_time" default="false" doc="true: step at the simulated rate (for watching); false: as fast as asked"/>
  <arg name="publish_link_tf" default="true" doc="publish the links in tf (robot_state_publisher-free)"/>
  <arg name="publish_clock" default="true" doc="publish /clock from the simulated time (one environment per launch does)"/>
  <arg name="frame_prefix" default="$(arg ns)/" doc="before every frame name, so several arms stay apart in tf (empty: base_link, ...)"/>
  <arg name="urdf" default="$(find bamddpg)/urdf/arm2d.urdf" doc="the arm URDF to simulate"/>
  <group ns="$(arg ns)">
    <param name="robot_description" textfile="$(arg urdf)"/>
    <node pkg="bamddpg" type="arm_sim_node" name="arm_sim" output="screen" required="true">
      <rosparam command="load" file="$(find bamddpg)/config/arm_sim.yaml"/>
      <param name="real_time" value="$(arg real_time)"/>
      <param name="publish_link_tf" value="$(arg publish_link_tf)"/>
      <param name="publish_clock" value="$(arg publish_clock)"/>
      <param name="frame_prefix" value="$(arg frame_prefix)"/>
    </node>
  </group>
</launch>
