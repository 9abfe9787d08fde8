<?xml version="1.0"?>
<!-- Broken: 'base' and 'stray' both have no parent joint. -->
<robot name="two_roots">
  <link name="base">
    <inertial><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="forearm">
    <inertial><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="stray">
    <inertial><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <joint name="elbow" type="continuous">
    <parent link="base"/>
    <child link="forearm"/>
    <axis xyz="0 0 1"/>
  </joint>
</robot>
