// vegetation_nav/StaticTransform: one static tf parent_frame -> child_frame from private
// parameters (x y z [m], roll pitch yaw [rad]), latched on /tf_static. What tf2_ros's
// static_transform_publisher does; Debian's ROS packages ship the library without that
// executable, and robot.launch needs it for a fixed tilt and for map -> odom.
#include <geometry_msgs/TransformStamped.h>
#include <nodelet/nodelet.h>
#include <ros/ros.h>
#include <tf2_ros/static_transform_broadcaster.h>

#include <Eigen/Geometry>
#include <cmath>
#include <memory>
#include <pluginlib/class_list_macros.hpp>
#include <string>

#include "vegetation_nav/ros/conversions.hpp"

namespace vegetation_nav {

class StaticTransformNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    geometry_msgs::TransformStamped tf;
    tf.header.frame_id = pnh.param<std::string>("parent_frame", "");
    tf.child_frame_id = pnh.param<std::string>("child_frame", "");
    double v[6];
    const char* names[6] = {"x", "y", "z", "roll", "pitch", "yaw"};
    for (int i = 0; i < 6; ++i) v[i] = pnh.param(names[i], 0.0);
    bool finite = true;
    for (double d : v) finite = finite && std::isfinite(d);
    if (tf.header.frame_id.empty() || tf.child_frame_id.empty() ||
        tf.header.frame_id == tf.child_frame_id || !finite) {
      NODELET_ERROR("StaticTransform: not published: ~parent_frame '%s' and ~child_frame '%s' must be "
                    "two different frames and x y z roll pitch yaw finite",
                    tf.header.frame_id.c_str(), tf.child_frame_id.c_str());
      return;
    }
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() << v[0], v[1], v[2];
    T.linear() = (Eigen::AngleAxisd(v[5], Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(v[4], Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(v[3], Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
    tf.transform = toTransformMsg(T);
    tf.header.stamp = ros::Time::now();
    broadcaster_ = std::make_unique<tf2_ros::StaticTransformBroadcaster>();
    broadcaster_->sendTransform(tf);
    NODELET_INFO("StaticTransform: %s -> %s", tf.header.frame_id.c_str(), tf.child_frame_id.c_str());
  }

  std::unique_ptr<tf2_ros::StaticTransformBroadcaster> broadcaster_;
};

}  // namespace vegetation_nav

PLUGINLIB_EXPORT_CLASS(vegetation_nav::StaticTransformNodelet, nodelet::Nodelet)
