<?xml version="1.0" encoding="utf-8"?>
<bodies_system>
    <links display_range="-4 4 -4 4 0 3.5" view_angle="-37 32">
        <!-- CASPR's file also holds a smaller platform (30 kg), commented out there too -->
        <link_rigid num="1" name="Large Platform (Gazebo sim)">
            <joint type="SPATIAL_EULER_XYZ" q_initial="0 0 1 0 0 0"/>
            <physical>
                <mass>150</mass>
                <com_location>0 0 0</com_location>
                <end_location>0 0 0</end_location>
                <inertia ref="com">
                    <Ixx>6.5</Ixx><Iyy>20</Iyy><Izz>22.5</Izz><Ixy>0.0</Ixy><Ixz>0.0</Ixz><Iyz>0.0</Iyz>
                </inertia>
            </physical>
            <parent><num>0</num><location>0 0 0</location></parent>
        </link_rigid>
    </links>
</bodies_system>
