<launch>
  <!-- Hata-Wolf traversability grid: sweep (PointCloud2 from the SweepAssembler) + tf ->
       traversability, traversability_relative, terrain_classes (OccupancyGrid), terrain_image
       (rgb8). See docs/traversability.md. Every parameter with its default:
       config/traversability_grid.yaml (`rosrun vegetation_nav print_config traversability_grid`);
       the args below left empty keep it. phi_m is also tunable at run time
       (dynamic_reconfigure, cfg/TraversabilityGridReconfigure.cfg). -->
  <arg name="manager" default="" doc="Name of a running nodelet manager to load into; empty = start a standalone nodelet"/>
  <arg name="bond" default="" doc="Extra nodelet load args, e.g. --no-bond (tests)"/>
  <arg name="machine" default="" doc="roslaunch machine to run on (a machine tag declared by the including launch file); empty = this one"/>
  <arg name="launch_prefix" default="" doc="Node launch-prefix (gdb -ex run --args, valgrind, a wait script)"/>
  <arg name="config" default="$(find vegetation_nav)/config/traversability_grid.yaml" doc="Parameter file loaded first (the defaults, or your own)"/>
  <arg name="sweep" default="sweep" doc="Input topic: sweep cloud in the fixed frame (x y z ...); the grids are in that frame"/>
  <arg name="traversability" default="traversability" doc="Output topic: method-1 index as OccupancyGrid, 100 * (1 - index)"/>
  <arg name="traversability_relative" default="traversability_relative" doc="Output topic: method-2 index as OccupancyGrid"/>
  <arg name="terrain_classes" default="terrain_classes" doc="Output topic: the MLP's terrain classes (OccupancyGrid), needs model"/>
  <arg name="terrain_image" default="terrain_image" doc="Output topic: sensor_msgs/Image rgb8 in the paper's legend"/>
  <arg name="model" default="" doc="Terrain MLP file written by train_mlp (PREFIX_h4.mlp ...); empty = no terrain_classes"/>
  <arg name="base_frame" default="" doc="Robot frame: its pose at the sweep stamp is the robot's plane (config: base_link)"/>
  <arg name="resolution_m" default="" doc="[m] cell edge (config: 0.05, the paper's)"/>
  <arg name="size_cells" default="" doc="Window edge in cells, robot-centred, scrolling (config: 400)"/>
  <arg name="phi_m" default="" doc="[m] index 0 above this (config: 0.1, the paper's)"/>
  <arg name="max_range_m" default="" doc="[m] ignore points farther from the robot, 0 = the whole window (config: 5)"/>
  <arg name="line_ground_reference" default="" doc="Per scan line, heights relative to the corridor ground ahead: unmodelled pitch and roll (config: true)"/>
  <arg name="lazy" default="" doc="Subscribe to the sweep only while an output has subscribers (config: true)"/>

  <arg name="_mode" value="$(eval 'load' if manager else 'standalone')"/>
  <node pkg="nodelet" type="nodelet" name="traversability_grid" machine="$(arg machine)" launch-prefix="$(arg launch_prefix)"
        args="$(arg _mode) vegetation_nav/TraversabilityGrid $(arg manager) $(arg bond)" output="screen">
    <remap from="sweep" to="$(arg sweep)"/>
    <remap from="traversability" to="$(arg traversability)"/>
    <remap from="traversability_relative" to="$(arg traversability_relative)"/>
    <remap from="terrain_classes" to="$(arg terrain_classes)"/>
    <remap from="terrain_image" to="$(arg terrain_image)"/>
    <rosparam file="$(arg config)" command="load"/>
    <param name="model" value="$(arg model)" type="str"/>
    <param if="$(eval base_frame != '')" name="base_frame" value="$(arg base_frame)"/>
    <param if="$(eval resolution_m != '')" name="resolution_m" value="$(arg resolution_m)" type="double"/>
    <param if="$(eval size_cells != '')" name="size_cells" value="$(arg size_cells)" type="int"/>
    <param if="$(eval phi_m != '')" name="phi_m" value="$(arg phi_m)" type="double"/>
    <param if="$(eval max_range_m != '')" name="max_range_m" value="$(arg max_range_m)" type="double"/>
    <param if="$(eval line_ground_reference != '')" name="line_ground_reference" value="$(arg line_ground_reference)" type="bool"/>
    <param if="$(eval lazy != '')" name="lazy" value="$(arg lazy)" type="bool"/>
  </node>
</launch>
