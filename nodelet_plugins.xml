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
  <class name="vegetation_nav/VegetationMap" type="vegetation_nav::VegetationMapNodelet"
         base_class_type="nodelet::Nodelet">
    <description>The vegetation map (Wurm et al. 2009, Sec. V-B): classified sweeps
      (PointCloud2 with p_vegetation) + tf -> an OctoMap tree with vegetation log-odds per
      voxel (eq. 12), multi-level surface patches and the 2D layers vegetation / elevation /
      cost (OccupancyGrid), surfaces (PointCloud2), markers (cubes); services ~save, ~reset;
      ~map_file resumed at start and autosaved (docs/map.md).</description>
  </class>
</library>
