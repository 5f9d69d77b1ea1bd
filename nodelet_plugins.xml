<library path="lib/libvegetation_nav_nodelets">
  <class name="vegetation_nav/Heartbeat" type="vegetation_nav::HeartbeatNodelet"
         base_class_type="nodelet::Nodelet">
    <description>Publishes a std_msgs/Header at a fixed rate: proves the plugin export, the
      devel space and a nodelet manager work (used by the smoke rostest).</description>
  </class>
  <class name="vegetation_nav/SweepAssembler" type="vegetation_nav::SweepAssemblerNodelet"
         base_class_type="nodelet::Nodelet">
    <description>Tilting 2D laser scans (sensor_msgs/LaserScan) + tf -> one organized
      sensor_msgs/PointCloud2 per sweep in the fixed frame, with remission, range, incidence,
      beam and scan fields (docs/sweep_assembler.md).</description>
  </class>
  <class name="vegetation_nav/CloudProbe" type="vegetation_nav::CloudProbeNodelet"
         base_class_type="nodelet::Nodelet">
    <description>Test probe: publishes the address of every PointCloud2 received on `sweep`
      (used by the zero-copy rostest).</description>
  </class>
  <class name="vegetation_nav/RemissionClassifier" type="vegetation_nav::RemissionClassifierNodelet"
         base_class_type="nodelet::Nodelet">
    <description>Vegetation from laser remission (Wurm et al. 2009): sweep (PointCloud2) ->
      classified (same cloud + FLOAT32 p_vegetation, Platt P(vegetation) from an RBF SVM on
      range, incidence and remission via a lookup table; docs/remission.md).</description>
  </class>
  <class name="vegetation_nav/VibrationLabeller" type="vegetation_nav::VibrationLabellerNodelet"
         base_class_type="nodelet::Nodelet">
    <description>Self-supervised labels (Wurm et al. 2009, Sec. V): imu/data + odom -> vibration
      windows classified by an RBF SVM; the sweep points (sweep, PointCloud2) the wheels rolled
      over get the window's class -> labels (PointCloud2: x y z range incidence remission label
      probability) and the training-set CSV (docs/vibration.md).</description>
  </class>
  <class name="vegetation_nav/GlobalPlanner" type="vegetation_nav::GlobalPlannerNodelet"
         base_class_type="nodelet::Nodelet">
    <description>OMPL planner over the vegetation cost grid (Wurm et al. 2009, Sec. VI-D): cost
      (nav_msgs/OccupancyGrid) + goal (geometry_msgs/PoseStamped, e.g. rviz's 2D Nav Goal) + tf
      map&lt;-base_link -> path (nav_msgs/Path) and planner_status (std_msgs/String); replans on a
      timer and when a map update blocks or worsens the path (docs/planning.md).</description>
  </class>
  <class name="vegetation_nav/PathFollower" type="vegetation_nav::PathFollowerNodelet"
         base_class_type="nodelet::Nodelet">
    <description>Pure pursuit on path (nav_msgs/Path) with the robot pose from tf -> cmd_vel
      (geometry_msgs/Twist) and follower_status; stops for lethal cells of cost ahead, an empty
      or stale path and a missing robot pose (docs/planning.md).</description>
  </class>
  <class name="vegetation_nav/TraversabilityGrid" type="vegetation_nav::TraversabilityGridNodelet"
         base_class_type="nodelet::Nodelet">
    <description>Hata-Wolf traversability (CERMA 2009): sweep (PointCloud2, fixed frame) + tf ->
      traversability / traversability_relative (OccupancyGrid, 100 * (1 - index) of methods 1
      and 2), terrain_classes (OccupancyGrid of the terrain MLP's classes) and terrain_image
      (rgb8, the paper's legend); docs/traversability.md.</description>
  </class>
  <class name="vegetation_nav/VegetationMap" type="vegetation_nav::VegetationMapNodelet"
         base_class_type="nodelet::Nodelet">
    <description>The vegetation map (Wurm et al. 2009, Sec. V-B): classified sweeps
      (PointCloud2 with p_vegetation) + tf -> an OctoMap tree with vegetation log-odds per
      voxel (eq. 12), multi-level surface patches and the 2D layers vegetation / elevation /
      cost (OccupancyGrid), surfaces (PointCloud2), markers (cubes); services ~save, ~reset;
      ~map_file resumed at start and autosaved (docs/map.md).</description>
  </class>
  <class name="vegetation_nav/OdometryTf" type="vegetation_nav::OdometryTfNodelet"
         base_class_type="nodelet::Nodelet">
    <description>odom (nav_msgs/Odometry) -> tf header.frame_id -> child_frame_id, for bags or
      base drivers that carry the odometry topic but not its tf (robot.launch odom_tf:=true;
      docs/robot.md).</description>
  </class>
  <class name="vegetation_nav/StaticTransform" type="vegetation_nav::StaticTransformNodelet"
         base_class_type="nodelet::Nodelet">
    <description>One static tf ~parent_frame -> ~child_frame (~x ~y ~z, ~roll ~pitch ~yaw) on
      /tf_static: tf2_ros's static_transform_publisher, which Debian's ROS lacks (robot.launch:
      fixed tilt, map -> odom).</description>
  </class>
</library>
