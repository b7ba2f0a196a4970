<?xml version="1.0"?>
<!-- A URDF given where robot.yaml is expected: diagnosed as a URDF, not a YAML syntax error. -->
<robot name="one_link">
  <link name="base_link"/>
  <link name="link1">
    <inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="joint1" type="continuous">
    <parent link="base_link"/><child link="link1"/><axis xyz="0 0 1"/>
  </joint>
</robot>
