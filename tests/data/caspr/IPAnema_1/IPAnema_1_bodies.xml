<?xml version="1.0" encoding="utf-8"?>
<bodies_system>
    <links display_range="-5 5 -4 4 -0.5 4" view_angle="-37 32">
      <link_rigid num="1" name="IPAnema 1 (Fraunhofer IPA)">
        <joint type="SPATIAL_EULER_XYZ" q_initial="0 0 1.0 0 0 0" q_min="-4.5 -3.5 0.0 -3.1416 -3.1416 -3.1416" q_max="4.5 3.5 3.5 3.1416 3.1416 3.1416"/>
        <physical>
          <mass>25.0</mass>
          <com_location>0.0 0.0 0.0</com_location>
          <end_location>0.0 0.0 0.0</end_location>
          <inertia ref="com">
            <Ixx>14.0</Ixx>
            <Iyy>14.0</Iyy>
            <Izz>14.0</Izz>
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
</bodies_system>
