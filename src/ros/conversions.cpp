#include "vegetation_nav/ros/conversions.hpp"

#include <cmath>

namespace vegetation_nav {

LaserScan fromMsg(const sensor_msgs::LaserScan& msg) {
  LaserScan s;
  s.stamp = msg.header.stamp.toSec();
  s.angle_min = msg.angle_min;
  s.angle_increment = msg.angle_increment;
  s.time_increment = msg.time_increment;
  s.scan_time = msg.scan_time;
  s.range_min = msg.range_min;
  s.range_max = msg.range_max;
  s.ranges = msg.ranges;
  s.intensities = msg.intensities;
  return s;
}

sensor_msgs::LaserScan toMsg(const LaserScan& scan, const std::string& frame_id) {
  sensor_msgs::LaserScan m;
  m.header.stamp = toRosTime(scan.stamp);
  m.header.frame_id = frame_id;
  m.angle_min = static_cast<float>(scan.angle_min);
  m.angle_increment = static_cast<float>(scan.angle_increment);
  m.angle_max = static_cast<float>(
      scan.angle_min +
      scan.angle_increment * (scan.ranges.empty() ? 0.0 : double(scan.ranges.size() - 1)));
  m.time_increment = static_cast<float>(scan.time_increment);
  m.scan_time = static_cast<float>(scan.scan_time);
  m.range_min = static_cast<float>(scan.range_min);
  m.range_max = static_cast<float>(scan.range_max);
  m.ranges = scan.ranges;
  m.intensities = scan.intensities;
  return m;
}

Eigen::Isometry3d fromMsg(const geometry_msgs::Transform& msg) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() << msg.translation.x, msg.translation.y, msg.translation.z;
  Eigen::Quaterniond q(msg.rotation.w, msg.rotation.x, msg.rotation.y, msg.rotation.z);
  // An all-zero quaternion (an unset message) means identity rather than a NaN rotation.
  if (q.squaredNorm() < 1e-12) q = Eigen::Quaterniond::Identity();
  t.linear() = q.normalized().toRotationMatrix();
  return t;
}

Eigen::Isometry3d fromMsg(const geometry_msgs::Pose& msg) {
  geometry_msgs::Transform tf;
  tf.translation.x = msg.position.x;
  tf.translation.y = msg.position.y;
  tf.translation.z = msg.position.z;
  tf.rotation = msg.orientation;
  return fromMsg(tf);
}

geometry_msgs::Transform toTransformMsg(const Eigen::Isometry3d& t) {
  geometry_msgs::Transform m;
  m.translation.x = t.translation().x();
  m.translation.y = t.translation().y();
  m.translation.z = t.translation().z();
  const Eigen::Quaterniond q(t.rotation());
  m.rotation.x = q.x();
  m.rotation.y = q.y();
  m.rotation.z = q.z();
  m.rotation.w = q.w();
  return m;
}

geometry_msgs::Pose toPoseMsg(const Eigen::Isometry3d& t) {
  const geometry_msgs::Transform tf = toTransformMsg(t);
  geometry_msgs::Pose p;
  p.position.x = tf.translation.x;
  p.position.y = tf.translation.y;
  p.position.z = tf.translation.z;
  p.orientation = tf.rotation;
  return p;
}

ros::Time toRosTime(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0.0) return ros::Time(0);
  return ros::Time(seconds);
}

VibrationImuSample fromMsg(const sensor_msgs::Imu& msg) {
  VibrationImuSample s;
  s.stamp = msg.header.stamp.toSec();
  s.acc[0] = msg.linear_acceleration.x;
  s.acc[1] = msg.linear_acceleration.y;
  s.acc[2] = msg.linear_acceleration.z;
  s.gyro[0] = msg.angular_velocity.x;
  s.gyro[1] = msg.angular_velocity.y;
  s.gyro[2] = msg.angular_velocity.z;
  return s;
}

sensor_msgs::Imu toMsg(const VibrationImuSample& s, const std::string& frame_id) {
  sensor_msgs::Imu m;
  m.header.stamp = toRosTime(s.stamp);
  m.header.frame_id = frame_id;
  m.orientation_covariance[0] = -1.0;
  m.linear_acceleration.x = s.acc[0];
  m.linear_acceleration.y = s.acc[1];
  m.linear_acceleration.z = s.acc[2];
  m.angular_velocity.x = s.gyro[0];
  m.angular_velocity.y = s.gyro[1];
  m.angular_velocity.z = s.gyro[2];
  return m;
}

}  // namespace vegetation_nav
