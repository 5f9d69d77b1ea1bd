#pragma once
/// @file Replanner: when the GlobalPlanner nodelet plans and which path it keeps, ROS-free so
/// that the policy is tested without ROS and the closed-loop tools can run the very same one.
///
///   planning::Replanner rp(cfg);
///   rp.setGoal(goal, now);                        // a plan is due (NewGoal)
///   rp.setField(field, &robot);                   // a new map: due if the path got blocked / worse
///   if (rp.due(now) != ReplanReason::None) {
///     planning::ReplanOutcome o = rp.plan(robot, now);   // runs the GlobalPlanner (slow)
///     if (o.publish) ... publish o.path (empty = stop) and o.status ...
///   }
///
/// Policy:
///   - a new goal is planned for at once; a new map is checked against the current path's
///     remainder (from the robot's closest point on it): it is replanned at once when the
///     remainder became invalid (crosses a blocked cell) or its cost J grew by more than
///     `cost_increase_factor` (e.g. unknown ground turned out to be lawn);
///   - every `replan_period_s` the path is replanned anyway (the map may have opened a better
///     way); the new path replaces the current one only if its J is at least
///     `min_improvement` lower than the remainder's (no flip-flopping between equal paths),
///     else the current path is published again (a heartbeat for the follower);
///   - within `goal_reached_m` of the goal, planning stops (status goal_reached);
///   - a failed plan (unreachable goal, goal off the map or in an obstacle, start invalid,
///     no map yet) publishes an empty path, so a follower stops; it is retried every period
///     (and on the first map when there was none).
/// Single-threaded: the nodelet's worker thread owns it. Times are the caller's clock [s].
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "vegetation_nav/core/io/config_fields.hpp"
#include "vegetation_nav/core/planning/cost_field.hpp"
#include "vegetation_nav/core/planning/global_planner.hpp"

namespace vegetation_nav {
namespace planning {

struct ReplannerConfig {
  GlobalPlannerConfig planner;
  double replan_period_s = 2.0;       ///< [s] periodic replanning while a goal is active; 0 = off
  double cost_increase_factor = 1.5;  ///< replan at once when the remainder's J grows this much
  double min_improvement = 0.05;      ///< share a periodic replan must save to replace the path
  double goal_reached_m = 0.3;        ///< [m] planning stops this close to the goal
  void visit(ConfigVisitor& v);
  bool validate(std::string* why) const;
};

enum class ReplanReason : uint8_t {
  None = 0,
  NewGoal,      ///< a goal arrived
  FirstMap,     ///< a goal was waiting for a map
  PathBlocked,  ///< a map update made the current path invalid
  PathWorse,    ///< a map update made the current path much more expensive
  Periodic,     ///< replan_period_s elapsed
};
const char* reasonName(ReplanReason r);

/// What plan() decided.
struct ReplanOutcome {
  ReplanReason reason = ReplanReason::None;
  /// "idle" (no goal), "solved", "goal_reached", or a failed PlanStatus name
  /// ("unreachable_goal", "goal_off_map", "goal_invalid", "start_invalid", "timed_out",
  /// "approximate", "no_grid").
  std::string status = "idle";
  std::string message;       ///< human-readable detail
  bool publish = false;      ///< publish `path` (a new path, the kept one again, or empty)
  bool path_changed = false;  ///< `path` differs from what was published before
  std::vector<Pose2> path;   ///< empty = no path (stop)
  PlanResult result;         ///< of the solve (status NoGrid when none ran)
  bool ok() const { return status == "solved"; }
};

struct ReplannerStats {
  uint64_t goals = 0;
  uint64_t goals_reached = 0;
  uint64_t maps = 0;
  uint64_t plans = 0;  ///< GlobalPlanner::plan() calls
  uint64_t replans_goal = 0, replans_first_map = 0, replans_blocked = 0, replans_worse = 0,
           replans_periodic = 0;
  uint64_t paths_replaced = 0;  ///< periodic replans that found a clearly cheaper path
  uint64_t paths_kept = 0;      ///< periodic replans that kept the current path
  uint64_t failures = 0;        ///< plans without a path
};

/// The remainder of `path` from the point closest to (x, y) (that point first). Empty path in,
/// empty out.
std::vector<Eigen::Vector2d> pathRemainder(const std::vector<Pose2>& path, double x, double y);

class Replanner {
 public:
  /// @throws std::invalid_argument if !config.validate().
  explicit Replanner(const ReplannerConfig& config);

  /// A new goal (in the map's frame): a plan is due. Replaces any previous goal.
  void setGoal(const Pose2& goal);
  /// Forgets the goal and the path (status idle).
  void cancelGoal();
  bool hasGoal() const { return has_goal_; }
  const Pose2& goal() const { return goal_; }

  /// A new map. With a path, checks its remainder from `robot` (nullptr: the whole path) on the
  /// new field against the old one and makes a replan due when it got blocked or much worse.
  /// Returns the reason that became due (None: the path is still good, or no goal).
  ReplanReason setField(std::shared_ptr<const CostField> field, const Pose2* robot);
  std::shared_ptr<const CostField> field() const { return planner_.field(); }

  /// Why a plan is due at `now` (None: nothing to do).
  ReplanReason due(double now) const;
  /// Plans from `robot` for the due reason (or Periodic if none is due) and decides what to
  /// publish. The slow part (OMPL, time_budget_s).
  ReplanOutcome plan(const Pose2& robot, double now);

  /// The path being followed (empty = none).
  const std::vector<Pose2>& path() const { return path_; }
  const ReplannerConfig& config() const { return config_; }
  const ReplannerStats& stats() const { return stats_; }
  const GlobalPlannerStats& plannerStats() const { return planner_.stats(); }

 private:
  ReplannerConfig config_;
  GlobalPlanner planner_;
  ReplannerStats stats_;
  bool has_goal_ = false;
  Pose2 goal_;
  std::vector<Pose2> path_;
  ReplanReason pending_ = ReplanReason::None;
  bool planned_once_ = false;  ///< last_plan_ is valid
  double last_plan_ = 0.0;
  bool waiting_for_map_ = false;
};

}  // namespace planning
}  // namespace vegetation_nav
