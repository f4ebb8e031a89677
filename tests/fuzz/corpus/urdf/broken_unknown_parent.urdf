<robot name="orphan">
  <link name="base"/><link name="tip"/>
  <joint name="j" type="revolute"><parent link="ghost"/><child link="tip"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="k" type="weird"><parent link="base"/><child link="tip"/></joint>
</robot>
