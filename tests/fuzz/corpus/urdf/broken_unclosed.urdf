<robot name="unclosed">
  <link name="base"/>
  <link name="tip">
  <joint name="j" type="revolute">
