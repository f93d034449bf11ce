<robot name="r"><link name="a
b"/></robot>
