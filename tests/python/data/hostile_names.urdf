<?xml version="1.0" encoding="UTF-8"?>
<!-- Joint and link names that a naive binding would mangle: non-ASCII, quotes, spaces, commas,
     markup characters, emoji. The Python dict keys and lists must carry them byte for byte. -->
<robot name="hostile">
  <link name="base"/>
  <link name="Gelenk-ä"/>
  <link name="リンク 2"/>
  <link name="tip &quot;quoted&quot;"/>
  <joint name="élan, vital" type="revolute">
    <parent link="base"/><child link="Gelenk-ä"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/>
  </joint>
  <joint name="関節 &lt;2&gt; 🦾" type="prismatic">
    <parent link="Gelenk-ä"/><child link="リンク 2"/>
    <origin xyz="0.1 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.05" upper="0.05" velocity="0.01" effort="1"/>
  </joint>
  <joint name="it's &amp; \back" type="revolute">
    <parent link="リンク 2"/><child link="tip &quot;quoted&quot;"/>
    <origin xyz="0 0.1 0"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/>
  </joint>
</robot>
