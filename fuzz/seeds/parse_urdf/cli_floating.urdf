<?xml version="1.0"?>
<!-- Bad input: a floating joint (the root is fixed to the world; tribo analyses constrained mechanisms). -->
<robot name="floating" xmlns:tribo="urn:tribo:urdf:1">
  <link name="base"/>
  <link name="body"/>
  <joint name="free" type="floating">
    <parent link="base"/>
    <child link="body"/>
  </joint>
</robot>
