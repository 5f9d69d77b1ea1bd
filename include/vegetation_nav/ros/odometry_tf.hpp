#pragma once
/// @file nav_msgs/Odometry -> the tf it stands for (frame_id -> child_frame_id), for bags and
/// drivers that publish the odometry topic but not its tf (OdometryTf nodelet).
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>

#include <string>

namespace vegetation_nav {

/// The odometry's pose as a transform header.frame_id -> child_frame_id at header.stamp.
/// Refuses (false, *why) what tf2 would refuse or mis-handle: empty or equal frames, a zero
/// stamp, non-finite values, a quaternion far from unit length (a near-unit one is normalized).
bool odometryToTf(const nav_msgs::Odometry& odom, geometry_msgs::TransformStamped* tf,
                  std::string* why);

}  // namespace vegetation_nav
