// vegetation_nav/OdometryTf: odom (nav_msgs/Odometry) -> tf header.frame_id -> child_frame_id.
// Base drivers (p2os, RosAria) broadcast this tf themselves; a bag of only the driver topics, or
// a driver with its tf switched off, does not, and without it no scan has a pose. Refused
// messages and repeated stamps (which tf2 would warn about on every message) are counted on
// /diagnostics and reported, throttled.
#include <nav_msgs/Odometry.h>
#include <nodelet/nodelet.h>
#include <ros/ros.h>
#include <tf2_ros/transform_broadcaster.h>

#include <memory>
#include <mutex>
#include <pluginlib/class_list_macros.hpp>
#include <string>

#include "vegetation_nav/ros/nodelet_diagnostics.hpp"
#include "vegetation_nav/ros/odometry_tf.hpp"

namespace vegetation_nav {

class OdometryTfNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    diag_.start(nh, pnh, getName(), "odometry_tf",
                [this](diagnostic_updater::DiagnosticStatusWrapper& s) { diagnose(s); });
    broadcaster_ = std::make_unique<tf2_ros::TransformBroadcaster>();
    // Not lazy: tf listeners never show up as subscribers of odom's output.
    sub_ = nh.subscribe("odom", 100, &OdometryTfNodelet::callback, this);
  }

  void callback(const nav_msgs::Odometry::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++received_;
    geometry_msgs::TransformStamped tf;
    std::string why;
    if (!odometryToTf(*msg, &tf, &why)) {
      ++rejected_;
      NODELET_ERROR_THROTTLE(5.0, "OdometryTf: odometry refused (%lu so far): %s",
                             static_cast<unsigned long>(rejected_), why.c_str());
      return;
    }
    // A jump back by more than a second is a restarted bag or driver: start over.
    if (!last_stamp_.isZero() && tf.header.stamp <= last_stamp_ &&
        tf.header.stamp + ros::Duration(1.0) > last_stamp_) {
      ++repeated_;
      NODELET_WARN_THROTTLE(5.0, "OdometryTf: odometry stamp not newer than the last (%lu so far), no tf",
                            static_cast<unsigned long>(repeated_));
      return;
    }
    last_stamp_ = tf.header.stamp;
    broadcaster_->sendTransform(tf);
    ++published_;
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (received_ == 0)
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no odometry received");
    else if (rejected_ > 0)
      stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "odometry refused");
    else
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "publishing tf");
    stat.add("odom_received", received_);
    stat.add("tf_published", published_);
    stat.add("odom_refused", rejected_);
    stat.add("odom_stamp_repeated", repeated_);
  }

  NodeletDiagnostics diag_;
  std::unique_ptr<tf2_ros::TransformBroadcaster> broadcaster_;
  ros::Subscriber sub_;
  std::mutex mutex_;
  ros::Time last_stamp_;
  uint64_t received_ = 0, published_ = 0, rejected_ = 0, repeated_ = 0;
};

}  // namespace vegetation_nav

PLUGINLIB_EXPORT_CLASS(vegetation_nav::OdometryTfNodelet, nodelet::Nodelet)
