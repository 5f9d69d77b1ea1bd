// rosrun vegetation_nav send_goal [_ahead_m:=80] [_frame:=map] [_robot_frame:=base_link]
// Sends ONE navigation goal, as rviz's 2D Nav Goal would, once tf knows where the robot is:
// `ahead_m` metres straight ahead of the robot's pose at that moment (the paper's Fig. 8: a
// goal 80 m ahead), or at (x, y) with `use_xy`. Published latched on `goal`
// (launch files remap it to /move_base_simple/goal), in `frame`; then the node keeps the
// latched message alive until shutdown. Waits at most `timeout_s` of wall time for tf.
#include <geometry_msgs/PoseStamped.h>
#include <ros/ros.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <cmath>
#include <string>

#include "vegetation_nav/ros/planning_conversions.hpp"

using namespace vegetation_nav;

int main(int argc, char** argv) {
  ros::init(argc, argv, "send_goal");
  ros::NodeHandle nh, pnh("~");
  const double ahead = pnh.param("ahead_m", 80.0);
  const bool use_xy = pnh.param("use_xy", false);
  const double gx = pnh.param("x", 0.0), gy = pnh.param("y", 0.0);
  const std::string frame = pnh.param<std::string>("frame", "map");
  const std::string robot_frame = pnh.param<std::string>("robot_frame", "base_link");
  const double timeout = pnh.param("timeout_s", 120.0);
  if (!std::isfinite(ahead) || !std::isfinite(gx) || !std::isfinite(gy) || frame.empty() ||
      robot_frame.empty() || !(timeout > 0)) {
    ROS_FATAL("send_goal: bad parameters (ahead_m, x, y finite; frame, robot_frame set; timeout_s > 0)");
    return 2;
  }
  ros::Publisher pub = nh.advertise<geometry_msgs::PoseStamped>("goal", 1, true);
  tf2_ros::Buffer tf;
  tf2_ros::TransformListener listener(tf, nh);
  const ros::WallTime t0 = ros::WallTime::now();
  planning::Pose2 robot;
  std::string why;
  while (ros::ok()) {
    if (ros::Time::now().toSec() > 0 &&
        latestPose2(tf, frame, robot_frame, ros::Time::now(), 0.0, &robot, &why))
      break;
    if ((ros::WallTime::now() - t0).toSec() > timeout) {
      ROS_FATAL("send_goal: no pose of '%s' in '%s' after %.0f s: %s", robot_frame.c_str(),
                frame.c_str(), timeout, why.c_str());
      return 1;
    }
    ros::WallDuration(0.05).sleep();
  }
  if (!ros::ok()) return 0;
  geometry_msgs::PoseStamped g;
  g.header.frame_id = frame;
  g.header.stamp = ros::Time::now();
  const double x = use_xy ? gx : robot.x + ahead * std::cos(robot.yaw);
  const double y = use_xy ? gy : robot.y + ahead * std::sin(robot.yaw);
  const double yaw = use_xy ? std::atan2(gy - robot.y, gx - robot.x) : robot.yaw;
  g.pose.position.x = x;
  g.pose.position.y = y;
  g.pose.orientation.z = std::sin(0.5 * yaw);
  g.pose.orientation.w = std::cos(0.5 * yaw);
  pub.publish(g);
  ROS_INFO("send_goal: goal (%.2f, %.2f) in '%s', robot at (%.2f, %.2f)", x, y, frame.c_str(),
           robot.x, robot.y);
  ros::spin();
  return 0;
}
