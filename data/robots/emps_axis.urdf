<?xml version="1.0"?>
<!-- The EMPS axis as a one-joint robot: a carriage of the benchmark's published mass on a
     horizontal prismatic joint. Its inertia tensor does not act along the axis (no
     rotation), so the mass is the only inertial base parameter. Written by hand. -->
<robot name="emps_axis">
  <link name="frame"/>
  <link name="carriage">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="95.1089"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>
    </inertial>
  </link>
  <joint name="axis" type="prismatic">
    <parent link="frame"/>
    <child link="carriage"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.25" effort="350" velocity="0.3"/>
  </joint>
</robot>
