<?xml version="1.0"?>
<!-- A malformed arm for the negative tests: its elbow slides instead of turning. -->
<robot name="bad_arm">
  <link name="base_link"/>
  <link name="link1"/>
  <link name="link2"/>
  <link name="finger"/>
  <joint name="shoulder" type="continuous">
    <parent link="base_link"/><child link="link1"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="elbow" type="prismatic">
    <parent link="link1"/><child link="link2"/><origin xyz="1 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="finger_joint" type="fixed">
    <parent link="link2"/><child link="finger"/><origin xyz="1 0 0"/>
  </joint>
</robot>
