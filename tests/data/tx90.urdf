<?xml version="1.0"?>
<!-- The Staubli TX90 as docs/FORMATS.md tabulates the built-in "tx90" (ROS-Industrial's
     staubli_tx90_support): the same chain written as a URDF, so that tests can check that a
     URDF arm plans exactly as the built-in one. A fixed joint to the flange is folded in. -->
<robot name="tx90">
  <link name="base_link"/>
  <link name="link_1"/>
  <link name="link_2"/>
  <link name="link_3"/>
  <link name="link_4"/>
  <link name="link_5"/>
  <link name="link_6"/>
  <link name="flange"/>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/><child link="link_1"/>
    <origin xyz="0 0 0.478" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="1" velocity="6.981317007977318"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/><child link="link_2"/>
    <origin xyz="0.050 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.2689280275926285" upper="2.5743606466916362" effort="1" velocity="6.981317007977318"/>
  </joint>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/><child link="link_3"/>
    <origin xyz="0 0.050 0.425" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.530727415391778" upper="2.530727415391778" effort="1" velocity="7.504915783575617"/>
  </joint>
  <joint name="joint_4" type="revolute">
    <parent link="link_3"/><child link="link_4"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-4.71238898038469" upper="4.71238898038469" effort="1" velocity="9.42477796076938"/>
  </joint>
  <joint name="joint_5" type="revolute">
    <parent link="link_4"/><child link="link_5"/>
    <origin xyz="0 0 0.425" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.007128639793479" upper="2.443460952792061" effort="1" velocity="8.290313946973065"/>
  </joint>
  <joint name="joint_6" type="revolute">
    <parent link="link_5"/><child link="link_6"/>
    <origin xyz="0 0 0.100" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-4.71238898038469" upper="4.71238898038469" effort="1" velocity="13.264502315156905"/>
  </joint>
  <joint name="flange" type="fixed">
    <parent link="link_6"/><child link="flange"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
</robot>
