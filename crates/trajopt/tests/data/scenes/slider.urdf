<?xml version="1.0"?>
<!-- A small test robot for the scene loader: a carriage on a rail along x
     (prismatic `slide`) carrying a paddle that turns about z (revolute
     `turn`); the `tip` link has no collision geometry. -->
<robot name="slider">
  <link name="base"/>
  <link name="carriage">
    <collision><geometry><box size="0.2 0.2 0.1"/></geometry></collision>
  </link>
  <link name="paddle">
    <collision><origin xyz="0.25 0 0" rpy="0 0 0"/><geometry><box size="0.3 0.05 0.05"/></geometry></collision>
  </link>
  <link name="tip"/>
  <joint name="slide" type="prismatic">
    <parent link="base"/><child link="carriage"/>
    <axis xyz="1 0 0"/><limit lower="-1.0" upper="1.0" velocity="1" effort="1"/>
  </joint>
  <joint name="turn" type="revolute">
    <parent link="carriage"/><child link="paddle"/><origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-3.0" upper="3.0" velocity="1" effort="1"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="paddle"/><child link="tip"/><origin xyz="0.4 0 0" rpy="0 0 0"/>
  </joint>
</robot>
