<?xml version="1.0"?>
<robot name="r" xmlns:tribo="urn:tribo:urdf:1">
  <link name="base"/>
  <link name=" ">
  </link>
</robot>
