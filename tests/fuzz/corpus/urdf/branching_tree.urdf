<robot name="tree">
  <link name="base"/>
  <link name="left"/>
  <link name="right"/>
  <link name="tip"/>
  <joint name="to_left" type="revolute">
    <parent link="base"/><child link="left"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="to_right" type="revolute">
    <parent link="base"/><child link="right"/>
    <axis xyz="1 0 0"/><limit lower="0.2" upper="0.4" effort="1" velocity="1"/>
  </joint>
  <joint name="to_tip" type="revolute">
    <parent link="right"/><child link="tip"/>
    <origin xyz="0 0.2 0"/><axis xyz="0 0 1"/><limit lower="0" upper="0" effort="1" velocity="1"/>
  </joint>
</robot>
