<?xml version="1.0"?>
<!-- Broken: a -> b -> c -> a is a loop; each link has one parent, 'base' is the only root. -->
<robot name="loop">
  <link name="base">
    <inertial><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="a">
    <inertial><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="b">
    <inertial><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="c">
    <inertial><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <joint name="a_b" type="fixed">
    <parent link="a"/>
    <child link="b"/>
  </joint>
  <joint name="b_c" type="fixed">
    <parent link="b"/>
    <child link="c"/>
  </joint>
  <joint name="c_a" type="fixed">
    <parent link="c"/>
    <child link="a"/>
  </joint>
</robot>
