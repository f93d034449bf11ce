<?xml version="1.0" encoding="UTF-8"?>
<!-- Hostile but legal names: commas, double quotes, spaces, non-ASCII letters, markup and a
     200-character name (tests/kinematics/test_urdf_names.cpp lists them). Every output must
     carry them intact: CSV quoting, JSON escaping, text nodes in the viewer. -->
<robot name="hostile names">
  <link name="base_link"/>
  <link name="link 1, upper"/>
  <link name='link "2"'/>
  <link name="unterarm_ö"/>
  <link name="&lt;b&gt;hand&lt;/b&gt;"/>
  <link name="flansch &amp; co"/>
  <link name="tip"/>
  <joint name="sh oulder" type="revolute">
    <parent link="base_link"/><child link="link 1, upper"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" velocity="1" effort="10"/>
  </joint>
  <joint name="el,bow" type="revolute">
    <parent link="link 1, upper"/><child link='link "2"'/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" velocity="1" effort="10"/>
  </joint>
  <joint name='wr"ist' type="revolute">
    <parent link='link "2"'/><child link="unterarm_ö"/>
    <origin xyz="0.12 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" velocity="1" effort="10"/>
  </joint>
  <joint name="gelenk_ä" type="revolute">
    <parent link="unterarm_ö"/><child link="&lt;b&gt;hand&lt;/b&gt;"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-2" upper="2" velocity="1" effort="10"/>
  </joint>
  <joint name="elbow&lt;/script&gt;&lt;img src=x onerror=alert(1)&gt;" type="revolute">
    <parent link="&lt;b&gt;hand&lt;/b&gt;"/><child link="flansch &amp; co"/>
    <origin xyz="0 0 0.04" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" velocity="1" effort="10"/>
  </joint>
  <joint name="a200_0123456789012345678901234567890123456789012345678901234567890123456789012345678901234567890123456789012345678901234567890123456789012345678901234567890123456789012345678901234567890123456789abcde" type="revolute">
    <parent link="flansch &amp; co"/><child link="tip"/>
    <origin xyz="0 0 0.03" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" velocity="1" effort="10"/>
  </joint>
</robot>
