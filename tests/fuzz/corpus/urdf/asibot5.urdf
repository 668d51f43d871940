<?xml version="1.0"?>
<!--
  ASIBOT-like 5-DOF assistive arm with a two-finger gripper (UC3M ASIBOT: symmetric, about
  1.3 m long, yaw + three pitch joints + roll). Dimensions are ours, chosen to match that
  envelope; this is not a model of the real robot's drawings.
  At q = 0 the arm points straight up (+z) from the docking station.
    base_link   docking station, cylinder r 0.06 m, 0.10 m high (not actuated)
    joint1      yaw about z at 0.10 m                link1 shoulder  r 0.05 m x 0.12 m
    joint2      pitch about y at +0.12 m             link2 upper arm r 0.045 m x 0.40 m
    joint3      pitch about y at +0.40 m             link3 forearm   r 0.045 m x 0.40 m
    joint4      pitch about y at +0.40 m             link4 wrist     r 0.05 m x 0.12 m
    joint5      roll about the arm axis at +0.12 m   link5 gripper: palm 0.08 x 0.14 x 0.06 m and
                two fingers 0.02 x 0.03 x 0.10 m at y = +-0.055 m (fixed links, merged into link5),
                leaving an 0.08 m gap: wide enough for the scenes' 66 mm cans.
    tcp         fixed, 0.13 m beyond joint5, between the finger tips' mid-length.
  End-effector frame (tcp): x along the approach direction (the arm axis), y along link5's y,
  z = x cross y. The paper's operator commands x, z, pitch (about y) and yaw (about z) here.
  Total length at q = 0: 0.10 + 0.12 + 0.40 + 0.40 + 0.12 + 0.13 = 1.27 m.
  Units: m, rad, rad/s. Produced by hand, 2026-12-14.
-->
<robot name="asibot5">
  <link name="base_link">
    <collision name="dock"><origin xyz="0 0 0.05" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.10"/></geometry></collision>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/><child link="link1"/>
    <origin xyz="0 0 0.10" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" velocity="1.0" effort="40"/>
  </joint>
  <link name="link1">
    <collision name="shoulder"><origin xyz="0 0 0.06" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.12"/></geometry></collision>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0 0 0.12" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" velocity="1.0" effort="40"/>
  </joint>
  <link name="link2">
    <collision name="upper_arm"><origin xyz="0 0 0.20" rpy="0 0 0"/><geometry><cylinder radius="0.045" length="0.40"/></geometry></collision>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/><child link="link3"/>
    <origin xyz="0 0 0.40" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" velocity="1.0" effort="30"/>
  </joint>
  <link name="link3">
    <collision name="forearm"><origin xyz="0 0 0.20" rpy="0 0 0"/><geometry><cylinder radius="0.045" length="0.40"/></geometry></collision>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="link3"/><child link="link4"/>
    <origin xyz="0 0 0.40" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" velocity="1.2" effort="20"/>
  </joint>
  <link name="link4">
    <collision name="wrist"><origin xyz="0 0 0.06" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.12"/></geometry></collision>
  </link>
  <joint name="joint5" type="revolute">
    <parent link="link4"/><child link="link5"/>
    <origin xyz="0 0 0.12" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.1415926535897931" upper="3.1415926535897931" velocity="1.5" effort="10"/>
  </joint>
  <link name="link5">
    <collision name="palm"><origin xyz="0 0 0.03" rpy="0 0 0"/><geometry><box size="0.08 0.14 0.06"/></geometry></collision>
  </link>
  <joint name="finger_left_joint" type="fixed">
    <parent link="link5"/><child link="finger_left"/>
    <origin xyz="0 0.055 0.06" rpy="0 0 0"/>
  </joint>
  <link name="finger_left">
    <collision name="finger_left"><origin xyz="0 0 0.05" rpy="0 0 0"/><geometry><box size="0.02 0.03 0.10"/></geometry></collision>
  </link>
  <joint name="finger_right_joint" type="fixed">
    <parent link="link5"/><child link="finger_right"/>
    <origin xyz="0 -0.055 0.06" rpy="0 0 0"/>
  </joint>
  <link name="finger_right">
    <collision name="finger_right"><origin xyz="0 0 0.05" rpy="0 0 0"/><geometry><box size="0.02 0.03 0.10"/></geometry></collision>
  </link>
  <joint name="tcp_joint" type="fixed">
    <parent link="link5"/><child link="tcp"/>
    <origin xyz="0 0 0.13" rpy="0 -1.5707963267948966 0"/>
  </joint>
  <link name="tcp"/>
</robot>
