<launch>
  <!-- The whole pipeline in ONE nodelet manager, so clouds pass between stages by pointer:
       scan + tf -> SweepAssembler -> sweep -> RemissionClassifier -> classified
       -> VegetationMap -> vegetation / elevation / cost grids, surfaces, markers
       -> GlobalPlanner (goal) -> path -> PathFollower -> cmd_vel,
       sweep + imu/data + odom -> VibrationLabeller -> labels + training-set CSV,
       sweep -> TraversabilityGrid -> traversability grids.
       standalone:=true runs every stage as its own process instead (same topics, serialized).
       Two computers: robot_machine / base_machine name machine tags declared by the including
       launch file (docs/ros.md): the assembler, classifier and labeller run on the robot, the
       map, grid, planner and follower on the base station (with a manager of their own).
       A bag: launch/bag.launch bag:=FILE. The simulated campus live: launch/demo.launch. -->
  <arg name="manager" default="vegetation_nav_manager" doc="Name of the nodelet manager all stages share (unused with standalone:=true)"/>
  <arg name="standalone" default="false" doc="true = every stage a separate process (nodelet standalone), no manager, messages serialized between them"/>
  <arg name="bond" default="" doc="Extra nodelet load args; tests pass --no-bond"/>
  <arg name="robot_machine" default="" doc="machine tag (declared by the including launch file) for the manager, the assembler, classifier and labeller; empty = this computer"/>
  <arg name="base_machine" default="" doc="machine tag for the map, traversability grid, planner and follower; set = they get their own manager MANAGER_base there; empty = with the others"/>
  <arg name="config_dir" default="$(find vegetation_nav)/config" doc="Folder of the per-stage parameter files CONFIG_DIR/NODELET.yaml (copy config/ to tune)"/>
  <arg name="launch_prefix" default="" doc="launch-prefix of every stage's node (gdb, valgrind, a wait script)"/>
  <arg name="bag" default="" doc="Bag to play (kept for older command lines; prefer launch/bag.launch); empty = live sensors"/>
  <arg name="rate" default="1.0" doc="Playback rate for bag"/>
  <!-- topics -->
  <arg name="scan" default="scan" doc="Input: sensor_msgs/LaserScan (intensities = raw remission)"/>
  <arg name="joint_states" default="joint_states" doc="Input: the pan-tilt unit's sensor_msgs/JointState (assembler tilt_source joint)"/>
  <arg name="imu" default="imu/data" doc="Input: sensor_msgs/Imu"/>
  <arg name="odom" default="odom" doc="Input: nav_msgs/Odometry"/>
  <arg name="goal" default="/move_base_simple/goal" doc="Input: geometry_msgs/PoseStamped planner goals (rviz 2D Nav Goal)"/>
  <arg name="sweep" default="sweep" doc="Sweep clouds (assembler output)"/>
  <arg name="classified" default="classified" doc="Classified sweeps (classifier output, map input)"/>
  <arg name="cost" default="cost" doc="Cost grid (map output, planner and follower input)"/>
  <arg name="path" default="path" doc="Planned path (planner output, follower input)"/>
  <arg name="cmd_vel" default="cmd_vel" doc="Output: the follower's geometry_msgs/Twist"/>
  <!-- frames (REP 105) -->
  <arg name="fixed_frame" default="odom" doc="Frame sweeps are assembled in"/>
  <arg name="base_frame" default="base_link" doc="Robot frame (assembler tilt, grid plane, planner start, follower)"/>
  <arg name="map_frame" default="map" doc="Frame of the vegetation map and so of the cost grid and the path"/>
  <!-- stages -->
  <arg name="mode" default="nodding" doc="Sweep segmentation: nodding (tilt reversal) or fixed (every scans_per_sweep lines)"/>
  <arg name="scans_per_sweep" default="75" doc="Fixed-tilt mode: scan lines per sweep"/>
  <arg name="remission_model" default="" doc="Remission classifier model prefix (train_remission); empty = no classifier, no map"/>
  <arg name="vibration_model" default="" doc="Vibration classifier model prefix (train_vibration); empty = no labeller"/>
  <arg name="training_set" default="$(env HOME)/.ros/training_set.csv" doc="Where the labeller writes self-supervised samples"/>
  <arg name="map" default="true" doc="Run the VegetationMap on classified (needs remission_model)"/>
  <arg name="map_file" default="" doc="VegetationMap file: resumed at start, autosaved; empty = none"/>
  <arg name="traversability" default="false" doc="Run the TraversabilityGrid (Hata-Wolf) on the sweeps"/>
  <arg name="terrain_model" default="" doc="TraversabilityGrid terrain MLP (train_mlp); empty = no terrain classes"/>
  <arg name="planner" default="false" doc="Run the GlobalPlanner on the map's cost grid (needs the map)"/>
  <arg name="follower" default="false" doc="Run the PathFollower on the planner's path (drives cmd_vel)"/>
  <arg name="rviz" default="false" doc="Start rviz with rviz/vegetation_nav.rviz"/>

  <arg name="_robot_manager" value="$(eval '' if standalone else manager)"/>
  <arg name="_base_manager" value="$(eval '' if standalone else (manager + '_base' if base_machine else manager))"/>

  <param name="use_sim_time" value="true" if="$(eval bag != '')"/>
  <node if="$(eval bag != '')" pkg="rosbag" type="play" name="player" required="true"
        args="--clock --quiet -r $(arg rate) $(arg bag)"/>

  <node unless="$(arg standalone)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager"
        machine="$(arg robot_machine)" output="screen"/>
  <node if="$(eval not standalone and base_machine != '')" pkg="nodelet" type="nodelet"
        name="$(arg manager)_base" args="manager" machine="$(arg base_machine)" output="screen"/>

  <include file="$(find vegetation_nav)/launch/sweep_assembler.launch">
    <arg name="manager" value="$(arg _robot_manager)"/>
    <arg name="bond" value="$(arg bond)"/>
    <arg name="machine" value="$(arg robot_machine)"/>
    <arg name="launch_prefix" value="$(arg launch_prefix)"/>
    <arg name="config" value="$(arg config_dir)/sweep_assembler.yaml"/>
    <arg name="scan" value="$(arg scan)"/>
    <arg name="joint_states" value="$(arg joint_states)"/>
    <arg name="sweep" value="$(arg sweep)"/>
    <arg name="fixed_frame" value="$(arg fixed_frame)"/>
    <arg name="base_frame" value="$(arg base_frame)"/>
    <arg name="mode" value="$(arg mode)"/>
    <arg name="scans_per_sweep" value="$(arg scans_per_sweep)"/>
    <arg name="lazy" value="true"/>
  </include>

  <include if="$(eval remission_model != '')" file="$(find vegetation_nav)/launch/remission_classifier.launch">
    <arg name="manager" value="$(arg _robot_manager)"/>
    <arg name="bond" value="$(arg bond)"/>
    <arg name="machine" value="$(arg robot_machine)"/>
    <arg name="launch_prefix" value="$(arg launch_prefix)"/>
    <arg name="config" value="$(arg config_dir)/remission_classifier.yaml"/>
    <arg name="model" value="$(arg remission_model)"/>
    <arg name="sweep" value="$(arg sweep)"/>
    <arg name="classified" value="$(arg classified)"/>
  </include>

  <include if="$(eval vibration_model != '')" file="$(find vegetation_nav)/launch/vibration_labeller.launch">
    <arg name="manager" value="$(arg _robot_manager)"/>
    <arg name="bond" value="$(arg bond)"/>
    <arg name="machine" value="$(arg robot_machine)"/>
    <arg name="launch_prefix" value="$(arg launch_prefix)"/>
    <arg name="config" value="$(arg config_dir)/vibration_labeller.yaml"/>
    <arg name="model" value="$(arg vibration_model)"/>
    <arg name="training_set" value="$(arg training_set)"/>
    <arg name="imu" value="$(arg imu)"/>
    <arg name="odom" value="$(arg odom)"/>
    <arg name="sweep" value="$(arg sweep)"/>
  </include>

  <include if="$(eval map and remission_model != '')" file="$(find vegetation_nav)/launch/vegetation_map.launch">
    <arg name="manager" value="$(arg _base_manager)"/>
    <arg name="bond" value="$(arg bond)"/>
    <arg name="machine" value="$(arg base_machine)"/>
    <arg name="launch_prefix" value="$(arg launch_prefix)"/>
    <arg name="config" value="$(arg config_dir)/vegetation_map.yaml"/>
    <arg name="classified" value="$(arg classified)"/>
    <arg name="cost" value="$(arg cost)"/>
    <arg name="frame_id" value="$(arg map_frame)"/>
    <arg name="map_file" value="$(arg map_file)"/>
  </include>

  <include if="$(arg traversability)" file="$(find vegetation_nav)/launch/traversability_grid.launch">
    <arg name="manager" value="$(arg _base_manager)"/>
    <arg name="bond" value="$(arg bond)"/>
    <arg name="machine" value="$(arg base_machine)"/>
    <arg name="launch_prefix" value="$(arg launch_prefix)"/>
    <arg name="config" value="$(arg config_dir)/traversability_grid.yaml"/>
    <arg name="sweep" value="$(arg sweep)"/>
    <arg name="model" value="$(arg terrain_model)"/>
    <arg name="base_frame" value="$(arg base_frame)"/>
  </include>

  <include if="$(arg planner)" file="$(find vegetation_nav)/launch/global_planner.launch">
    <arg name="manager" value="$(arg _base_manager)"/>
    <arg name="bond" value="$(arg bond)"/>
    <arg name="machine" value="$(arg base_machine)"/>
    <arg name="launch_prefix" value="$(arg launch_prefix)"/>
    <arg name="config" value="$(arg config_dir)/global_planner.yaml"/>
    <arg name="cost" value="$(arg cost)"/>
    <arg name="goal" value="$(arg goal)"/>
    <arg name="path" value="$(arg path)"/>
    <arg name="robot_frame" value="$(arg base_frame)"/>
  </include>

  <include if="$(arg follower)" file="$(find vegetation_nav)/launch/path_follower.launch">
    <arg name="manager" value="$(arg _base_manager)"/>
    <arg name="bond" value="$(arg bond)"/>
    <arg name="machine" value="$(arg base_machine)"/>
    <arg name="launch_prefix" value="$(arg launch_prefix)"/>
    <arg name="config" value="$(arg config_dir)/path_follower.yaml"/>
    <arg name="path" value="$(arg path)"/>
    <arg name="cost" value="$(arg cost)"/>
    <arg name="cmd_vel" value="$(arg cmd_vel)"/>
    <arg name="robot_frame" value="$(arg base_frame)"/>
  </include>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(find vegetation_nav)/rviz/vegetation_nav.rviz"/>
</launch>
