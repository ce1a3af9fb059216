<?xml version="1.0"?>
<!DOCTYPE robot [
  <!ENTITY len "0.1">
]>
<robot name="r">
  <link name="base"/>
  <link name="arm"/>
  <joint name="weld" type="fixed">
    <parent link="base"/>
    <child link="arm"/>
    <origin xyz="&len; 0 0"/>
  </joint>
</robot>
