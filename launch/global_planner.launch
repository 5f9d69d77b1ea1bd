<launch>
  <!-- OMPL global planner over the vegetation cost grid (paper Sec. VI-D): cost
       (OccupancyGrid) + goal (PoseStamped) + tf <grid frame> <- robot_frame -> path + planner_status.
       See docs/planning.md. Every parameter with its default: config/global_planner.yaml
       (`rosrun vegetation_nav print_config global_planner`); the args below left empty keep it. -->
  <arg name="manager" default="" doc="Name of a running nodelet manager to load into; empty = start a standalone nodelet"/>
  <arg name="bond" default="" doc="Extra nodelet load args, e.g. --no-bond (tests)"/>
  <arg name="machine" default="" doc="roslaunch machine to run on (a machine tag declared by the including launch file); empty = this one"/>
  <arg name="launch_prefix" default="" doc="Node launch-prefix (gdb -ex run --args, valgrind, a wait script)"/>
  <arg name="config" default="$(find vegetation_nav)/config/global_planner.yaml" doc="Parameter file loaded first (the defaults, or your own)"/>
  <arg name="cost" default="cost" doc="Input: nav_msgs/OccupancyGrid (-1 unknown, 0..cost_full_value vegetation cost, >= cost_lethal_value lethal; the VegetationMap's cost layer). Its frame is the planning frame"/>
  <arg name="goal" default="/move_base_simple/goal" doc="Input: geometry_msgs/PoseStamped goals (default: rviz's 2D Nav Goal); any frame tf can relate to the grid's"/>
  <arg name="path" default="path" doc="Output: nav_msgs/Path in the grid's frame (latched; empty = no path, stop); re-published every replan_period_s"/>
  <arg name="status" default="planner_status" doc="Output: std_msgs/String (latched): idle, solved, goal_reached, unreachable_goal, goal_off_map, goal_invalid, start_invalid, no_map, no_tf, timed_out"/>
  <arg name="robot_frame" default="" doc="Robot frame whose pose in the grid's frame is the start (config: base_link)"/>
  <arg name="planner" default="" doc="rrtstar | informed_rrtstar | bitstar | prmstar (config: bitstar)"/>
  <arg name="time_budget_s" default="" doc="[s] OMPL time per solve (config: 1)"/>
  <arg name="vegetation_weight" default="" doc="Extra cost per metre on vegetation, in metres of street (config: 10)"/>
  <arg name="unknown_cost" default="" doc="Extra cost per metre over unknown cells: optimistic exploration (config: 0.5)"/>
  <arg name="robot_radius_m" default="" doc="[m] obstacle inflation (config: 0.4)"/>
  <arg name="replan_period_s" default="" doc="[s] periodic replanning (config: 2; 0 = only on goals and map changes)"/>
  <arg name="cost_full_value" default="" doc="Grid value of vegetation cost 1: the map's vegetation_cost_max (config: 80)"/>
  <arg name="cost_increase_factor" default="" doc="Replan at once when a map update raises the remaining path's cost by this factor (config: 1.5)"/>
  <arg name="window_margin_m" default="" doc="[m] unknown cells around map, robot and goal, so goals beyond the map are planned for (config: 0 = refused as goal_off_map)"/>

  <arg name="_mode" value="$(eval 'load' if manager else 'standalone')"/>
  <node pkg="nodelet" type="nodelet" name="global_planner" machine="$(arg machine)" launch-prefix="$(arg launch_prefix)"
        args="$(arg _mode) vegetation_nav/GlobalPlanner $(arg manager) $(arg bond)" output="screen">
    <remap from="cost" to="$(arg cost)"/>
    <remap from="goal" to="$(arg goal)"/>
    <remap from="path" to="$(arg path)"/>
    <remap from="planner_status" to="$(arg status)"/>
    <rosparam file="$(arg config)" command="load"/>
    <param if="$(eval robot_frame != '')" name="robot_frame" value="$(arg robot_frame)"/>
    <param if="$(eval planner != '')" name="planner" value="$(arg planner)"/>
    <param if="$(eval time_budget_s != '')" name="time_budget_s" value="$(arg time_budget_s)" type="double"/>
    <param if="$(eval vegetation_weight != '')" name="vegetation_weight" value="$(arg vegetation_weight)" type="double"/>
    <param if="$(eval unknown_cost != '')" name="unknown_cost" value="$(arg unknown_cost)" type="double"/>
    <param if="$(eval robot_radius_m != '')" name="robot_radius_m" value="$(arg robot_radius_m)" type="double"/>
    <param if="$(eval replan_period_s != '')" name="replan_period_s" value="$(arg replan_period_s)" type="double"/>
    <param if="$(eval cost_full_value != '')" name="cost_full_value" value="$(arg cost_full_value)" type="int"/>
    <param if="$(eval cost_increase_factor != '')" name="cost_increase_factor" value="$(arg cost_increase_factor)" type="double"/>
    <param if="$(eval window_margin_m != '')" name="window_margin_m" value="$(arg window_margin_m)" type="double"/>
  </node>
</launch>
