<launch>
  <!-- The simulated robot in closed loop (tool sim_live): drives from cmd_vel, publishes scan,
       joint_states, imu/data, odom, /tf, /tf_static, /clock and /truth/* like the simulate
       tool's bags, and sets /use_sim_time. See docs/planning.md. Every parameter with its
       default: config/sim_live.yaml (`rosrun vegetation_nav print_config sim_live`). -->
  <arg name="config" default="$(find vegetation_nav)/config/sim_live.yaml" doc="Parameter file loaded first (the defaults, or your own)"/>
  <arg name="scenario" default="navigation" doc="training | test | campus | navigation | vibration | hata"/>
  <arg name="seed" default="1" doc="World layout and noise"/>
  <arg name="rate" default="1.0" doc="Sim seconds per wall second (0 = as fast as the CPU allows)"/>
  <arg name="laser" default="true" doc="false = no scans (odometry, IMU and tf only; much faster)"/>
  <arg name="truth_scans" default="true" doc="Publish /truth/material and /truth/incidence"/>
  <arg name="truth_file" default="" doc="Write the world's truth grid here at start (for evaluation); empty = none"/>
  <arg name="cmd_vel" default="cmd_vel" doc="Input: geometry_msgs/Twist (linear.x, angular.z); older than cmd_timeout_s of sim time = stop"/>
  <arg name="duration_s" default="0" doc="[s] of sim time, then the node exits (0 = run until shutdown)"/>
  <arg name="required" default="false" doc="Shut the whole launch down when the simulator exits (tests, duration_s)"/>

  <param name="/use_sim_time" value="true"/>
  <node pkg="vegetation_nav" type="sim_live" name="sim_live" output="screen" required="$(arg required)">
    <remap from="cmd_vel" to="$(arg cmd_vel)"/>
    <rosparam file="$(arg config)" command="load"/>
    <param name="scenario" value="$(arg scenario)"/>
    <param name="seed" value="$(arg seed)" type="int"/>
    <param name="realtime_factor" value="$(arg rate)" type="double"/>
    <param name="laser" value="$(arg laser)" type="bool"/>
    <param name="truth_scans" value="$(arg truth_scans)" type="bool"/>
    <param name="truth_file" value="$(arg truth_file)" type="str"/>
    <param name="duration_s" value="$(arg duration_s)" type="double"/>
  </node>
</launch>
