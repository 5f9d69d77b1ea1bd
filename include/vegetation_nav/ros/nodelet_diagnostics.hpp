#pragma once
/// @file A nodelet's /diagnostics: one diagnostic_updater task, updated every second. Every
/// nodelet of the package reports this way; the task function says what its stage counts.
#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>

#include <memory>
#include <string>

namespace vegetation_nav {

class NodeletDiagnostics {
 public:
  /// Starts the updater of node `node_name` with task `task` calling `fn`. `wall_clock`: update
  /// on wall time (a stage that must report while a bag is paused or /clock has stopped).
  /// `fn` may run at once, on another callback thread: a ROS timer made before /clock arrives
  /// fires as soon as the sim clock jumps. Call this once everything `fn` reads exists (last
  /// in onInit, and before an early return that leaves a reportable error).
  void start(ros::NodeHandle& nh, ros::NodeHandle& pnh, const std::string& node_name,
             const std::string& task, const diagnostic_updater::TaskFunction& fn,
             const std::string& hardware_id = "none", bool wall_clock = false) {
    updater_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, node_name);
    updater_->setHardwareID(hardware_id);
    updater_->add(task, fn);
    if (wall_clock)
      wall_timer_ = nh.createWallTimer(ros::WallDuration(1.0),
                                       [this](const ros::WallTimerEvent&) { updater_->update(); });
    else
      timer_ = nh.createTimer(ros::Duration(1.0), [this](const ros::TimerEvent&) { updater_->update(); });
  }

 private:
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  ros::Timer timer_;
  ros::WallTimer wall_timer_;
};

}  // namespace vegetation_nav
