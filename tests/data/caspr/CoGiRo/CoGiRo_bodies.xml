<?xml version="1.0" encoding="utf-8"?>
<bodies_system>
    <links display_range="-8 8 -6 6 0 6" view_angle="-37 32">
      <link_rigid num="1" name="CoGiRo">
        <joint type="SPATIAL_EULER_XYZ" q_initial="0 0 2.0 0 0 0"/>
        <physical>
          <mass>91.058</mass>
          <com_location>-0.034 -0.013 0.264</com_location>
          <end_location>0.0 0.0 0.0</end_location>
          <inertia ref="com">
            <Ixx>36.598</Ixx>
            <Iyy>35.982</Iyy>
            <Izz>25.439</Izz>
            <Ixy>-0.453</Ixy>
            <Ixz>3.012</Ixz>
            <Iyz>-1.539</Iyz>
          </inertia>
        </physical>
        <parent>
          <num>0</num>
          <location>0.0 0.0 0.0</location>
        </parent>
      </link_rigid>
    </links>
</bodies_system>
