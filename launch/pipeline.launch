<launch>
  <!-- The whole front end in ONE nodelet manager, so clouds pass between stages by pointer:
       scan + tf -> SweepAssembler -> sweep -> RemissionClassifier -> classified
       -> VegetationMap -> vegetation / elevation / cost grids, surfaces, markers,
       and sweep + imu/data + odom -> VibrationLabeller -> labels + training-set CSV.
       Live robot: leave bag empty. Playback: bag:=/path/to/campus.bag (uses /clock). -->
  <arg name="manager" default="vegetation_nav_manager" doc="Name of the nodelet manager all stages share."/>
  <arg name="bond" default="" doc="Extra nodelet load args; tests pass --no-bond."/>
  <arg name="bag" default="" doc="Bag to play (simulate output or a robot recording); empty = live sensors."/>
  <arg name="rate" default="1.0" doc="Playback rate for bag."/>
  <arg name="mode" default="nodding" doc="Sweep segmentation: nodding (tilt reversal) or fixed (every scans_per_sweep lines)."/>
  <arg name="scans_per_sweep" default="75" doc="Fixed-tilt mode: scan lines per sweep."/>
  <arg name="fixed_frame" default="odom" doc="Frame sweeps are assembled in (REP 105)."/>
  <arg name="remission_model" default="" doc="Remission classifier model prefix (train_remission); empty = no classifier."/>
  <arg name="vibration_model" default="" doc="Vibration classifier model prefix (train_vibration); empty = no labeller."/>
  <arg name="training_set" default="$(env HOME)/.ros/training_set.csv" doc="Where the labeller writes self-supervised samples."/>
  <arg name="map" default="true" doc="Run the VegetationMap on classified (needs remission_model)."/>
  <arg name="map_file" default="" doc="VegetationMap file: resumed at start, autosaved; empty = none."/>
  <arg name="rviz" default="false" doc="Start rviz with rviz/vegetation_nav.rviz."/>
  <arg name="scan" default="scan" doc="LaserScan topic (intensities = raw remission)."/>
  <arg name="imu" default="imu/data" doc="sensor_msgs/Imu topic."/>
  <arg name="odom" default="odom" doc="nav_msgs/Odometry topic."/>

  <param name="use_sim_time" value="true" if="$(eval bag != '')"/>
  <node if="$(eval bag != '')" pkg="rosbag" type="play" name="player" required="true"
        args="--clock --quiet -r $(arg rate) $(arg bag)"/>

  <node pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen"/>

  <include file="$(find vegetation_nav)/launch/sweep_assembler.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="bond" value="$(arg bond)"/>
    <arg name="scan" value="$(arg scan)"/>
    <arg name="mode" value="$(arg mode)"/>
    <arg name="scans_per_sweep" value="$(arg scans_per_sweep)"/>
    <arg name="fixed_frame" value="$(arg fixed_frame)"/>
    <arg name="lazy" value="true"/>
  </include>

  <include if="$(eval remission_model != '')" file="$(find vegetation_nav)/launch/remission_classifier.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="bond" value="$(arg bond)"/>
    <arg name="model" value="$(arg remission_model)"/>
  </include>

  <group if="$(arg map)">
    <include if="$(eval remission_model != '')" file="$(find vegetation_nav)/launch/vegetation_map.launch">
      <arg name="manager" value="$(arg manager)"/>
      <arg name="bond" value="$(arg bond)"/>
      <arg name="map_file" value="$(arg map_file)"/>
    </include>
  </group>

  <include if="$(eval vibration_model != '')" file="$(find vegetation_nav)/launch/vibration_labeller.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="bond" value="$(arg bond)"/>
    <arg name="model" value="$(arg vibration_model)"/>
    <arg name="training_set" value="$(arg training_set)"/>
    <arg name="imu" value="$(arg imu)"/>
    <arg name="odom" value="$(arg odom)"/>
  </include>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(find vegetation_nav)/rviz/vegetation_nav.rviz"/>
</launch>
