<?xml version="1.0"?>
<!-- A two-joint planar arm in the vertical x-z plane (both axes along y, gravity along -z).
     Written for idim's tests and examples: the links' centres of mass are off their axes and
     their inertias have products, so that every standard parameter enters the dynamics. -->
<robot name="planar_2r">
  <link name="base"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="80" velocity="3"/>
  </joint>
  <link name="upper_arm">
    <inertial>
      <origin xyz="0.21 0.01 -0.02" rpy="0.1 0.2 -0.1"/>
      <mass value="4.2"/>
      <inertia ixx="0.012" ixy="0.001" ixz="-0.002" iyy="0.085" iyz="0.0005" izz="0.08"/>
    </inertial>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0.45 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.8" upper="2.8" effort="40" velocity="4"/>
  </joint>
  <link name="forearm">
    <inertial>
      <origin xyz="0.17 -0.005 0.01" rpy="0 0.05 0"/>
      <mass value="2.1"/>
      <inertia ixx="0.004" ixy="-0.0003" ixz="0.0008" iyy="0.031" iyz="0.0002" izz="0.029"/>
    </inertial>
  </link>
  <joint name="tool_mount" type="fixed">
    <parent link="forearm"/>
    <child link="tool"/>
    <origin xyz="0.38 0 0" rpy="0 0 0.3"/>
  </joint>
  <link name="tool">
    <inertial>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0006" ixy="0" ixz="0" iyy="0.0009" iyz="0" izz="0.0008"/>
    </inertial>
  </link>
</robot>
