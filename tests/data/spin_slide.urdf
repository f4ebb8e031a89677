<?xml version="1.0"?>
<robot name="spin_slide">
  <link name="base"/>
  <link name="l1"/>
  <link name="tip"/>
  <joint name="spin" type="continuous">
    <parent link="base"/>
    <child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="slide" type="prismatic">
    <parent link="l1"/>
    <child link="tip"/>
    <origin xyz="0.2 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.5" effort="1" velocity="1"/>
  </joint>
</robot>
