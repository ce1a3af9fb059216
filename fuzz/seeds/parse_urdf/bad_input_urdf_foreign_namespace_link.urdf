<?xml version="1.0"?>
<robot name="r" xmlns:x="urn:example:other">
  <link name="base"/>
  <x:link name="note"/>
</robot>
