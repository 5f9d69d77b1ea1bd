// rosrun vegetation_nav sim_live [--rate F] [_scenario:=navigation _seed:=2 ...]
// The simulated robot in closed loop (ros/sim_live.hpp): drives from geometry_msgs/Twist on
// cmd_vel and publishes scan, joint_states, imu/data, odom, /tf, /tf_static, /clock and
// /truth/* exactly as the `simulate` tool's bags carry them. Other nodes need
// /use_sim_time true. Private parameters: `print_config sim_live` (config/sim_live.yaml).
#include <ros/ros.h>

#include <cstdio>
#include <string>

#include "tool_args.hpp"
#include "vegetation_nav/ros/params.hpp"
#include "vegetation_nav/ros/sim_live.hpp"

using namespace vegetation_nav;

int main(int argc, char** argv) {
  ros::init(argc, argv, "sim_live");  // takes the ROS arguments (remaps, _params) out of argv
  double rate = -1.0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--rate") {
      rate = tools::argDouble(tools::argValue(argc, argv, &i, a));
    } else if (a == "-h" || a == "--help") {
      std::printf("usage: sim_live [--rate F] [_param:=value ...]\n"
                  "  --rate F   sim seconds per wall second (0 = as fast as possible); overrides\n"
                  "             ~realtime_factor. Parameters: rosrun vegetation_nav print_config "
                  "sim_live\n");
      return 0;
    } else {
      std::fprintf(stderr, "sim_live: unknown argument '%s' (--help)\n", a.c_str());
      return 2;
    }
  }
  ros::NodeHandle nh, pnh("~");
  SimLiveConfig config;
  std::string err;
  if (!readParams(pnh, &config, &err)) {
    ROS_FATAL("sim_live: invalid parameters: %s", err.c_str());
    return 2;
  }
  if (rate >= 0) config.realtime_factor = rate;
  bool sim_time = false;
  if (!nh.getParam("/use_sim_time", sim_time) || !sim_time)
    ROS_WARN("sim_live: /use_sim_time is not true: the other nodes will not follow the sim clock");
  SimLiveNode node(config, nh);
  if (!node.init(&err)) {
    ROS_FATAL("sim_live: %s", err.c_str());
    return 1;
  }
  ros::AsyncSpinner spinner(1);  // cmd_vel while the loop runs
  spinner.start();
  if (!node.run(&err)) {
    ROS_FATAL("sim_live: %s", err.c_str());
    return 1;
  }
  return 0;
}
