<launch>
  <!-- The vegetation map: classified (PointCloud2 with p_vegetation) + tf map <- cloud frame
       -> vegetation / elevation / cost (OccupancyGrid), surfaces (PointCloud2), markers
       (MarkerArray); services ~save, ~reset; ~map_file resumed at start and autosaved.
       Every parameter and its default: config/vegetation_map.yaml (`rosrun vegetation_nav
       print_config vegetation_map`), docs/map.md; the args below left empty keep it. The
       vegetation clamps are also tunable at run time (dynamic_reconfigure,
       cfg/VegetationMapReconfigure.cfg). -->
  <arg name="manager" default="" doc="Name of a running nodelet manager to load into; empty = start a standalone nodelet"/>
  <arg name="bond" default="" doc="Extra nodelet load args, e.g. --no-bond (tests)"/>
  <arg name="machine" default="" doc="roslaunch machine to run on (a machine tag declared by the including launch file); empty = this one"/>
  <arg name="launch_prefix" default="" doc="Node launch-prefix (gdb -ex run --args, valgrind, a wait script)"/>
  <arg name="config" default="$(find vegetation_nav)/config/vegetation_map.yaml" doc="Parameter file loaded first (the defaults, or your own)"/>
  <arg name="classified" default="classified" doc="Input topic: classified sweeps (RemissionClassifier output)"/>
  <arg name="vegetation" default="vegetation" doc="Output topic: OccupancyGrid, 0..100 = P(v) of the drivable surface, -1 unknown (latched)"/>
  <arg name="elevation" default="elevation" doc="Output topic: OccupancyGrid of the surface height (latched)"/>
  <arg name="cost" default="cost" doc="Output topic: OccupancyGrid, 0..vegetation_cost_max vegetation cost, 100 lethal (latched; the GlobalPlanner's input)"/>
  <arg name="surfaces" default="surfaces" doc="Output topic: PointCloud2 of the surface patches near the last sweep"/>
  <arg name="markers" default="markers" doc="Output topic: MarkerArray, the map as cubes blue (street) to green (vegetation)"/>
  <arg name="frame_id" default="" doc="Map frame; tf must know frame_id &lt;- the clouds' frame, e.g. map -> odom (config: map)"/>
  <arg name="map_file" default="" doc="Map file: resumed at start (a refused file is moved aside), autosaved, written by ~save; empty = none"/>
  <arg name="autosave_period" default="" doc="[s] autosave period while the map changes, 0 = only ~save and shutdown (config: 30)"/>
  <arg name="ray_casting" default="" doc="Clear free space along the beams (config: false)"/>
  <arg name="vegetation_lethal_probability" default="" doc="P(v) at or above this is lethal in the cost grid; > 1 = never, e.g. 0.5 for a robot that must not drive on grass (config: 2)"/>
  <arg name="max_step" default="" doc="[m] a larger height step to a neighbour is lethal (config: 0.15)"/>
  <arg name="obstacle_min_height" default="" doc="[m] a drivable patch this tall is an obstacle (config: 0.25)"/>

  <arg name="_mode" value="$(eval 'load' if manager else 'standalone')"/>
  <node pkg="nodelet" type="nodelet" name="vegetation_map" machine="$(arg machine)" launch-prefix="$(arg launch_prefix)"
        args="$(arg _mode) vegetation_nav/VegetationMap $(arg manager) $(arg bond)" output="screen">
    <rosparam command="load" file="$(arg config)"/>
    <remap from="classified" to="$(arg classified)"/>
    <remap from="vegetation" to="$(arg vegetation)"/>
    <remap from="elevation" to="$(arg elevation)"/>
    <remap from="cost" to="$(arg cost)"/>
    <remap from="surfaces" to="$(arg surfaces)"/>
    <remap from="markers" to="$(arg markers)"/>
    <param name="map_file" value="$(arg map_file)" type="str"/>
    <param if="$(eval frame_id != '')" name="frame_id" value="$(arg frame_id)"/>
    <param if="$(eval autosave_period != '')" name="autosave_period_s" value="$(arg autosave_period)" type="double"/>
    <param if="$(eval ray_casting != '')" name="ray_casting" value="$(arg ray_casting)" type="bool"/>
    <param if="$(eval vegetation_lethal_probability != '')" name="vegetation_lethal_probability" value="$(arg vegetation_lethal_probability)" type="double"/>
    <param if="$(eval max_step != '')" name="max_step" value="$(arg max_step)" type="double"/>
    <param if="$(eval obstacle_min_height != '')" name="obstacle_min_height" value="$(arg obstacle_min_height)" type="double"/>
  </node>
</launch>
