<?xml version="1.0"?>
<robot name="r">
  <link name="base"/>
  <tribo:loop_joint name="l" type="fixed"/>
</robot>
