<?xml version="1.0"?>
<!--
  Two 7-joint Franka Panda arms on one world link (the mott "dual_arm" scene).
  Written for this project from the published Panda kinematics (Denavit-Hartenberg
  parameters as URDF origins, joint position and velocity limits of the Franka
  datasheet); see shared/spec/scenes.md and docs/kinematics.md.
  "left" has its base at (0, -0.5, 0), "right" at (0, 0.5, 0), both facing +x.
  Each link carries one collision box: the bounding box of the public Panda
  collision mesh, rounded outward to the millimetre (centre = origin xyz,
  size = 2 x half-extents). link8 is the flange (no geometry).
  No inertial data: this model is for kinematics and collision only.
-->
<robot name="dual_panda">
  <link name="world"/>

  <!-- left arm -->
  <joint name="left_base_joint" type="fixed">
    <parent link="world"/>
    <child link="left_link0"/>
    <origin xyz="0 -0.5 0" rpy="0 0 0"/>
  </joint>
  <link name="left_link0">
    <collision>
      <origin xyz="-0.041 0 0.07" rpy="0 0 0"/>
      <geometry><box size="0.228 0.19 0.142"/></geometry>
    </collision>
  </link>
  <joint name="left_joint1" type="revolute">
    <parent link="left_link0"/>
    <child link="left_link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.1750"/>
  </joint>
  <link name="left_link1">
    <collision>
      <origin xyz="0 -0.037 -0.069" rpy="0 0 0"/>
      <geometry><box size="0.112 0.186 0.248"/></geometry>
    </collision>
  </link>
  <joint name="left_joint2" type="revolute">
    <parent link="left_link1"/>
    <child link="left_link2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" effort="87" velocity="2.1750"/>
  </joint>
  <link name="left_link2">
    <collision>
      <origin xyz="0 -0.069 0.037" rpy="0 0 0"/>
      <geometry><box size="0.112 0.252 0.186"/></geometry>
    </collision>
  </link>
  <joint name="left_joint3" type="revolute">
    <parent link="left_link2"/>
    <child link="left_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.1750"/>
  </joint>
  <link name="left_link3">
    <collision>
      <origin xyz="0.041 0.028 -0.033" rpy="0 0 0"/>
      <geometry><box size="0.194 0.168 0.178"/></geometry>
    </collision>
  </link>
  <joint name="left_joint4" type="revolute">
    <parent link="left_link3"/>
    <child link="left_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" effort="87" velocity="2.1750"/>
  </joint>
  <link name="left_link4">
    <collision>
      <origin xyz="-0.041 0.034 0.028" rpy="0 0 0"/>
      <geometry><box size="0.194 0.182 0.168"/></geometry>
    </collision>
  </link>
  <joint name="left_joint5" type="revolute">
    <parent link="left_link4"/>
    <child link="left_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.6100"/>
  </joint>
  <link name="left_link5">
    <collision>
      <origin xyz="0 0.037 -0.106" rpy="0 0 0"/>
      <geometry><box size="0.112 0.186 0.318"/></geometry>
    </collision>
  </link>
  <joint name="left_joint6" type="revolute">
    <parent link="left_link5"/>
    <child link="left_link6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" effort="12" velocity="2.6100"/>
  </joint>
  <link name="left_link6">
    <collision>
      <origin xyz="0.042 0.015 0.006" rpy="0 0 0"/>
      <geometry><box size="0.182 0.134 0.102"/></geometry>
    </collision>
  </link>
  <joint name="left_joint7" type="revolute">
    <parent link="left_link6"/>
    <child link="left_link7"/>
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.6100"/>
  </joint>
  <link name="left_link7">
    <collision>
      <origin xyz="0.019 0.019 0.079" rpy="0 0 0"/>
      <geometry><box size="0.128 0.128 0.056"/></geometry>
    </collision>
  </link>
  <joint name="left_joint8" type="fixed">
    <parent link="left_link7"/>
    <child link="left_link8"/>
    <origin xyz="0 0 0.107" rpy="0 0 0"/>
  </joint>
  <link name="left_link8"/>
  <joint name="left_hand_joint" type="fixed">
    <parent link="left_link8"/>
    <child link="left_hand"/>
    <origin xyz="0 0 0" rpy="0 0 -0.7853981633974483"/>
  </joint>
  <link name="left_hand">
    <collision>
      <origin xyz="0 -0.002 0.02" rpy="0 0 0"/>
      <geometry><box size="0.064 0.206 0.092"/></geometry>
    </collision>
  </link>

  <!-- right arm -->
  <joint name="right_base_joint" type="fixed">
    <parent link="world"/>
    <child link="right_link0"/>
    <origin xyz="0 0.5 0" rpy="0 0 0"/>
  </joint>
  <link name="right_link0">
    <collision>
      <origin xyz="-0.041 0 0.07" rpy="0 0 0"/>
      <geometry><box size="0.228 0.19 0.142"/></geometry>
    </collision>
  </link>
  <joint name="right_joint1" type="revolute">
    <parent link="right_link0"/>
    <child link="right_link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.1750"/>
  </joint>
  <link name="right_link1">
    <collision>
      <origin xyz="0 -0.037 -0.069" rpy="0 0 0"/>
      <geometry><box size="0.112 0.186 0.248"/></geometry>
    </collision>
  </link>
  <joint name="right_joint2" type="revolute">
    <parent link="right_link1"/>
    <child link="right_link2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" effort="87" velocity="2.1750"/>
  </joint>
  <link name="right_link2">
    <collision>
      <origin xyz="0 -0.069 0.037" rpy="0 0 0"/>
      <geometry><box size="0.112 0.252 0.186"/></geometry>
    </collision>
  </link>
  <joint name="right_joint3" type="revolute">
    <parent link="right_link2"/>
    <child link="right_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.1750"/>
  </joint>
  <link name="right_link3">
    <collision>
      <origin xyz="0.041 0.028 -0.033" rpy="0 0 0"/>
      <geometry><box size="0.194 0.168 0.178"/></geometry>
    </collision>
  </link>
  <joint name="right_joint4" type="revolute">
    <parent link="right_link3"/>
    <child link="right_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" effort="87" velocity="2.1750"/>
  </joint>
  <link name="right_link4">
    <collision>
      <origin xyz="-0.041 0.034 0.028" rpy="0 0 0"/>
      <geometry><box size="0.194 0.182 0.168"/></geometry>
    </collision>
  </link>
  <joint name="right_joint5" type="revolute">
    <parent link="right_link4"/>
    <child link="right_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.6100"/>
  </joint>
  <link name="right_link5">
    <collision>
      <origin xyz="0 0.037 -0.106" rpy="0 0 0"/>
      <geometry><box size="0.112 0.186 0.318"/></geometry>
    </collision>
  </link>
  <joint name="right_joint6" type="revolute">
    <parent link="right_link5"/>
    <child link="right_link6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" effort="12" velocity="2.6100"/>
  </joint>
  <link name="right_link6">
    <collision>
      <origin xyz="0.042 0.015 0.006" rpy="0 0 0"/>
      <geometry><box size="0.182 0.134 0.102"/></geometry>
    </collision>
  </link>
  <joint name="right_joint7" type="revolute">
    <parent link="right_link6"/>
    <child link="right_link7"/>
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.6100"/>
  </joint>
  <link name="right_link7">
    <collision>
      <origin xyz="0.019 0.019 0.079" rpy="0 0 0"/>
      <geometry><box size="0.128 0.128 0.056"/></geometry>
    </collision>
  </link>
  <joint name="right_joint8" type="fixed">
    <parent link="right_link7"/>
    <child link="right_link8"/>
    <origin xyz="0 0 0.107" rpy="0 0 0"/>
  </joint>
  <link name="right_link8"/>
  <joint name="right_hand_joint" type="fixed">
    <parent link="right_link8"/>
    <child link="right_hand"/>
    <origin xyz="0 0 0" rpy="0 0 -0.7853981633974483"/>
  </joint>
  <link name="right_hand">
    <collision>
      <origin xyz="0 -0.002 0.02" rpy="0 0 0"/>
      <geometry><box size="0.064 0.206 0.092"/></geometry>
    </collision>
  </link>
</robot>
