<launch>
  <!-- The vegetation map: classified (PointCloud2 with p_vegetation) + tf map <- cloud frame
       -> vegetation / elevation / cost (OccupancyGrid), surfaces (PointCloud2), markers
       (MarkerArray); services ~save, ~reset; ~map_file resumed at start and autosaved.
       Every parameter and its default: config/vegetation_map.yaml; docs/map.md. -->
  <arg name="manager" default="" doc="Name of a running nodelet manager to load into; empty = start a standalone nodelet"/>
  <arg name="bond" default="" doc="Extra nodelet load args, e.g. --no-bond (tests)"/>
  <arg name="classified" default="classified" doc="Input topic: classified sweeps (RemissionClassifier output)"/>
  <arg name="frame_id" default="map" doc="Map frame; tf must know frame_id &lt;- the clouds' frame (e.g. map -> odom)"/>
  <arg name="map_file" default="" doc="Map file: resumed at start (a refused file is moved aside), autosaved, written by ~save; empty = none"/>
  <arg name="autosave_period" default="30.0" doc="[s] autosave period while the map changes (0 = only ~save and shutdown)"/>
  <arg name="ray_casting" default="false" doc="Clear free space along the beams (needs per-line origins; classified clouds carry none, so off)"/>
  <arg name="vegetation_lethal_probability" default="2.0" doc="P(v) at or above this is lethal in the cost grid (> 1 = never; e.g. 0.5 for a robot that must not drive on grass)"/>
  <arg name="max_step" default="" doc="[m] a larger height step to a neighbour is lethal (config: 0.15)"/>
  <arg name="obstacle_min_height" default="" doc="[m] a drivable patch this tall is an obstacle (config: 0.25)"/>
  <arg name="config" default="$(find vegetation_nav)/config/vegetation_map.yaml" doc="Parameter file loaded first (the defaults)"/>

  <arg name="_mode" value="$(eval 'load' if manager else 'standalone')"/>
  <node pkg="nodelet" type="nodelet" name="vegetation_map"
        args="$(arg _mode) vegetation_nav/VegetationMap $(arg manager) $(arg bond)" output="screen">
    <rosparam command="load" file="$(arg config)"/>
    <remap from="classified" to="$(arg classified)"/>
    <param name="frame_id" value="$(arg frame_id)"/>
    <param name="map_file" value="$(arg map_file)"/>
    <param name="autosave_period_s" value="$(arg autosave_period)"/>
    <param name="ray_casting" value="$(arg ray_casting)"/>
    <param name="vegetation_lethal_probability" value="$(arg vegetation_lethal_probability)"/>
    <param if="$(eval max_step != '')" name="max_step" value="$(arg max_step)" type="double"/>
    <param if="$(eval obstacle_min_height != '')" name="obstacle_min_height" value="$(arg obstacle_min_height)" type="double"/>
  </node>
</launch>
