<launch>
  <!-- Hata-Wolf traversability grid: sweep (PointCloud2 from the SweepAssembler) + tf ->
       traversability, traversability_relative, terrain_classes (OccupancyGrid), terrain_image
       (rgb8). See docs/traversability.md. -->
  <arg name="manager" default="" doc="Name of a running nodelet manager to load into; empty = start a standalone nodelet"/>
  <arg name="bond" default="" doc="Extra nodelet load args, e.g. --no-bond (tests)"/>
  <arg name="sweep" default="sweep" doc="Input topic: sweep cloud in the fixed frame (x y z ...)"/>
  <arg name="model" default="" doc="Terrain MLP file written by train_mlp (PREFIX_h4.mlp ...); empty = no terrain_classes"/>
  <arg name="base_frame" default="base_link" doc="Robot frame: its pose at the sweep stamp is the robot's plane"/>
  <arg name="resolution_m" default="0.05" doc="[m] cell edge (paper: 5 cm)"/>
  <arg name="size_cells" default="400" doc="Window edge in cells (robot-centred, scrolling)"/>
  <arg name="phi_m" default="0.10" doc="[m] index 0 above this (paper: 0.10)"/>
  <arg name="max_range_m" default="5.0" doc="[m] ignore points farther from the robot (0 = the whole window)"/>
  <arg name="line_ground_reference" default="true" doc="Per scan line, heights relative to the corridor ground ahead (unmodelled pitch and roll)"/>
  <arg name="lazy" default="true" doc="Subscribe to the sweep only while an output has subscribers"/>

  <arg name="_mode" value="$(eval 'load' if manager else 'standalone')"/>
  <node pkg="nodelet" type="nodelet" name="traversability_grid"
        args="$(arg _mode) vegetation_nav/TraversabilityGrid $(arg manager) $(arg bond)" output="screen">
    <remap from="sweep" to="$(arg sweep)"/>
    <param name="model" value="$(arg model)"/>
    <param name="base_frame" value="$(arg base_frame)"/>
    <param name="resolution_m" value="$(arg resolution_m)"/>
    <param name="size_cells" value="$(arg size_cells)"/>
    <param name="phi_m" value="$(arg phi_m)"/>
    <param name="max_range_m" value="$(arg max_range_m)"/>
    <param name="line_ground_reference" value="$(arg line_ground_reference)"/>
    <param name="lazy" value="$(arg lazy)"/>
  </node>
</launch>
