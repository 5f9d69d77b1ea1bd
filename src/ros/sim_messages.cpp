#include "vegetation_nav/ros/sim_messages.hpp"

#include "vegetation_nav/ros/conversions.hpp"

namespace vegetation_nav {
namespace sim_msgs {

geometry_msgs::TransformStamped tfMsg(const ros::Time& t, const std::string& parent,
                                      const std::string& child, const Eigen::Isometry3d& T) {
  geometry_msgs::TransformStamped m;
  m.header.stamp = t;
  m.header.frame_id = parent;
  m.child_frame_id = child;
  m.transform = toTransformMsg(T);
  return m;
}

tf2_msgs::TFMessage platformTf(const sim::SimPlatformInfo& p, const ros::Time& t) {
  tf2_msgs::TFMessage m;
  m.transforms.push_back(tfMsg(t, "base_link", "tilt_link", p.base_T_tilt));
  m.transforms.push_back(tfMsg(t, "base_link", "imu_link", p.base_T_imu));
  return m;
}

void scanMsgs(const sim::SimScan& s, double t0, sensor_msgs::LaserScan* scan,
              sensor_msgs::LaserScan* truth_material, sensor_msgs::LaserScan* truth_incidence) {
  LaserScan shifted = s.scan;
  shifted.stamp = t0 + s.scan.stamp;
  const sensor_msgs::LaserScan m = toMsg(shifted, "laser");
  if (scan) *scan = m;
  if (truth_material) {
    *truth_material = m;
    truth_material->ranges = s.truth_range;
    truth_material->intensities.resize(s.truth_material.size());
    for (size_t i = 0; i < s.truth_material.size(); ++i)
      truth_material->intensities[i] = sim::encodeTruthMaterial(
          s.truth_material[i], i < s.truth_mixed_footprint.size() && s.truth_mixed_footprint[i]);
  }
  if (truth_incidence) {
    *truth_incidence = m;
    truth_incidence->ranges = s.truth_range;
    truth_incidence->intensities = s.truth_incidence;
  }
}

sensor_msgs::Imu imuMsg(const sim::SimImu& s, const ros::Time& t) {
  sensor_msgs::Imu m;
  m.header.stamp = t;
  m.header.frame_id = "imu_link";
  m.orientation.w = s.orientation.w();
  m.orientation.x = s.orientation.x();
  m.orientation.y = s.orientation.y();
  m.orientation.z = s.orientation.z();
  m.angular_velocity.x = s.angular_velocity.x();
  m.angular_velocity.y = s.angular_velocity.y();
  m.angular_velocity.z = s.angular_velocity.z();
  m.linear_acceleration.x = s.linear_acceleration.x();
  m.linear_acceleration.y = s.linear_acceleration.y();
  m.linear_acceleration.z = s.linear_acceleration.z();
  for (int i = 0; i < 3; ++i) {
    m.orientation_covariance[4 * i] = 1e-4;  // ~0.5 deg (XSens MTi)
    m.angular_velocity_covariance[4 * i] = 1e-5;
    m.linear_acceleration_covariance[4 * i] = 4e-4;
  }
  return m;
}

nav_msgs::Odometry odomMsg(const sim::SimOdom& s, const ros::Time& t) {
  nav_msgs::Odometry m;
  m.header.stamp = t;
  m.header.frame_id = "odom";
  m.child_frame_id = "base_link";
  m.pose.pose = toPoseMsg(s.odom_T_base);
  m.twist.twist.linear.x = s.v;
  m.twist.twist.angular.z = s.w;
  m.pose.covariance[0] = m.pose.covariance[7] = 0.01;
  m.pose.covariance[35] = 0.01;
  m.twist.covariance[0] = 1e-4;
  m.twist.covariance[35] = 1e-3;
  return m;
}

geometry_msgs::TransformStamped odomTf(const sim::SimOdom& s, const ros::Time& t) {
  return tfMsg(t, "odom", "base_link", s.odom_T_base);
}

sensor_msgs::JointState jointMsg(const sim::SimJoint& s, const ros::Time& t) {
  sensor_msgs::JointState m;
  m.header.stamp = t;
  m.name.push_back("tilt_joint");
  m.position.push_back(s.tilt);
  m.velocity.push_back(s.velocity);
  return m;
}

geometry_msgs::TransformStamped laserTf(const sim::SimJoint& s, const ros::Time& t) {
  return tfMsg(t, "tilt_link", "laser", sim::tiltToLaser(s.tilt));
}

geometry_msgs::TransformStamped mapOdomTf(const sim::SimLocalization& s, const ros::Time& t) {
  return tfMsg(t, "map", "odom", s.map_T_odom);
}

geometry_msgs::PoseStamped truthPoseMsg(const sim::SimLocalization& s, const ros::Time& t) {
  geometry_msgs::PoseStamped p;
  p.header.stamp = t;
  p.header.frame_id = "map";
  p.pose = toPoseMsg(s.map_T_base_true);
  return p;
}

std_msgs::UInt8 terrainMsg(Material m) {
  std_msgs::UInt8 u;
  u.data = static_cast<uint8_t>(m);
  return u;
}

}  // namespace sim_msgs
}  // namespace vegetation_nav
