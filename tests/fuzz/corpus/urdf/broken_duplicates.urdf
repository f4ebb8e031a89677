<robot name="dups">
  <link name="base"/><link name="base"/><link name="tip"/>
  <joint name="j" type="floating"><parent link="base"/><child link="tip"/></joint>
  <joint name="j" type="planar"><parent link="base"/><child link="tip"/></joint>
</robot>
