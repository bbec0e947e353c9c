<?xml version="1.0" encoding="utf-8"?>
<links display_range="-1.5 1.5 -1.5 1.5 -1.5 1.5">
  <link_rigid num="1" name="SEGESTA">
    <joint type="SPATIAL_EULER_XYZ" />
    <physical>
      <mass>0.125</mass>
      <com_location>0.0 0.0 0.0</com_location>
      <end_location>0.0 0.0 0.0</end_location>
      <inertia ref="com">
        <Ixx>0.0003</Ixx>
        <Iyy>0.0003</Iyy>
        <Izz>0.0003</Izz>
        <Ixy>0.0</Ixy>
        <Ixz>0.0</Ixz>
        <Iyz>0.0</Iyz>
      </inertia>
    </physical>
    <parent>
      <num>0</num>
      <location>0.0 0.0 0.0</location>
    </parent>
  </link_rigid>
</links>
