<launch>
  <!-- Self-supervised labelling: vibration windows (imu/data, odom) label the sweep points the
       wheels drive over; writes the training set for train_remission. -->
  <arg name="model" default="" doc="vibration model prefix written by train_vibration (PREFIX.model/.meta); required"/>
  <arg name="training_set" default="$(env HOME)/.ros/training_set.csv"
       doc="training-set CSV, rewritten atomically every flush_period_s seconds"/>
  <arg name="bond" default="" doc="extra nodelet load args, e.g. --no-bond (tests)"/>
  <arg name="manager" default="" doc="existing nodelet manager to load into; empty = start a standalone nodelet"/>
  <arg name="imu" default="imu/data" doc="sensor_msgs/Imu topic"/>
  <arg name="odom" default="odom" doc="nav_msgs/Odometry topic (pose in the sweeps' fixed frame)"/>
  <arg name="sweep" default="sweep" doc="PointCloud2 sweeps from the SweepAssembler"/>
  <arg name="labels" default="labels" doc="output PointCloud2 of labelled points"/>
  <arg name="wheel_track" default="0.40" doc="[m] left-right wheel distance (Pioneer 2AT 0.40)"/>
  <arg name="wheelbase" default="0.30" doc="[m] front-rear axle distance"/>
  <arg name="border_distance" default="1.0" doc="[m] samples this close to a class change are dropped"/>
  <arg name="min_probability" default="0.8" doc="windows less confident than this give no samples"/>
  <arg name="flush_period_s" default="5.0" doc="[s] training-set rewrite period"/>
  <arg name="append" default="true" doc="keep the samples already in training_set"/>

  <arg if="$(eval manager == '')" name="cmd" value="standalone vegetation_nav/VibrationLabeller"/>
  <arg unless="$(eval manager == '')" name="cmd" value="load vegetation_nav/VibrationLabeller $(arg manager) $(arg bond)"/>
  <node pkg="nodelet" type="nodelet" name="vibration_labeller" args="$(arg cmd)" output="screen">
    <remap from="imu/data" to="$(arg imu)"/>
    <remap from="odom" to="$(arg odom)"/>
    <remap from="sweep" to="$(arg sweep)"/>
    <remap from="labels" to="$(arg labels)"/>
    <param name="model" value="$(arg model)"/>
    <param name="training_set" value="$(arg training_set)"/>
    <param name="wheel_track" value="$(arg wheel_track)"/>
    <param name="wheelbase" value="$(arg wheelbase)"/>
    <param name="border_distance" value="$(arg border_distance)"/>
    <param name="min_probability" value="$(arg min_probability)"/>
    <param name="flush_period_s" value="$(arg flush_period_s)"/>
    <param name="append" value="$(arg append)"/>
  </node>
</launch>
