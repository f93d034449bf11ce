<?xml version="1.0"?>
<!-- Invalid on purpose (tests): joint 'slide' has a zero axis, which urdfdom accepts. -->
<robot name="zero_axis">
  <link name="base"/>
  <link name="carriage"/>
  <joint name="slide" type="prismatic">
    <parent link="base"/>
    <child link="carriage"/>
    <axis xyz="0 0 0"/>
    <limit lower="-0.1" upper="0.1" velocity="0.01" effort="1"/>
  </joint>
</robot>
