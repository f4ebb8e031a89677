<robot name="fixed_only">
  <link name="base"/>
  <link name="tip"/>
  <joint name="weld" type="fixed">
    <parent link="base"/><child link="tip"/>
    <origin xyz="0 0 0.3"/>
  </joint>
</robot>
