<?xml version="1.0"?>
<!--
  The planar three-link arm of data/urdf/three_link.urdf with hostile names: markup in a joint
  and a link name (which must show as text in the viewer and create no element), a non-ASCII
  letter and a 200-character joint name. Commas and quotes are left out: the trajectory CSV
  of this branch does not quote fields yet.
-->
<robot name="hostile_names">
  <link name="base_link"/>
  <link name="link1"/>
  <link name="link&lt;b&gt;2&lt;/b&gt; ä"/>
  <link name="link3"/>
  <link name="tip"/>

  <!-- j1 at the base origin. -->
  <joint name="j1,&quot;el&quot;" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" velocity="1.0" effort="10"/>
  </joint>

  <!-- j2 at the end of link 1: L1 = 0.30 m (ASSUMED). -->
  <joint name="elbow&lt;/script&gt;&lt;img src=x onerror=window.__pwned=1&gt; ä" type="revolute">
    <parent link="link1"/>
    <child link="link&lt;b&gt;2&lt;/b&gt; ä"/>
    <origin xyz="0.30 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" velocity="1.0" effort="10"/>
  </joint>

  <!-- j3 at the end of link 2: L2 = 0.25 m (ASSUMED). -->
  <joint name="jjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjjj" type="revolute">
    <parent link="link&lt;b&gt;2&lt;/b&gt; ä"/>
    <child link="link3"/>
    <origin xyz="0.25 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" velocity="1.0" effort="10"/>
  </joint>

  <!-- The tip at the end of link 3: L3 = 0.15 m (ASSUMED). -->
  <joint name="tip_joint" type="fixed">
    <parent link="link3"/>
    <child link="tip"/>
    <origin xyz="0.15 0 0" rpy="0 0 0"/>
  </joint>
</robot>
