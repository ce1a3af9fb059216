<?xml version="1.0"?>
<model name="r">
  <link name="base"/>
</model>
