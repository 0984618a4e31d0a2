<?xml version="1.0"?>
<!-- The 2D arm benchmark (paper section 4.1): two 1 m links (100 px in the reference task) turning
     about z in the x-y plane. The simulator reads the link lengths from the joint offsets below. -->
<robot name="arm2d">
  <material name="steel"><color rgba="0.6 0.6 0.65 1"/></material>
  <material name="orange"><color rgba="1.0 0.5 0.1 1"/></material>

  <link name="base_link">
    <visual>
      <geometry><cylinder radius="0.06" length="0.04"/></geometry>
      <material name="steel"/>
    </visual>
  </link>

  <joint name="shoulder" type="continuous">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>

  <link name="link1">
    <visual>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <geometry><box size="1.0 0.04 0.02"/></geometry>
      <material name="steel"/>
    </visual>
    <inertial>
      <origin xyz="0.5 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.083" iyz="0" izz="0.083"/>
    </inertial>
  </link>

  <joint name="elbow" type="continuous">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="1.0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>

  <link name="link2">
    <visual>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <geometry><box size="1.0 0.04 0.02"/></geometry>
      <material name="orange"/>
    </visual>
    <inertial>
      <origin xyz="0.5 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.083" iyz="0" izz="0.083"/>
    </inertial>
  </link>

  <joint name="finger_joint" type="fixed">
    <parent link="link2"/>
    <child link="finger"/>
    <origin xyz="1.0 0 0" rpy="0 0 0"/>
  </joint>

  <link name="finger"/>
</robot>
