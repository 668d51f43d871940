<?xml version="1.0"?>
<!--
  AMOR-like 6-DOF wheelchair-mounted arm (Exact Dynamics AMOR: light-weight, about 1 m reach).
  Dimensions are ours, chosen to match that envelope. At q = 0 the arm points straight up.
    joint1 yaw (z) at 0.12 m | link1 shoulder column, cylinder r 0.06 x 0.15 m
    joint2 pitch (y) at +0.15 m | link2 upper arm, capsule r 0.05, straight part 0.36 m
    joint3 pitch (y) at +0.42 m | link3 forearm, capsule r 0.045, straight part 0.30 m
    joint4 forearm roll (z) at +0.36 m | link4 wrist housing, cylinder r 0.045 x 0.08 m
    joint5 wrist pitch (y) at +0.08 m | link5 wrist, sphere r 0.045 m
    joint6 continuous hand roll (z) at +0.06 m | link6 hand: palm box 0.07 x 0.09 x 0.05 m,
           two fingers 0.018 x 0.025 x 0.09 m (fixed links, merged into link6)
    tcp 0.12 m beyond joint6; x along the approach axis (as for asibot5).
  Units: m, rad, rad/s. Produced by hand, 2026-12-14.
-->
<robot name="amor6">
  <link name="base_link">
    <collision name="mount"><origin xyz="0 0 0.06" rpy="0 0 0"/><geometry><box size="0.16 0.16 0.12"/></geometry></collision>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/><child link="link1"/>
    <origin xyz="0 0 0.12" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" velocity="1.2" effort="40"/>
  </joint>
  <link name="link1">
    <collision name="column"><origin xyz="0 0 0.075" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.15"/></geometry></collision>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0 0 0.15" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.9198621771937625" upper="1.9198621771937625" velocity="1.0" effort="40"/>
  </joint>
  <link name="link2">
    <collision name="capsule_upper_arm"><origin xyz="0 0 0.21" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.36"/></geometry></collision>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/><child link="link3"/>
    <origin xyz="0 0 0.42" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" velocity="1.2" effort="30"/>
  </joint>
  <link name="link3">
    <collision name="capsule_forearm"><origin xyz="0 0 0.18" rpy="0 0 0"/><geometry><cylinder radius="0.045" length="0.30"/></geometry></collision>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="link3"/><child link="link4"/>
    <origin xyz="0 0 0.36" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" velocity="1.5" effort="15"/>
  </joint>
  <link name="link4">
    <collision name="wrist_housing"><origin xyz="0 0 0.04" rpy="0 0 0"/><geometry><cylinder radius="0.045" length="0.08"/></geometry></collision>
  </link>
  <joint name="joint5" type="revolute">
    <parent link="link4"/><child link="link5"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.9198621771937625" upper="1.9198621771937625" velocity="1.5" effort="10"/>
  </joint>
  <link name="link5">
    <collision name="wrist"><origin xyz="0 0 0.02" rpy="0 0 0"/><geometry><sphere radius="0.045"/></geometry></collision>
  </link>
  <joint name="joint6" type="continuous">
    <parent link="link5"/><child link="link6"/>
    <origin xyz="0 0 0.06" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit velocity="2.0" effort="5"/>
  </joint>
  <link name="link6">
    <collision name="palm"><origin xyz="0 0 0.025" rpy="0 0 0"/><geometry><box size="0.07 0.09 0.05"/></geometry></collision>
  </link>
  <joint name="finger_left_joint" type="fixed">
    <parent link="link6"/><child link="finger_left"/>
    <origin xyz="0 0.03 0.05" rpy="0 0 0"/>
  </joint>
  <link name="finger_left">
    <collision name="finger_left"><origin xyz="0 0 0.045" rpy="0 0 0"/><geometry><box size="0.018 0.025 0.09"/></geometry></collision>
  </link>
  <joint name="finger_right_joint" type="fixed">
    <parent link="link6"/><child link="finger_right"/>
    <origin xyz="0 -0.03 0.05" rpy="0 0 0"/>
  </joint>
  <link name="finger_right">
    <collision name="finger_right"><origin xyz="0 0 0.045" rpy="0 0 0"/><geometry><box size="0.018 0.025 0.09"/></geometry></collision>
  </link>
  <joint name="tcp_joint" type="fixed">
    <parent link="link6"/><child link="tcp"/>
    <origin xyz="0 0 0.12" rpy="0 -1.5707963267948966 0"/>
  </joint>
  <link name="tcp"/>
</robot>
