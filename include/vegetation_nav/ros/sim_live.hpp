#pragma once
/// @file The live simulator as a ROS node (tool `sim_live`): core sim::LiveSimulator driven by
/// geometry_msgs/Twist on `cmd_vel`, publishing what a robot publishes (ros/sim_messages.hpp:
/// the very topics, frames and fields of the `simulate` tool's bags) and /clock, in sim time,
/// at `realtime_factor` x real time (0 = as fast as the CPU allows). Ground truth only under
/// /truth/* (and the scenario's goal on /truth/goal, latched).
///
/// A separate process, not a nodelet: it owns the clock (every other node runs on the
/// /clock it publishes, like a robot's drivers or `rosbag play`), its pacing loop sleeps on
/// wall time and must not occupy a manager's callback threads, and the pipeline then sees
/// exactly what it sees from a robot or a bag. Scans are small (181 beams), so zero-copy
/// transport would gain nothing.
#include <geometry_msgs/Twist.h>
#include <ros/node_handle.h>
#include <ros/publisher.h>
#include <ros/subscriber.h>

#include <atomic>
#include <memory>
#include <mutex>
#include <string>

#include "vegetation_nav/core/io/config_fields.hpp"
#include "vegetation_nav/core/sim/live_simulator.hpp"

namespace vegetation_nav {

struct SimLiveConfig {
  std::string scenario = "navigation";
  std::size_t seed = 1;
  std::string platform;     ///< empty = the scenario's
  std::string sensor_file;  ///< empty = built-in LMS291
  double mount_height = 0.0;  ///< [m] 0 = the platform's
  double imu_rate = 100.0;    ///< [Hz]
  bool laser = true;          ///< false: no scans (fast, odometry/IMU only)
  double realtime_factor = 1.0;  ///< sim seconds per wall second; 0 = as fast as possible
  double clock_step_s = 0.01;    ///< [s] /clock period (sim time)
  double cmd_timeout_s = 0.5;    ///< [s] of sim time without cmd_vel -> stop (a base's watchdog)
  double start_time_s = 1e9;     ///< [s] ROS time of sim time 0 (the `simulate` default)
  double duration_s = 0.0;       ///< [s] stop after this much sim time; 0 = until shutdown
  bool truth_scans = true;       ///< /truth/material and /truth/incidence
  std::string truth_file;        ///< write the world's truth grid here at start (evaluation)
  bool custom_start = false;     ///< start at (start_x, start_y, start_yaw), not the scenario's
  double start_x = 0.0, start_y = 0.0, start_yaw = 0.0;  ///< [m], [rad] map frame
  void visit(ConfigVisitor& v);
  bool validate(std::string* why) const;
  /// The core simulator's config.
  sim::SimConfig simConfig() const;
};

class SimLiveNode {
 public:
  /// `nh`: topics are relative to it (scan, imu/data, ...); /tf, /tf_static, /clock absolute.
  SimLiveNode(const SimLiveConfig& config, const ros::NodeHandle& nh);
  ~SimLiveNode();
  /// Builds the world, writes the truth file, publishes /tf_static and /truth/goal.
  bool init(std::string* err);
  /// Runs until ros::ok() is false or duration_s is reached; false + *err on a simulator error.
  bool run(std::string* err);
  const sim::LiveSimulator& simulator() const { return *live_; }
  /// Scans published so far (any thread): what a load test holds the pipeline's counts against.
  uint64_t scansPublished() const;

 private:
  struct Sink;
  void cmdCallback(const geometry_msgs::TwistConstPtr& msg);
  SimLiveConfig config_;
  ros::NodeHandle nh_;
  std::unique_ptr<Sink> sink_;
  std::unique_ptr<sim::LiveSimulator> live_;
  ros::Publisher clock_pub_, goal_pub_;
  ros::Subscriber cmd_sub_;
  std::mutex cmd_mutex_;
  double cmd_v_ = 0.0, cmd_w_ = 0.0, cmd_t_ = -1e9;  ///< last command and its sim time
  std::atomic<double> sim_t_{0.0};
  uint64_t commands_ = 0, timeouts_ = 0;
};

}  // namespace vegetation_nav
