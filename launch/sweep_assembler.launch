<launch>
  <!-- Tilting LMS291 scans + tf -> one organized PointCloud2 per sweep in the fixed frame
       (fields x y z remission range incidence beam scan). See docs/sweep_assembler.md. Every
       parameter with its default: config/sweep_assembler.yaml
       (`rosrun vegetation_nav print_config sweep_assembler`); the args below left empty keep it. -->
  <arg name="manager" default="" doc="Name of a running nodelet manager to load into (zero-copy to the other stages); empty = start a standalone nodelet"/>
  <arg name="bond" default="" doc="Extra load args, e.g. --no-bond (tests)"/>
  <arg name="machine" default="" doc="roslaunch machine to run on (a machine tag declared by the including launch file); empty = this one"/>
  <arg name="launch_prefix" default="" doc="Node launch-prefix (gdb -ex run --args, valgrind, a wait script)"/>
  <arg name="config" default="$(find vegetation_nav)/config/sweep_assembler.yaml" doc="Parameter file loaded first (the defaults, or your own)"/>
  <arg name="scan" default="scan" doc="Input topic: sensor_msgs/LaserScan with intensities = raw remission"/>
  <arg name="joint_states" default="joint_states" doc="Input topic (tilt_source joint): sensor_msgs/JointState of the pan-tilt unit"/>
  <arg name="sweep" default="sweep" doc="Output topic: sensor_msgs/PointCloud2, one per sweep, organized scan lines x beams"/>
  <arg name="fixed_frame" default="" doc="Frame of the output points, each line transformed at its own stamp (config: odom)"/>
  <arg name="base_frame" default="" doc="Robot frame; the tilt is the pitch of laser in it, nodding mode (config: base_link)"/>
  <arg name="mode" default="" doc="nodding: a sweep ends when the tilt reverses (pan-tilt +50..-30 deg); fixed: every scans_per_sweep lines or distance_per_sweep metres (config: nodding)"/>
  <arg name="scans_per_sweep" default="" doc="Fixed mode: lines per sweep, 0 = off (config: 75)"/>
  <arg name="distance_per_sweep" default="" doc="[m] fixed mode: laser travel per sweep, 0 = off (config: 0)"/>
  <arg name="min_range" default="" doc="[m] closer returns are dropped, also below the scan's range_min (config: 0.05)"/>
  <arg name="max_range" default="" doc="[m] farther returns are dropped; 0 = the scan's range_max (config: 0)"/>
  <arg name="lazy" default="" doc="Subscribe to scans only while the sweep topic has subscribers (config: true)"/>
  <arg name="debug_publish_ptr" default="" doc="Publish the address of every published cloud on ~debug/published_ptr, zero-copy test (config: false)"/>

  <arg name="_mode" value="$(eval 'load' if manager else 'standalone')"/>
  <node pkg="nodelet" type="nodelet" name="sweep_assembler" machine="$(arg machine)" launch-prefix="$(arg launch_prefix)"
        args="$(arg _mode) vegetation_nav/SweepAssembler $(arg manager) $(arg bond)" output="screen">
    <remap from="scan" to="$(arg scan)"/>
    <remap from="joint_states" to="$(arg joint_states)"/>
    <remap from="sweep" to="$(arg sweep)"/>
    <rosparam file="$(arg config)" command="load"/>
    <param if="$(eval fixed_frame != '')" name="fixed_frame" value="$(arg fixed_frame)"/>
    <param if="$(eval base_frame != '')" name="base_frame" value="$(arg base_frame)"/>
    <param if="$(eval mode != '')" name="mode" value="$(arg mode)"/>
    <param if="$(eval scans_per_sweep != '')" name="scans_per_sweep" value="$(arg scans_per_sweep)" type="int"/>
    <param if="$(eval distance_per_sweep != '')" name="distance_per_sweep" value="$(arg distance_per_sweep)" type="double"/>
    <param if="$(eval min_range != '')" name="min_range" value="$(arg min_range)" type="double"/>
    <param if="$(eval max_range != '')" name="max_range" value="$(arg max_range)" type="double"/>
    <param if="$(eval lazy != '')" name="lazy" value="$(arg lazy)" type="bool"/>
    <param if="$(eval debug_publish_ptr != '')" name="debug_publish_ptr" value="$(arg debug_publish_ptr)" type="bool"/>
  </node>
</launch>
