<robot name="m"><link name="a"/><link name="b"/><link name="c"/><link name="g"/>
<joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
<joint name="j2" type="revolute"><parent link="b"/><child link="c"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="1" effort="1"/></joint>
<joint name="grip" type="prismatic"><parent link="a"/><child link="g"/><mimic joint="j1"/><limit lower="0" upper="0.01" velocity="1" effort="1"/></joint></robot>
