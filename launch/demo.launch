<launch>
  <!-- The simulated campus live: the sim_live node (launch/sim_live.launch: scan, joint_states,
       imu/data, odom, tf, /clock, driven by cmd_vel) into launch/pipeline.launch, with the
       planner and the follower closing the loop once there is a remission model:
         roslaunch vegetation_nav demo.launch remission_model:=out/demo/remission rviz:=true
       and a 2D Nav Goal in rviz. Without a model only sweeps (and labels, with a vibration
       model) come out. -->
  <arg name="scenario" default="campus" doc="sim_live world: training | test | campus | navigation | vibration | hata"/>
  <arg name="seed" default="1" doc="World layout and noise"/>
  <arg name="rate" default="1.0" doc="Sim seconds per wall second (0 = as fast as the CPU allows)"/>
  <arg name="duration_s" default="0" doc="[s] of sim time, then everything shuts down (0 = run until Ctrl-C)"/>
  <arg name="standalone" default="false" doc="true = every stage a separate process (see pipeline.launch)"/>
  <arg name="manager" default="vegetation_nav_manager" doc="Nodelet manager of the pipeline"/>
  <arg name="bond" default="" doc="Extra nodelet load args; tests pass --no-bond"/>
  <arg name="config_dir" default="$(find vegetation_nav)/config" doc="Folder of the per-stage parameter files"/>
  <arg name="remission_model" default="" doc="Remission model prefix (train_remission, e.g. the demo's); empty = no classifier, map, planner"/>
  <arg name="vibration_model" default="" doc="Vibration model prefix (train_vibration); empty = no labeller"/>
  <arg name="training_set" default="$(env HOME)/.ros/training_set.csv" doc="Where the labeller writes samples"/>
  <arg name="map_file" default="" doc="VegetationMap file (resumed, autosaved); empty = none"/>
  <arg name="traversability" default="false" doc="Run the TraversabilityGrid"/>
  <arg name="planner" default="$(eval remission_model != '')" doc="Run the GlobalPlanner on the map (default: when there is a model)"/>
  <arg name="follower" default="$(arg planner)" doc="Drive the simulated robot along the planned path (default: with the planner)"/>
  <arg name="rviz" default="false" doc="Start rviz with rviz/vegetation_nav.rviz"/>

  <include file="$(find vegetation_nav)/launch/sim_live.launch">
    <arg name="scenario" value="$(arg scenario)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="rate" value="$(arg rate)"/>
    <arg name="duration_s" value="$(arg duration_s)"/>
    <arg name="required" value="$(eval duration_s != 0)"/>
  </include>
  <include file="$(find vegetation_nav)/launch/pipeline.launch">
    <arg name="standalone" value="$(arg standalone)"/>
    <arg name="manager" value="$(arg manager)"/>
    <arg name="bond" value="$(arg bond)"/>
    <arg name="config_dir" value="$(arg config_dir)"/>
    <arg name="remission_model" value="$(arg remission_model)"/>
    <arg name="vibration_model" value="$(arg vibration_model)"/>
    <arg name="training_set" value="$(arg training_set)"/>
    <arg name="map_file" value="$(arg map_file)"/>
    <arg name="traversability" value="$(arg traversability)"/>
    <arg name="planner" value="$(arg planner)"/>
    <arg name="follower" value="$(arg follower)"/>
    <arg name="rviz" value="$(arg rviz)"/>
  </include>
</launch>
