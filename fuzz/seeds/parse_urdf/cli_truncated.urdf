<?xml version="1.0"?>
<robot name="truncated" xmlns:tribo="urn:tribo:urdf:1">
  <link name="base"/>
  <link name="arm">
    <inertial>
      <mass value="1"/>
