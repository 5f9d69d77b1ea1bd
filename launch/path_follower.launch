<launch>
  <!-- Pure pursuit on the planner's path: path (nav_msgs/Path) + tf <path frame> <- robot_frame
       (+ cost for the stop on lethal cells ahead) -> cmd_vel (geometry_msgs/Twist) +
       follower_status. See docs/planning.md. Every parameter with its default:
       config/path_follower.yaml (`rosrun vegetation_nav print_config path_follower`); the args
       below left empty keep it. -->
  <arg name="manager" default="" doc="Name of a running nodelet manager to load into; empty = start a standalone nodelet"/>
  <arg name="bond" default="" doc="Extra nodelet load args, e.g. --no-bond (tests)"/>
  <arg name="machine" default="" doc="roslaunch machine to run on (a machine tag declared by the including launch file); empty = this one"/>
  <arg name="launch_prefix" default="" doc="Node launch-prefix (gdb -ex run --args, valgrind, a wait script)"/>
  <arg name="config" default="$(find vegetation_nav)/config/path_follower.yaml" doc="Parameter file loaded first (the defaults, or your own)"/>
  <arg name="path" default="path" doc="Input: nav_msgs/Path (the GlobalPlanner's); an empty path stops the robot"/>
  <arg name="cost" default="cost" doc="Input: nav_msgs/OccupancyGrid; cells >= cost_lethal_value within stop_clearance_m of the path ahead stop the robot"/>
  <arg name="cmd_vel" default="cmd_vel" doc="Output: geometry_msgs/Twist at control_rate_hz while a path is held (zero when stopped)"/>
  <arg name="status" default="follower_status" doc="Output: std_msgs/String (latched): no_path, following, goal_reached, blocked_ahead, stale_path, no_tf, bad_input"/>
  <arg name="robot_frame" default="" doc="Robot frame looked up in the path's frame (config: base_link)"/>
  <arg name="max_speed" default="" doc="[m/s] (config: 0.6)"/>
  <arg name="lookahead_m" default="" doc="[m] pure-pursuit lookahead (config: 1.2)"/>
  <arg name="use_cost" default="" doc="true = subscribe to cost and stop for lethal cells ahead (config: true)"/>
  <arg name="path_timeout_s" default="" doc="[s] stop when the path's stamp is older (config: 10; 0 = never)"/>

  <arg name="_mode" value="$(eval 'load' if manager else 'standalone')"/>
  <node pkg="nodelet" type="nodelet" name="path_follower" machine="$(arg machine)" launch-prefix="$(arg launch_prefix)"
        args="$(arg _mode) vegetation_nav/PathFollower $(arg manager) $(arg bond)" output="screen">
    <remap from="path" to="$(arg path)"/>
    <remap from="cost" to="$(arg cost)"/>
    <remap from="cmd_vel" to="$(arg cmd_vel)"/>
    <remap from="follower_status" to="$(arg status)"/>
    <rosparam file="$(arg config)" command="load"/>
    <param if="$(eval robot_frame != '')" name="robot_frame" value="$(arg robot_frame)"/>
    <param if="$(eval max_speed != '')" name="max_speed" value="$(arg max_speed)" type="double"/>
    <param if="$(eval lookahead_m != '')" name="lookahead_m" value="$(arg lookahead_m)" type="double"/>
    <param if="$(eval use_cost != '')" name="use_cost" value="$(arg use_cost)" type="bool"/>
    <param if="$(eval path_timeout_s != '')" name="path_timeout_s" value="$(arg path_timeout_s)" type="double"/>
  </node>
</launch>
