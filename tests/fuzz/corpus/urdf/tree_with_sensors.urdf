<?xml version="1.0"?>
<!-- A small humanoid-like tree for the model tests: three moving branches, two F/T sensors
     (one with frame "child", one with frame "sensor" and an origin), massless frames, a link
     merged through a fixed joint, and joints written out of alphabetical order. -->
<robot name="tree">
  <link name="torso">
    <inertial>
      <origin xyz="0.01 0 0.1" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.04" iyz="0" izz="0.03"/>
    </inertial>
  </link>
  <link name="head">
    <inertial>
      <origin xyz="0 0 0.08" rpy="0.1 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <link name="camera"/>
  <link name="upper_arm">
    <inertial>
      <origin xyz="0 0.02 -0.1" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.004" ixy="0.0001" ixz="0" iyy="0.004" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <link name="forearm">
    <inertial>
      <origin xyz="0 0 -0.09" rpy="0 0.2 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.0005"/>
    </inertial>
  </link>
  <link name="hand">
    <inertial>
      <origin xyz="0.01 0 -0.04" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.0002"/>
    </inertial>
  </link>
  <link name="palm_frame"/>
  <link name="pelvis">
    <inertial>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0.001" iyy="0.012" iyz="0" izz="0.009"/>
    </inertial>
  </link>
  <link name="thigh">
    <inertial>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.009" ixy="0" ixz="0" iyy="0.009" iyz="0" izz="0.002"/>
    </inertial>
  </link>
  <link name="shank">
    <inertial>
      <origin xyz="0.01 -0.01 -0.14" rpy="0 0 0.3"/>
      <mass value="0.9"/>
      <inertia ixx="0.006" ixy="0" ixz="0" iyy="0.0055" iyz="0" izz="0.0015"/>
    </inertial>
  </link>
  <link name="sole"/>

  <joint name="wrist" type="revolute">
    <origin xyz="0 0 -0.2" rpy="0 0 0.4"/>
    <parent link="forearm"/>
    <child link="hand"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.2" upper="0.9" effort="4" velocity="3"/>
  </joint>
  <joint name="hip" type="revolute">
    <origin xyz="0 -0.08 -0.1" rpy="0.05 0 0"/>
    <parent link="pelvis"/>
    <child link="thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="1.0" effort="40" velocity="5"/>
  </joint>
  <joint name="shoulder" type="revolute">
    <origin xyz="0 0.15 0.25" rpy="-0.3 0 0"/>
    <parent link="torso"/>
    <child link="upper_arm"/>
    <axis xyz="0 0.6 0.8"/>
    <limit lower="-3.0" upper="3.0" effort="20" velocity="6"/>
  </joint>
  <joint name="neck" type="continuous">
    <origin xyz="0 0 0.35" rpy="0 0 0"/>
    <parent link="torso"/>
    <child link="head"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="head_camera" type="fixed">
    <origin xyz="0.05 0 0.1" rpy="0 1.5707963267948966 0"/>
    <parent link="head"/>
    <child link="camera"/>
  </joint>
  <joint name="arm_ft_joint" type="fixed">
    <origin xyz="0 0 -0.22" rpy="0 0 1.0"/>
    <parent link="upper_arm"/>
    <child link="forearm"/>
  </joint>
  <joint name="palm" type="fixed">
    <origin xyz="0 0 -0.08" rpy="3.141592653589793 0 0"/>
    <parent link="hand"/>
    <child link="palm_frame"/>
  </joint>
  <joint name="torso_pelvis" type="fixed">
    <origin xyz="0 0 -0.12" rpy="0 0 0"/>
    <parent link="torso"/>
    <child link="pelvis"/>
  </joint>
  <joint name="leg_ft_joint" type="fixed">
    <origin xyz="0 0 -0.3" rpy="0 0.1 0"/>
    <parent link="thigh"/>
    <child link="shank"/>
  </joint>
  <joint name="ankle" type="fixed">
    <origin xyz="0.02 0 -0.35" rpy="0 -0.1 0"/>
    <parent link="shank"/>
    <child link="sole"/>
  </joint>

  <sensor name="leg_ft" type="force_torque">
    <parent joint="leg_ft_joint"/>
    <force_torque>
      <frame>sensor</frame>
      <measure_direction>child_to_parent</measure_direction>
    </force_torque>
    <origin xyz="0 0 0.01" rpy="0 0 3.141592653589793"/>
  </sensor>
  <sensor name="arm_ft" type="force_torque">
    <parent joint="arm_ft_joint"/>
    <force_torque>
      <frame>child</frame>
      <measure_direction>child_to_parent</measure_direction>
    </force_torque>
    <!-- ignored for frame "child" -->
    <origin xyz="0.1 0.2 0.3" rpy="0.5 0.5 0.5"/>
  </sensor>
  <sensor name="head_imu" type="imu">
    <parent link="head"/>
  </sensor>
</robot>
