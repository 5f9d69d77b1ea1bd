#pragma once
/// @file PathFollower: a pure-pursuit controller for a differential-drive base (the simulated
/// Powerbot / Pioneer, simple robots). ROS-free; the PathFollower nodelet wraps it.
///
///   planning::PathFollower f(cfg);
///   f.setPath(plan.path);
///   each control period: cmd = f.compute(robot_pose, dt, field.get());   // -> cmd_vel
///
/// Steering: the lookahead point is `lookahead_m` ahead of the robot's projection on the path
/// (along the path, never behind the last projection, so a path that doubles back is followed in
/// order); curvature k = 2 * lateral / distance^2 to it, w = v * k. Speed is limited by
/// max_speed, by max_yaw_rate / |k|, by the distance left (stops at the goal with max_decel),
/// and by max_accel per call. A heading error above rotate_in_place_rad turns on the spot.
/// Safety: with a CostField, lethal cells within stop_clearance_m of the path ahead (up to
/// stop_distance_m) stop the robot (state BlockedAhead) until the path or the map changes.
#include <cstdint>
#include <string>
#include <vector>

#include "vegetation_nav/core/planning/cost_field.hpp"
#include "vegetation_nav/core/planning/global_planner.hpp"

namespace vegetation_nav {
namespace planning {

struct PathFollowerConfig {
  double lookahead_m = 1.2;          ///< [m] pure-pursuit lookahead distance
  double max_speed = 0.6;            ///< [m/s]
  double min_speed = 0.05;           ///< [m/s] floor while following (not at the goal)
  double max_yaw_rate = 0.8;         ///< [rad/s]
  double max_accel = 0.5;            ///< [m/s^2] change of the commanded speed per second
  double max_decel = 0.5;            ///< [m/s^2] braking towards the goal
  double goal_tolerance_m = 0.3;     ///< [m] goal reached within this distance of the path end
  double rotate_in_place_rad = 1.0;  ///< [rad] heading error above which the robot turns on the spot
  double stop_distance_m = 2.0;      ///< [m] how far ahead along the path lethal cells are checked
  double stop_clearance_m = 0.35;    ///< [m] half-width of the checked corridor (robot half width)
  bool validate(std::string* why) const;
};

enum class FollowState : uint8_t {
  Idle = 0,     ///< no path
  Following,    ///< driving
  GoalReached,  ///< within goal_tolerance_m of the end: stopped, path done
  BlockedAhead, ///< lethal cells on the path ahead: stopped
  BadInput,     ///< non-finite pose or dt: stopped
};
const char* followStateName(FollowState s);

struct FollowCommand {
  double v = 0.0;  ///< [m/s]
  double w = 0.0;  ///< [rad/s]
  FollowState state = FollowState::Idle;
  double distance_to_goal_m = 0.0;  ///< along the path from the projection
  double cross_track_m = 0.0;       ///< distance from the robot to its projection on the path
};

struct PathFollowerStats {
  uint64_t paths = 0;
  uint64_t commands = 0;
  uint64_t goals_reached = 0;
  uint64_t blocked = 0;  ///< commands that stopped for lethal cells ahead
  uint64_t bad_input = 0;
  uint64_t bad_paths = 0;  ///< setPath() with non-finite points (rejected)
};

class PathFollower {
 public:
  /// @throws std::invalid_argument if !config.validate().
  explicit PathFollower(const PathFollowerConfig& config);
  /// Starts following `path` (start .. goal) from its beginning. An empty path, or one with a
  /// non-finite point (rejected: false), stops the robot.
  bool setPath(const std::vector<Pose2>& path);
  void clearPath();
  bool hasPath() const { return pts_.size() >= 2; }
  /// One control step for a robot at `pose`, `dt` [s] after the previous call (acceleration
  /// limit). `field` (may be null) is the current cost map for the stop-on-lethal check.
  FollowCommand compute(const Pose2& pose, double dt, const CostField* field = nullptr);

  const PathFollowerConfig& config() const { return config_; }
  const PathFollowerStats& stats() const { return stats_; }

 private:
  bool blockedAhead(const CostField& f, double s_from) const;
  Eigen::Vector2d pointAt(double s) const;

  PathFollowerConfig config_;
  PathFollowerStats stats_;
  std::vector<Eigen::Vector2d> pts_;
  std::vector<double> s_;  ///< arc length at each vertex
  double s_proj_ = 0.0;    ///< arc length of the last projection (monotone)
  double v_prev_ = 0.0;
  bool done_ = false;
};

}  // namespace planning
}  // namespace vegetation_nav
