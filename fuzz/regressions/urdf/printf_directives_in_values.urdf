<robot name="r">
 <link name="a"/><link name="b"/>
 <link name="c"><inertial><mass value="%s%s%s%s%s%s%s%s%s%s%s%s%s%s%s%s%s%s%s%s%s%s%s%s%s%s%s%s%s%s%s%s%n"/></inertial></link>
 <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
  <limit lower="%s%s%s%s%s%s%s%s%s%s%s%s%s%s%s%s%s%s%s%s%s%s%s%s%s%s%s%s%s%s%s%s%n" upper="1" velocity="1" effort="1"/></joint>
 <joint name="j2" type="revolute"><parent link="b"/><child link="c"/><origin xyz="&#37;s&#37;s&#37;s&#37;s&#37;n 0 0.1"/><axis xyz="0 1 0"/>
  <limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
</robot>
