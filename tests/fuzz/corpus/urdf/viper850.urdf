<?xml version="1.0"?>
<!--
  Adept Viper 850 (6 DOF), kinematics identical to ViSP 3.5 vpViper850::get_fMe.
  Frames: base_link = ViSP reference frame F_f; flange = ViSP end-effector frame F_e
  (tool-changer interface, d6 beyond the wrist centre). Units: m, rad, rad/s.
  Standard DH (ViSP vpViper.h): a1=0.075 d1=0.335 alpha1=-pi/2 | a2=0.365 | a3=0.090 alpha3=-pi/2
  theta3=q3-pi | d4=0.405 alpha4=pi/2 | alpha5=-pi/2 | theta6=q6-pi | d6=0.1816 (vpViper850).
  Each joint origin = Tx(a_{i-1}) Rx(alpha_{i-1}) Tz(d_i) Rz(offset_i); the axis is local z.
  Position limits: vpViper850 software limits. Velocity limits: Adept Viper s850 datasheet
  maximum joint speeds (328, 300, 375, 375, 375, 600 deg/s).
  Collision geometry: coarse primitives around the links (not used by the kinematic tests).
  Produced by hand, 2026-12-14; checked by tests/model/test_viper850_visp.cpp.
-->
<robot name="viper850">
  <link name="base_link">
    <collision name="pedestal"><origin xyz="0 0 0.1" rpy="0 0 0"/><geometry><cylinder radius="0.11" length="0.2"/></geometry></collision>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/><child link="link1"/>
    <origin xyz="0 0 0.335" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="5.7246799465414" effort="100"/>
  </joint>
  <link name="link1">
    <collision name="shoulder"><origin xyz="0 0 -0.06" rpy="0 0 0"/><geometry><cylinder radius="0.09" length="0.15"/></geometry></collision>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0.075 0 0" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.3161255787892263" upper="0.78539816339744828" velocity="5.2359877559829886" effort="100"/>
  </joint>
  <link name="link2">
    <collision name="capsule_upper_arm"><origin xyz="0.1825 0 0.09" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.07" length="0.365"/></geometry></collision>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/><child link="link3"/>
    <origin xyz="0.365 0 0" rpy="0 0 -3.1415926535897931"/><axis xyz="0 0 1"/>
    <limit lower="-0.50614548307835561" upper="4.4680428851054434" velocity="6.5449846949787354" effort="60"/>
  </joint>
  <link name="link3">
    <collision name="elbow"><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.07" length="0.16"/></geometry></collision>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="link3"/><child link="link4"/>
    <origin xyz="0.09 0.405 0" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.3161255787892263" upper="3.3161255787892263" velocity="6.5449846949787354" effort="30"/>
  </joint>
  <link name="link4">
    <collision name="capsule_forearm"><origin xyz="0 0 -0.2" rpy="0 0 0"/><geometry><cylinder radius="0.055" length="0.3"/></geometry></collision>
  </link>
  <joint name="joint5" type="revolute">
    <parent link="link4"/><child link="link5"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" velocity="6.5449846949787354" effort="30"/>
  </joint>
  <link name="link5">
    <collision name="wrist"><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.05"/></geometry></collision>
  </link>
  <joint name="joint6" type="revolute">
    <parent link="link5"/><child link="link6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 -3.1415926535897931"/><axis xyz="0 0 1"/>
    <limit lower="-6.2831853071795862" upper="6.2831853071795862" velocity="10.471975511965976" effort="20"/>
  </joint>
  <link name="link6">
    <collision name="flange_body"><origin xyz="0 0 0.12" rpy="0 0 0"/><geometry><cylinder radius="0.04" length="0.12"/></geometry></collision>
  </link>
  <joint name="flange_joint" type="fixed">
    <parent link="link6"/><child link="flange"/>
    <origin xyz="0 0 0.1816" rpy="0 0 0"/>
  </joint>
  <link name="flange"/>
</robot>
