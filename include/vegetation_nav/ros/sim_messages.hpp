#pragma once
/// @file The simulator's streams (core/sim/sim_events.hpp) as the ROS messages a real robot
/// publishes: one set of builders for the `simulate` tool's bags and the `sim_live` node, so
/// both carry the same topics, frames and fields and the pipeline runs on either unchanged.
///
/// | topic | type | frame | builder |
/// |---|---|---|---|
/// | /scan | sensor_msgs/LaserScan (intensities = raw remission) | laser | scanMsgs |
/// | /joint_states | sensor_msgs/JointState (tilt_joint) | | jointMsg |
/// | /imu/data | sensor_msgs/Imu | imu_link | imuMsg |
/// | /odom | nav_msgs/Odometry | odom -> base_link | odomMsg |
/// | /tf | odom->base_link, tilt_link->laser, map->odom | | odomTf, laserTf, mapOdomTf |
/// | /tf_static | base_link->tilt_link, base_link->imu_link | | platformTf |
/// | /truth/material, /truth/incidence | sensor_msgs/LaserScan | laser | scanMsgs |
/// | /truth/pose | geometry_msgs/PoseStamped | map | truthPoseMsg |
/// | /truth/terrain | std_msgs/UInt8 (Material id) | | terrainMsg |
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/time.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/LaserScan.h>
#include <std_msgs/UInt8.h>
#include <tf2_msgs/TFMessage.h>

#include <string>

#include "vegetation_nav/core/sim/sim_events.hpp"

namespace vegetation_nav {
namespace sim_msgs {

/// A transform message (parent <- child) at `t`.
geometry_msgs::TransformStamped tfMsg(const ros::Time& t, const std::string& parent,
                                      const std::string& child, const Eigen::Isometry3d& T);

/// /tf_static: base_link -> tilt_link and base_link -> imu_link.
tf2_msgs::TFMessage platformTf(const sim::SimPlatformInfo& p, const ros::Time& t);

/// /scan, shifted to ROS time t0 + sim time. `truth_material` (ranges = noise-free range, NaN
/// = no hit; intensities = sim::encodeTruthMaterial: the Material id, + 128 for a mixed
/// lawn-edge footprint) and `truth_incidence` (intensities = true incidence
/// [rad]) may be null.
void scanMsgs(const sim::SimScan& s, double t0, sensor_msgs::LaserScan* scan,
              sensor_msgs::LaserScan* truth_material, sensor_msgs::LaserScan* truth_incidence);

sensor_msgs::Imu imuMsg(const sim::SimImu& s, const ros::Time& t);
nav_msgs::Odometry odomMsg(const sim::SimOdom& s, const ros::Time& t);
geometry_msgs::TransformStamped odomTf(const sim::SimOdom& s, const ros::Time& t);
sensor_msgs::JointState jointMsg(const sim::SimJoint& s, const ros::Time& t);
geometry_msgs::TransformStamped laserTf(const sim::SimJoint& s, const ros::Time& t);
geometry_msgs::TransformStamped mapOdomTf(const sim::SimLocalization& s, const ros::Time& t);
geometry_msgs::PoseStamped truthPoseMsg(const sim::SimLocalization& s, const ros::Time& t);
std_msgs::UInt8 terrainMsg(Material m);

}  // namespace sim_msgs
}  // namespace vegetation_nav
