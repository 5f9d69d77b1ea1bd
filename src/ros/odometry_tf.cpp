#include "vegetation_nav/ros/odometry_tf.hpp"

#include <cmath>

namespace vegetation_nav {

bool odometryToTf(const nav_msgs::Odometry& odom, geometry_msgs::TransformStamped* tf,
                  std::string* why) {
  const std::string& parent = odom.header.frame_id;
  const std::string& child = odom.child_frame_id;
  if (parent.empty() || child.empty()) {
    *why = "empty header.frame_id or child_frame_id ('" + parent + "' -> '" + child + "')";
    return false;
  }
  if (parent == child) {
    *why = "header.frame_id and child_frame_id are both '" + parent + "'";
    return false;
  }
  if (odom.header.stamp.isZero()) {
    *why = "zero stamp";
    return false;
  }
  const geometry_msgs::Point& p = odom.pose.pose.position;
  const geometry_msgs::Quaternion& q = odom.pose.pose.orientation;
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || !std::isfinite(q.x) ||
      !std::isfinite(q.y) || !std::isfinite(q.z) || !std::isfinite(q.w)) {
    *why = "non-finite pose";
    return false;
  }
  const double norm = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  // A driver's rounding is fine; a zero or garbage quaternion is not a rotation.
  if (std::fabs(norm - 1.0) > 0.01) {
    *why = "orientation quaternion of length " + std::to_string(norm) + ", not a rotation";
    return false;
  }
  tf->header = odom.header;
  tf->child_frame_id = child;
  tf->transform.translation.x = p.x;
  tf->transform.translation.y = p.y;
  tf->transform.translation.z = p.z;
  tf->transform.rotation.x = q.x / norm;
  tf->transform.rotation.y = q.y / norm;
  tf->transform.rotation.z = q.z / norm;
  tf->transform.rotation.w = q.w / norm;
  return true;
}

}  // namespace vegetation_nav
