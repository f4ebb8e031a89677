<robot name="numbers">
  <link name="base"/><link name="mid"/><link name="tip"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="mid"/>
    <origin xyz="nan 1e400 -inf" rpy="0 0 x"/>
    <axis xyz="0 0 0"/><limit lower="-1e308" upper="1.7e308" effort="1" velocity="1"/></joint>
  <joint name="j2" type="prismatic"><parent link="mid"/><child link="tip"/>
    <origin xyz="1 2"/><axis xyz="1 0 0"/><limit lower="inf" upper="inf" effort="1" velocity="1"/></joint>
</robot>
