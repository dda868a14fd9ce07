<?xml version="1.0"?>
<!-- RoyalPanda: holonomic base (x, y, yaw; Ridgeback footprint) + Franka Panda + hook finger.
     Written from the published parameters (Craig modified DH: joint origin = (a, -sin(alpha) d,
     cos(alpha) d), rpy = (alpha, 0, 0)); primitive collision shapes only. Inertial values
     approximate the published Franka identification. -->
<robot name="royal_panda">
  <link name="world"/>
  <link name="base_x_link"><inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="base_y_link"><inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="base_link">
    <inertial><origin xyz="0 0 0.25" rpy="0 0 0"/><mass value="135.0"/><inertia ixx="10.0" ixy="0" ixz="0" iyy="10.0" iyz="0" izz="15.0"/></inertial>
    <collision><origin xyz="0 0 0.25" rpy="0 0 0"/><geometry><box size="0.95 0.90 0.5"/></geometry></collision>
  </link>
  <joint name="base_x" type="prismatic"><parent link="world"/><child link="base_x_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-50" upper="50" velocity="1.0" effort="1000"/></joint>
  <joint name="base_y" type="prismatic"><parent link="base_x_link"/><child link="base_y_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-50" upper="50" velocity="1.0" effort="1000"/></joint>
  <joint name="base_yaw" type="revolute"><parent link="base_y_link"/><child link="base_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-12.566" upper="12.566" velocity="1.5" effort="500"/></joint>
  <link name="panda_link0"><inertial><origin xyz="-0.025 0 0.03" rpy="0 0 0"/><mass value="2.92"/><inertia ixx="0.0126" ixy="0" ixz="0" iyy="0.0286" iyz="0" izz="0.033"/></inertial></link>
  <joint name="arm_mount" type="fixed"><parent link="base_link"/><child link="panda_link0"/>
    <origin xyz="0.295 0.005 0.445" rpy="0 0 0"/></joint>
  <link name="panda_link1">
    <inertial><origin xyz="0.0039 0.0021 -0.0476" rpy="0 0 0"/><mass value="4.97"/><inertia ixx="0.7034" ixy="0" ixz="0" iyy="0.7066" iyz="0" izz="0.0091"/></inertial>
    <collision><origin xyz="0 0 -0.1" rpy="0 0 0"/><geometry><capsule radius="0.06" length="0.15"/></geometry></collision>
  </link>
  <joint name="panda_joint1" type="revolute"><parent link="panda_link0"/><child link="panda_link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.8973" upper="2.8973" velocity="2.175" effort="87.0"/><dynamics damping="0.0" friction="0.0"/></joint>
  <link name="panda_link2">
    <inertial><origin xyz="-0.0031 -0.0287 0.0035" rpy="0 0 0"/><mass value="0.646"/><inertia ixx="0.0079" ixy="0" ixz="0" iyy="0.0281" iyz="0" izz="0.0259"/></inertial>
    <collision><origin xyz="0 -0.05 0" rpy="1.5707963267948966 0 0"/><geometry><capsule radius="0.06" length="0.1"/></geometry></collision>
  </link>
  <joint name="panda_joint2" type="revolute"><parent link="panda_link1"/><child link="panda_link2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-1.7628" upper="1.7628" velocity="2.175" effort="87.0"/><dynamics damping="0.0" friction="0.0"/></joint>
  <link name="panda_link3">
    <inertial><origin xyz="0.0275 0.0392 -0.0665" rpy="0 0 0"/><mass value="3.229"/><inertia ixx="0.0372" ixy="0" ixz="0" iyy="0.0361" iyz="0" izz="0.0108"/></inertial>
    <collision><origin xyz="0 0 -0.1" rpy="0 0 0"/><geometry><capsule radius="0.06" length="0.12"/></geometry></collision>
  </link>
  <joint name="panda_joint3" type="revolute"><parent link="panda_link2"/><child link="panda_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-2.8973" upper="2.8973" velocity="2.175" effort="87.0"/><dynamics damping="0.0" friction="0.0"/></joint>
  <link name="panda_link4">
    <inertial><origin xyz="-0.0532 0.1044 0.0275" rpy="0 0 0"/><mass value="3.588"/><inertia ixx="0.0259" ixy="0" ixz="0" iyy="0.0195" iyz="0" izz="0.0283"/></inertial>
    <collision><origin xyz="0 0.05 0" rpy="1.5707963267948966 0 0"/><geometry><capsule radius="0.06" length="0.1"/></geometry></collision>
  </link>
  <joint name="panda_joint4" type="revolute"><parent link="panda_link3"/><child link="panda_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-3.0718" upper="-0.0698" velocity="2.175" effort="87.0"/><dynamics damping="0.0" friction="0.0"/></joint>
  <link name="panda_link5">
    <inertial><origin xyz="-0.012 0.041 -0.0384" rpy="0 0 0"/><mass value="1.226"/><inertia ixx="0.0355" ixy="0" ixz="0" iyy="0.0294" iyz="0" izz="0.0086"/></inertial>
    <collision><origin xyz="0 0.04 -0.15" rpy="0 0 0"/><geometry><capsule radius="0.06" length="0.15"/></geometry></collision>
  </link>
  <joint name="panda_joint5" type="revolute"><parent link="panda_link4"/><child link="panda_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-2.8973" upper="2.8973" velocity="2.61" effort="12.0"/><dynamics damping="0.0" friction="0.0"/></joint>
  <link name="panda_link6">
    <inertial><origin xyz="0.0601 -0.0141 -0.0105" rpy="0 0 0"/><mass value="1.667"/><inertia ixx="0.002" ixy="0" ixz="0" iyy="0.0043" iyz="0" izz="0.0054"/></inertial>
    <collision><origin xyz="0 0 -0.02" rpy="0 0 0"/><geometry><capsule radius="0.05" length="0.06"/></geometry></collision>
  </link>
  <joint name="panda_joint6" type="revolute"><parent link="panda_link5"/><child link="panda_link6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-0.0175" upper="3.7525" velocity="2.61" effort="12.0"/><dynamics damping="0.0" friction="0.0"/></joint>
  <link name="panda_link7">
    <inertial><origin xyz="0.0105 -0.0043 0.0617" rpy="0 0 0"/><mass value="0.735"/><inertia ixx="0.0125" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.0048"/></inertial>
    <collision><origin xyz="0 0 0.05" rpy="0 0 0"/><geometry><capsule radius="0.04" length="0.06"/></geometry></collision>
  </link>
  <joint name="panda_joint7" type="revolute"><parent link="panda_link6"/><child link="panda_link7"/>
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-2.8973" upper="2.8973" velocity="2.61" effort="12.0"/><dynamics damping="0.0" friction="0.0"/></joint>
  <link name="panda_link8"/>
  <joint name="panda_joint8" type="fixed"><parent link="panda_link7"/><child link="panda_link8"/>
    <origin xyz="0 0 0.107" rpy="0 0 0"/></joint>
  <!-- The finger with a hook (two small boxes), rotated -45 deg about z as the Panda hand. -->
  <link name="panda_hand">
    <inertial><origin xyz="0 0 0.05" rpy="0 0 0"/><mass value="0.5"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.0005"/></inertial>
    <collision name="finger"><origin xyz="0 0 0.06" rpy="0 0 0"/><geometry><box size="0.02 0.02 0.12"/></geometry></collision>
    <collision name="hook"><origin xyz="0.0 0.025 0.11" rpy="0 0 0"/><geometry><box size="0.02 0.05 0.02"/></geometry></collision>
  </link>
  <joint name="panda_hand_joint" type="fixed"><parent link="panda_link8"/><child link="panda_hand"/>
    <origin xyz="0 0 0" rpy="0 0 -0.785398163397"/></joint>
  <link name="hand_tip"/>
  <joint name="hand_tip_joint" type="fixed"><parent link="panda_hand"/><child link="hand_tip"/>
    <origin xyz="0 0 0.12" rpy="0 0 0"/></joint>
</robot>
