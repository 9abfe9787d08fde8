<?xml version="1.0"?>
<!-- A small arm for the replay tests: two revolute joints, two F/T sensors.
     base -j1- upper -arm_ft- forearm -j2- hand_link -wrist_ft- hand -fixed- tip (massless) -->
<robot name="two_sensor_arm">
  <link name="base">
    <inertial>
      <origin xyz="0 0 0.05"/>
      <mass value="2.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="upper">
    <inertial>
      <origin xyz="0 0 0.1"/>
      <mass value="1.0"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <link name="forearm">
    <inertial>
      <origin xyz="0.01 0 0.05"/>
      <mass value="0.6"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.0005"/>
    </inertial>
  </link>
  <link name="hand_link">
    <inertial>
      <origin xyz="0 0.01 0.03"/>
      <mass value="0.3"/>
      <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.0002"/>
    </inertial>
  </link>
  <link name="hand">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="0.2"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0001"/>
    </inertial>
  </link>
  <link name="tip"/>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="upper"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="40" velocity="5"/>
  </joint>
  <joint name="arm_ft_joint" type="fixed">
    <parent link="upper"/>
    <child link="forearm"/>
    <origin xyz="0 0 0.2" rpy="0.1 0 0"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="forearm"/>
    <child link="hand_link"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2" upper="2" effort="20" velocity="5"/>
  </joint>
  <joint name="wrist_ft_joint" type="fixed">
    <parent link="hand_link"/>
    <child link="hand"/>
    <origin xyz="0 0 0.06" rpy="0 0 0"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="hand"/>
    <child link="tip"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
  </joint>
  <sensor name="arm_ft" type="force_torque">
    <parent joint="arm_ft_joint"/>
    <force_torque>
      <frame>child</frame>
      <measure_direction>child_to_parent</measure_direction>
    </force_torque>
  </sensor>
  <sensor name="wrist_ft" type="force_torque">
    <parent joint="wrist_ft_joint"/>
    <force_torque>
      <frame>child</frame>
      <measure_direction>child_to_parent</measure_direction>
    </force_torque>
  </sensor>
</robot>
