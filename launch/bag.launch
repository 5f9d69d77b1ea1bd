<launch>
  <!-- A recorded or simulated bag through the pipeline: rosbag play publishes /clock (the
       nodes run on the bag's time, /use_sim_time) into launch/pipeline.launch.
         roslaunch vegetation_nav bag.launch bag:=out/demo/campus.bag remission_model:=out/demo/remission
       A bag of real drivers (scan, joint_states, imu/data, odom, no tilt tf): robot:=true adds
       launch/robot.launch (URDF + robot_state_publisher); a bag without any /tf also
       odom_tf:=true map_odom_tf:=true (docs/robot.md). -->
  <arg name="bag" default="" doc="Bag to play (required): the simulate tool's output or a robot recording"/>
  <arg name="rate" default="1.0" doc="Playback rate (sim seconds per wall second)"/>
  <arg name="start" default="0" doc="[s] start this far into the bag"/>
  <arg name="delay" default="2" doc="[s] wall time before playing, so that the stages have subscribed"/>
  <arg name="loop" default="false" doc="Play the bag in a loop (the stages handle the time jump); false = the launch ends with the bag"/>
  <arg name="robot" default="false" doc="Also run launch/robot.launch: tf of the sensor head from the bag's joint_states"/>
  <arg name="platform" default="pioneer2at_nodding" doc="robot:=true: sensor head URDF (see robot.launch)"/>
  <arg name="odom_tf" default="false" doc="robot:=true: tf odom -> base_link from the bag's odom, for a bag without /tf (see robot.launch)"/>
  <arg name="map_odom_tf" default="false" doc="robot:=true: a static identity map -> odom, for a bag without localization (see robot.launch)"/>
  <arg name="standalone" default="false" doc="true = every stage a separate process (see pipeline.launch)"/>
  <arg name="manager" default="vegetation_nav_manager" doc="Nodelet manager of the pipeline"/>
  <arg name="bond" default="" doc="Extra nodelet load args; tests pass --no-bond"/>
  <arg name="config_dir" default="$(find vegetation_nav)/config" doc="Folder of the per-stage parameter files"/>
  <arg name="mode" default="nodding" doc="Sweep segmentation: nodding or fixed"/>
  <arg name="scans_per_sweep" default="75" doc="Fixed mode: scan lines per sweep"/>
  <arg name="remission_model" default="" doc="Remission model prefix (train_remission); empty = no classifier and no map"/>
  <arg name="vibration_model" default="" doc="Vibration model prefix (train_vibration); empty = no labeller"/>
  <arg name="training_set" default="$(env HOME)/.ros/training_set.csv" doc="Where the labeller writes samples"/>
  <arg name="map_file" default="" doc="VegetationMap file (resumed, autosaved); empty = none"/>
  <arg name="traversability" default="false" doc="Run the TraversabilityGrid"/>
  <arg name="planner" default="false" doc="Run the GlobalPlanner (goals from rviz's 2D Nav Goal)"/>
  <arg name="rviz" default="false" doc="Start rviz with rviz/vegetation_nav.rviz"/>

  <arg name="_loop" value="$(eval '--loop' if loop else '')"/>
  <param name="/use_sim_time" value="true"/>
  <node pkg="rosbag" type="play" name="player" required="$(eval not loop)" output="screen"
        args="--clock --quiet -d $(arg delay) -r $(arg rate) -s $(arg start) $(arg _loop) $(arg bag)"/>
  <include if="$(arg robot)" file="$(find vegetation_nav)/launch/robot.launch">
    <arg name="platform" value="$(arg platform)"/>
    <arg name="odom_tf" value="$(arg odom_tf)"/>
    <arg name="map_odom_tf" value="$(arg map_odom_tf)"/>
  </include>
  <include file="$(find vegetation_nav)/launch/pipeline.launch">
    <arg name="standalone" value="$(arg standalone)"/>
    <arg name="manager" value="$(arg manager)"/>
    <arg name="bond" value="$(arg bond)"/>
    <arg name="config_dir" value="$(arg config_dir)"/>
    <arg name="mode" value="$(arg mode)"/>
    <arg name="scans_per_sweep" value="$(arg scans_per_sweep)"/>
    <arg name="remission_model" value="$(arg remission_model)"/>
    <arg name="vibration_model" value="$(arg vibration_model)"/>
    <arg name="training_set" value="$(arg training_set)"/>
    <arg name="map_file" value="$(arg map_file)"/>
    <arg name="traversability" value="$(arg traversability)"/>
    <arg name="planner" value="$(arg planner)"/>
    <arg name="rviz" value="$(arg rviz)"/>
  </include>
</launch>
