<launch>
  <!-- The paper's Fig. 8 live (docs/planning.md, "navigation_demo"): the simulated Powerbot
       (sim_live, scenario navigation) with no prior map; a goal 80 m ahead, a lawn between,
       the street around it. One nodelet manager runs the pipeline:
         scan + tf -> SweepAssembler (fixed, 75 lines) -> sweep -> RemissionClassifier
         -> classified -> VegetationMap -> cost -> GlobalPlanner (+ goal) -> path
         -> PathFollower -> cmd_vel -> sim_live.
       A remission model is needed: evaluate_navigation trains the Pioneer's self-supervised
       model on other worlds and writes it with its save-model option (the command is in
       docs/planning.md); the default remission_model is where that command puts it.
       With rviz:=true, rviz shows the map cubes, the cost grid and the path. -->
  <arg name="manager" default="navigation_manager" doc="Name of the nodelet manager all pipeline stages share"/>
  <arg name="bond" default="" doc="Extra nodelet load args; tests pass --no-bond"/>
  <arg name="seed" default="2" doc="Navigation world (street layout, lawn, noise)"/>
  <arg name="rate" default="1.0" doc="Sim seconds per wall second (0 = as fast as the CPU allows)"/>
  <arg name="remission_model" default="$(optenv HOME /tmp)/.ros/navigation_model" doc="Remission model prefix (PREFIX.model + PREFIX.meta); empty = no classifier is loaded here (a test loads its own)"/>
  <arg name="goal_ahead_m" default="80.0" doc="[m] a goal this far straight ahead of the robot is sent once tf knows its pose (0 = none: use rviz's 2D Nav Goal)"/>
  <arg name="vegetation_weight" default="10.0" doc="Extra planning cost per metre on vegetation, in metres of street (0 = the foil: straight over the lawn)"/>
  <arg name="window_margin_m" default="15.0" doc="[m] unknown cells around map, robot and goal: the planner explores beyond the map (the robot has none at start)"/>
  <arg name="cost_increase_factor" default="" doc="Replan at once when a map update raises the remaining path's cost by this factor (empty = config: 1.5)"/>
  <arg name="max_step" default="" doc="[m] VegetationMap: larger steps are lethal (empty = config: 0.15; with 0.1 m voxels the 12 cm kerbs then fence the street in places; 0.3 makes them drivable)"/>
  <arg name="obstacle_min_height" default="" doc="[m] VegetationMap: taller drivable patches are obstacles (empty = config: 0.25, which a kerb with grass on top can reach; 0.5 = none)"/>
  <arg name="time_budget_s" default="1.0" doc="[s] OMPL time per solve (wall time)"/>
  <arg name="max_speed" default="0.6" doc="[m/s] PathFollower speed limit"/>
  <arg name="map_file" default="" doc="VegetationMap file: resumed at start and autosaved; empty = start with no map, as in the paper"/>
  <arg name="rviz" default="false" doc="Start rviz with rviz/vegetation_nav.rviz"/>

  <include file="$(find vegetation_nav)/launch/sim_live.launch">
    <arg name="scenario" value="navigation"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="rate" value="$(arg rate)"/>
    <arg name="truth_scans" value="false"/>
  </include>

  <node pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen"/>

  <include file="$(find vegetation_nav)/launch/sweep_assembler.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="bond" value="$(arg bond)"/>
    <arg name="mode" value="fixed"/>
    <arg name="scans_per_sweep" value="75"/>
    <arg name="fixed_frame" value="odom"/>
    <arg name="lazy" value="true"/>
  </include>

  <include if="$(eval remission_model != '')" file="$(find vegetation_nav)/launch/remission_classifier.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="bond" value="$(arg bond)"/>
    <arg name="model" value="$(arg remission_model)"/>
  </include>

  <include file="$(find vegetation_nav)/launch/vegetation_map.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="bond" value="$(arg bond)"/>
    <arg name="map_file" value="$(arg map_file)"/>
    <arg name="max_step" value="$(arg max_step)"/>
    <arg name="obstacle_min_height" value="$(arg obstacle_min_height)"/>
  </include>

  <include file="$(find vegetation_nav)/launch/global_planner.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="bond" value="$(arg bond)"/>
    <arg name="vegetation_weight" value="$(arg vegetation_weight)"/>
    <arg name="window_margin_m" value="$(arg window_margin_m)"/>
    <arg name="time_budget_s" value="$(arg time_budget_s)"/>
    <arg name="cost_increase_factor" value="$(arg cost_increase_factor)"/>
  </include>

  <include file="$(find vegetation_nav)/launch/path_follower.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="bond" value="$(arg bond)"/>
    <arg name="max_speed" value="$(arg max_speed)"/>
  </include>

  <node if="$(eval float(goal_ahead_m) > 0)" pkg="vegetation_nav" type="send_goal" name="send_goal" output="screen">
    <remap from="goal" to="/move_base_simple/goal"/>
    <param name="ahead_m" value="$(arg goal_ahead_m)" type="double"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(find vegetation_nav)/rviz/vegetation_nav.rviz"/>
</launch>
