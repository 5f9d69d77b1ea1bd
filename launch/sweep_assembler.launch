<launch>
  <!-- Tilting LMS291 scans + tf -> one organized PointCloud2 per sweep in the fixed frame
       (fields x y z remission range incidence beam scan). See docs/sweep_assembler.md. -->
  <arg name="manager" default="" doc="Name of a running nodelet manager to load into (zero-copy to the other stages); empty = start a standalone nodelet"/>
  <arg name="bond" default="" doc="Extra load args, e.g. --no-bond (tests)"/>
  <arg name="scan" default="scan" doc="Input topic: sensor_msgs/LaserScan with intensities = raw remission"/>
  <arg name="sweep" default="sweep" doc="Output topic: sensor_msgs/PointCloud2, one per sweep, organized scan lines x beams"/>
  <arg name="mode" default="nodding" doc="nodding: a sweep ends when the tilt reverses (pan-tilt +50..-30 deg); fixed: every scans_per_sweep lines or distance_per_sweep metres"/>
  <arg name="fixed_frame" default="odom" doc="Frame of the output points (each line is transformed at its own stamp)"/>
  <arg name="base_frame" default="base_link" doc="Robot frame; the tilt is the pitch of laser in it (nodding mode)"/>
  <arg name="scans_per_sweep" default="75" doc="Fixed mode: lines per sweep (0 = off)"/>
  <arg name="distance_per_sweep" default="0.0" doc="[m] fixed mode: laser travel per sweep (0 = off)"/>
  <arg name="min_range" default="0.05" doc="[m] closer returns are dropped (also below the scan's range_min)"/>
  <arg name="max_range" default="0.0" doc="[m] farther returns are dropped; 0 = the scan's range_max"/>
  <arg name="lazy" default="true" doc="Subscribe to scans only while the sweep topic has subscribers"/>
  <arg name="debug_publish_ptr" default="false" doc="Publish the address of every published cloud on ~debug/published_ptr (zero-copy test)"/>

  <arg name="_mode" value="$(eval 'load' if manager else 'standalone')"/>
  <node pkg="nodelet" type="nodelet" name="sweep_assembler"
        args="$(arg _mode) vegetation_nav/SweepAssembler $(arg manager) $(arg bond)" output="screen">
    <remap from="scan" to="$(arg scan)"/>
    <remap from="sweep" to="$(arg sweep)"/>
    <param name="mode" value="$(arg mode)"/>
    <param name="fixed_frame" value="$(arg fixed_frame)"/>
    <param name="base_frame" value="$(arg base_frame)"/>
    <param name="scans_per_sweep" value="$(arg scans_per_sweep)"/>
    <param name="distance_per_sweep" value="$(arg distance_per_sweep)"/>
    <param name="min_range" value="$(arg min_range)"/>
    <param name="max_range" value="$(arg max_range)"/>
    <param name="lazy" value="$(arg lazy)"/>
    <param name="debug_publish_ptr" value="$(arg debug_publish_ptr)"/>
  </node>
</launch>
