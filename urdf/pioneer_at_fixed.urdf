<?xml version="1.0"?>
<!-- Pioneer AT with the laser tilted -10 deg at height H = 0.5 m (Hata and Wolf 2009).
     Frames (REP 105): base_link on the ground under the robot centre, x forward;
     tilt_link = the pan-tilt head (fixed on base_link); laser = tilt_link turned about y by
     -tilt_joint, so a positive tilt looks UP (the convention of the simulator and the
     SweepAssembler). robot_state_publisher turns the pan-tilt unit's joint_states
     (joint "tilt_joint") into tilt_link -> laser. Same geometry as the simulator's platform. -->
<robot name="pioneer_at_fixed">
  <link name="base_link"/>
  <link name="tilt_link"/>
  <link name="laser">
    <visual>
      <geometry><box size="0.15 0.15 0.2"/></geometry>
      <material name="sick_blue"><color rgba="0.1 0.3 0.8 1"/></material>
    </visual>
  </link>
  <link name="imu_link"/>
  <joint name="ptu_mount" type="fixed">
    <parent link="base_link"/>
    <child link="tilt_link"/>
    <origin xyz="0.15 0 0.50" rpy="0 0 0"/>
  </joint>
  <joint name="tilt_joint" type="revolute">
    <parent link="tilt_link"/>
    <child link="laser"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.6" upper="0.95" effort="10" velocity="2.0"/>
  </joint>
  <joint name="imu_mount" type="fixed">
    <parent link="base_link"/>
    <child link="imu_link"/>
    <origin xyz="0 0 0.20" rpy="0 0 0"/>
  </joint>
</robot>
