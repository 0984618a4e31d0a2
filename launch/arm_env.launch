<!-- One arm environment in namespace `ns`: the URDF as robot_description and arm_sim_node. -->
<launch>
  <arg name="ns" default="env0"/>
  <arg name="real_time" default="false"/>
  <arg name="publish_link_tf" default="true"/>
  <arg name="publish_clock" default="true"/>
  <arg name="urdf" default="$(find bamddpg)/urdf/arm2d.urdf"/>
  <group ns="$(arg ns)">
    <param name="robot_description" textfile="$(arg urdf)"/>
    <node pkg="bamddpg" type="arm_sim_node" name="arm_sim" output="screen" required="true">
      <rosparam command="load" file="$(find bamddpg)/config/arm_sim.yaml"/>
      <param name="real_time" value="$(arg real_time)"/>
      <param name="publish_link_tf" value="$(arg publish_link_tf)"/>
      <param name="publish_clock" value="$(arg publish_clock)"/>
    </node>
  </group>
</launch>
