<?xml version="1.0"?>
<!-- A revolute joint carrying a prismatic one on a tilted axis, for idim's tests: the
     prismatic joint's dynamics (and a joint axis that is not a frame axis) against pinocchio. -->
<robot name="rp_arm">
  <link name="base"/>
  <joint name="turn" type="revolute">
    <parent link="base"/>
    <child link="carriage"/>
    <origin xyz="0.1 0 0.3" rpy="0.2 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="50" velocity="3"/>
  </joint>
  <link name="carriage">
    <inertial>
      <origin xyz="0.05 0.02 0.1" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.02" ixy="0.002" ixz="0" iyy="0.03" iyz="-0.001" izz="0.01"/>
    </inertial>
  </link>
  <joint name="slide" type="prismatic">
    <parent link="carriage"/>
    <child link="slider"/>
    <origin xyz="0.2 0 0.15" rpy="0 0.3 0"/>
    <axis xyz="0.6 0 0.8"/>
    <limit lower="-0.2" upper="0.2" effort="100" velocity="1"/>
  </joint>
  <link name="slider">
    <inertial>
      <origin xyz="0.03 -0.01 0.02" rpy="0.3 0 0.1"/>
      <mass value="1.5"/>
      <inertia ixx="0.003" ixy="0.0001" ixz="-0.0002" iyy="0.004" iyz="0.0003" izz="0.002"/>
    </inertial>
  </link>
</robot>
