// vegetation_nav/PathFollower: path (nav_msgs/Path) + tf (+ cost, OccupancyGrid) -> cmd_vel
// (geometry_msgs/Twist) and follower_status (std_msgs/String), docs/planning.md. Pure pursuit
// in the ROS-free planning::PathFollower; this file moves messages, tf and parameters. It
// stops (zero twist) on lethal cells ahead, an empty or stale path, or a missing/old robot
// pose, each counted with a throttled warning.
#include <geometry_msgs/Twist.h>
#include <nodelet/nodelet.h>
#include <ros/ros.h>
#include <std_msgs/String.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <boost/make_shared.hpp>
#include <memory>
#include <mutex>
#include <pluginlib/class_list_macros.hpp>

#include "vegetation_nav/ros/nodelet_diagnostics.hpp"
#include "vegetation_nav/ros/nodelet_configs.hpp"
#include "vegetation_nav/ros/params.hpp"
#include "vegetation_nav/ros/planner_diagnostics.hpp"
#include "vegetation_nav/ros/planning_conversions.hpp"
#include "vegetation_nav/ros/tf_wait_queue.hpp"

namespace vegetation_nav {

class PathFollowerNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    // Diagnostics start once every member their task reads exists: the sim clock's first
    // jump fires a ROS timer at once, on another callback thread, while onInit still runs.
    auto start_diagnostics = [&] {
      diag_.start(nh, pnh, getName(), "path_follower",
                  [this](diagnostic_updater::DiagnosticStatusWrapper& s) { diagnose(s); });
    };
    status_pub_ = nh.advertise<std_msgs::String>("follower_status", 1, true);
    if (!readParams(pnh, &config_, &config_error_)) {
      NODELET_ERROR("PathFollower: not started, invalid parameters: %s", config_error_.c_str());
      setStatus("invalid_parameters");
      start_diagnostics();
      return;
    }
    follower_ = std::make_unique<planning::PathFollower>(config_.follower);
    tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh);
    cmd_pub_ = nh.advertise<geometry_msgs::Twist>("cmd_vel", 1);
    setStatus("no_path");
    path_sub_ = nh.subscribe("path", 1, &PathFollowerNodelet::pathCallback, this);
    if (config_.use_cost) cost_sub_ = nh.subscribe("cost", 1, &PathFollowerNodelet::costCallback, this);
    timer_ = nh.createTimer(ros::Duration(1.0 / config_.control_rate_hz), &PathFollowerNodelet::control, this);
    const std::string check = config_.use_cost ? "stops for lethal cells on '" + nh.resolveName("cost") + "'"
                                               : std::string("no cost check");
    start_diagnostics();
    NODELET_INFO("PathFollower: '%s' -> '%s' at %.1f Hz, lookahead %.2f m, max %.2f m/s, %s",
                 nh.resolveName("path").c_str(), nh.resolveName("cmd_vel").c_str(), config_.control_rate_hz,
                 config_.follower.lookahead_m, config_.follower.max_speed, check.c_str());
  }

  void pathCallback(const nav_msgs::PathConstPtr& msg) {
    std::vector<planning::Pose2> poses;
    std::string why;
    std::lock_guard<std::mutex> lock(mutex_);
    if (!fromMsg(*msg, &poses, &why) || (!poses.empty() && tfFrameId(msg->header.frame_id).empty())) {
      ++paths_rejected_;
      follower_->clearPath();
      NODELET_WARN_THROTTLE(5.0, "PathFollower: path rejected, stopping (%lu so far): %s",
                            static_cast<unsigned long>(paths_rejected_), why.empty() ? "no frame_id" : why.c_str());
      return;
    }
    if (!follower_->setPath(poses)) ++paths_rejected_;
    path_frame_ = tfFrameId(msg->header.frame_id);
    path_stamp_ = msg->header.stamp.isZero() ? ros::Time::now() : msg->header.stamp;
  }

  void costCallback(const nav_msgs::OccupancyGridConstPtr& msg) {
    auto grid = std::make_shared<planning::CostGrid>();
    std::string why;
    // Only lethal cells matter here; the conversion is one pass, outside the lock.
    if (!fromMsg(*msg, grid.get(), &why, config_.cost_lethal_value - 1, config_.cost_lethal_value)) {
      std::lock_guard<std::mutex> lock(mutex_);
      ++grids_rejected_;
      NODELET_WARN_THROTTLE(5.0, "PathFollower: cost grid rejected: %s", why.c_str());
      return;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    grid_ = std::move(grid);
    grid_frame_ = tfFrameId(msg->header.frame_id);
  }

  void control(const ros::TimerEvent&) {
    std::lock_guard<std::mutex> lock(mutex_);
    const ros::Time now = ros::Time::now();
    if (now < last_) {  // sim restart or bag loop: the path belongs to another time
      ++time_jumps_;
      follower_->clearPath();
      NODELET_WARN("PathFollower: time went backwards: path dropped");
    }
    const double dt = last_.isZero() || now < last_ ? 0.0 : (now - last_).toSec();
    last_ = now;
    if (!follower_->hasPath()) {
      if (status_ != "no_path") publishStop();  // once: silent while there is nothing to follow
      return setStatus("no_path");
    }
    if (config_.path_timeout_s > 0 && (now - path_stamp_).toSec() > config_.path_timeout_s) {
      ++stale_;
      NODELET_WARN_THROTTLE(5.0, "PathFollower: path is %.1f s old (path_timeout_s %.1f): stopped",
                            (now - path_stamp_).toSec(), config_.path_timeout_s);
      publishStop();
      return setStatus("stale_path");
    }
    planning::Pose2 pose;
    std::string why;
    if (!latestPose2(*tf_buffer_, path_frame_, config_.robot_frame, now, config_.tf_max_age_s, &pose, &why)) {
      ++tf_failures_;
      NODELET_WARN_THROTTLE(5.0, "PathFollower: stopped, %s (%lu so far)", why.c_str(),
                            static_cast<unsigned long>(tf_failures_));
      publishStop();
      return setStatus("no_tf");
    }
    const bool check = grid_ && grid_frame_ == path_frame_;
    if (grid_ && !check) {
      ++frame_mismatches_;
      NODELET_WARN_THROTTLE(5.0, "PathFollower: cost grid in '%s', path in '%s': no lethal check",
                            grid_frame_.c_str(), path_frame_.c_str());
    }
    const planning::FollowCommand c = check ? follower_->compute(pose, dt, *grid_) : follower_->compute(pose, dt);
    if (c.state == planning::FollowState::BlockedAhead)
      NODELET_WARN_THROTTLE(5.0, "PathFollower: lethal cells on the path ahead: stopped");
    auto twist = boost::make_shared<geometry_msgs::Twist>();
    twist->linear.x = c.v;
    twist->angular.z = c.w;
    cmd_pub_.publish(geometry_msgs::TwistConstPtr(std::move(twist)));
    setStatus(planning::followStateName(c.state));
  }

  void publishStop() { cmd_pub_.publish(boost::make_shared<geometry_msgs::Twist>()); }

  /// Latched, published on change.
  void setStatus(const std::string& s) {
    if (s == status_) return;
    status_ = s;
    auto m = boost::make_shared<std_msgs::String>();
    m->data = s;
    status_pub_.publish(std_msgs::StringConstPtr(std::move(m)));
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    if (!config_error_.empty()) {
      stat.summaryf(diagnostic_msgs::DiagnosticStatus::ERROR, "invalid parameters: %s", config_error_.c_str());
      return;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    stat.summary(statusLevel(status_), status_);
    stat.add("status", status_);
    stat.add("path_frame", path_frame_);
    addFollowerDiagnostics(follower_->stats(), &stat);
    stat.add("paths_rejected_msg", paths_rejected_);
    stat.add("stale_path_ticks", stale_);
    stat.add("tf_failures", tf_failures_);
    stat.add("cost_grids_rejected", grids_rejected_);
    stat.add("cost_frame_mismatches", frame_mismatches_);
    stat.add("time_jumps", time_jumps_);
  }

  PathFollowerNodeletConfig config_;
  std::string config_error_;
  std::mutex mutex_;  ///< everything below
  std::unique_ptr<planning::PathFollower> follower_;
  std::shared_ptr<const planning::CostGrid> grid_;
  std::string path_frame_, grid_frame_, status_;
  ros::Time path_stamp_, last_;
  uint64_t paths_rejected_ = 0, stale_ = 0, tf_failures_ = 0, grids_rejected_ = 0, frame_mismatches_ = 0,
           time_jumps_ = 0;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  ros::Subscriber path_sub_, cost_sub_;
  ros::Publisher cmd_pub_, status_pub_;
  ros::Timer timer_;
  NodeletDiagnostics diag_;
};

}  // namespace vegetation_nav

PLUGINLIB_EXPORT_CLASS(vegetation_nav::PathFollowerNodelet, nodelet::Nodelet)
