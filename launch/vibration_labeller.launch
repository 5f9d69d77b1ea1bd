<launch>
  <!-- Self-supervised labelling: vibration windows (imu/data, odom) label the sweep points the
       wheels drive over; writes the training set for train_remission. See docs/vibration.md.
       Every parameter with its default: config/vibration_labeller.yaml (`rosrun vegetation_nav
       print_config vibration_labeller`); the args below left empty keep it. -->
  <arg name="manager" default="" doc="Name of a running nodelet manager to load into; empty = start a standalone nodelet"/>
  <arg name="bond" default="" doc="Extra nodelet load args, e.g. --no-bond (tests)"/>
  <arg name="machine" default="" doc="roslaunch machine to run on (a machine tag declared by the including launch file); empty = this one"/>
  <arg name="launch_prefix" default="" doc="Node launch-prefix (gdb -ex run --args, valgrind, a wait script)"/>
  <arg name="config" default="$(find vegetation_nav)/config/vibration_labeller.yaml" doc="Parameter file loaded first (the defaults, or your own)"/>
  <arg name="model" default="" doc="Vibration model prefix written by train_vibration (PREFIX.model/.meta); required"/>
  <arg name="training_set" default="$(env HOME)/.ros/training_set.csv" doc="Training-set CSV, rewritten atomically every flush_period_s seconds"/>
  <arg name="imu" default="imu/data" doc="Input topic: sensor_msgs/Imu"/>
  <arg name="odom" default="odom" doc="Input topic: nav_msgs/Odometry, pose in the sweeps' fixed frame"/>
  <arg name="sweep" default="sweep" doc="Input topic: PointCloud2 sweeps from the SweepAssembler (fixed frame)"/>
  <arg name="labels" default="labels" doc="Output topic: PointCloud2 of the labelled points"/>
  <arg name="wheel_track" default="" doc="[m] left-right wheel distance (config: 0.4, Pioneer 2AT)"/>
  <arg name="wheelbase" default="" doc="[m] front-rear axle distance (config: 0.3)"/>
  <arg name="border_distance" default="" doc="[m] samples this close to a class change are dropped (config: 1)"/>
  <arg name="min_probability" default="" doc="Windows less confident than this give no samples (config: 0.8)"/>
  <arg name="flush_period_s" default="" doc="[s] training-set rewrite period (config: 5)"/>
  <arg name="append" default="" doc="Keep the samples already in training_set (config: true)"/>

  <arg name="_mode" value="$(eval 'load' if manager else 'standalone')"/>
  <node pkg="nodelet" type="nodelet" name="vibration_labeller" machine="$(arg machine)" launch-prefix="$(arg launch_prefix)"
        args="$(arg _mode) vegetation_nav/VibrationLabeller $(arg manager) $(arg bond)" output="screen">
    <remap from="imu/data" to="$(arg imu)"/>
    <remap from="odom" to="$(arg odom)"/>
    <remap from="sweep" to="$(arg sweep)"/>
    <remap from="labels" to="$(arg labels)"/>
    <rosparam file="$(arg config)" command="load"/>
    <param name="model" value="$(arg model)" type="str"/>
    <param name="training_set" value="$(arg training_set)" type="str"/>
    <param if="$(eval wheel_track != '')" name="wheel_track" value="$(arg wheel_track)" type="double"/>
    <param if="$(eval wheelbase != '')" name="wheelbase" value="$(arg wheelbase)" type="double"/>
    <param if="$(eval border_distance != '')" name="border_distance" value="$(arg border_distance)" type="double"/>
    <param if="$(eval min_probability != '')" name="min_probability" value="$(arg min_probability)" type="double"/>
    <param if="$(eval flush_period_s != '')" name="flush_period_s" value="$(arg flush_period_s)" type="double"/>
    <param if="$(eval append != '')" name="append" value="$(arg append)" type="bool"/>
  </node>
</launch>
