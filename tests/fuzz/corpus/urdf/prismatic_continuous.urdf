<robot name="gantry">
  <link name="world"/>
  <link name="base_link"/>
  <link name="carriage"/>
  <link name="arm"/>
  <link name="tool0"/>
  <joint name="mount" type="fixed">
    <parent link="world"/><child link="base_link"/>
    <origin xyz="0 0 1" rpy="3.14159 0 0"/>
  </joint>
  <joint name="slide" type="prismatic">
    <parent link="base_link"/><child link="carriage"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="10" velocity="1"/>
  </joint>
  <joint name="spin" type="continuous">
    <parent link="carriage"/><child link="arm"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="wrist" type="continuous">
    <parent link="arm"/><child link="tool0"/>
    <origin xyz="0.3 0 0" rpy="0 1.57 0"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
