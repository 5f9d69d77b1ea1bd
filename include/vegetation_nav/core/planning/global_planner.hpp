#pragma once
/// @file GlobalPlanner: OMPL over the 2D cost grid, preferring streets over grass (paper
/// Sec. VI-D). ROS-free; the GlobalPlanner nodelet and the bench/evaluate tools share it.
///
///   planning::GlobalPlannerConfig cfg;  cfg.planner = "bitstar";
///   planning::GlobalPlanner planner(cfg);
///   planner.setGrid(grid);                       // CostGrid (cost_grid.hpp)
///   planning::PlanResult r = planner.plan({0, 0, 0}, {80, 0, 0});
///   if (r.ok()) ... r.path ...                   // r.status, r.source say what happened
///
/// Objective: CostField's J (path length + w * vegetation integral + unknown cost), one OMPL
/// OptimizationObjective computing the exact cell-by-cell integral of a motion, with the
/// straight-line distance as its admissible heuristic (so Informed RRT* and BIT* sample the
/// informed ellipse). Validity: on the grid and outside the inflated obstacles. OMPL runs for
/// the time budget; its path is then shortcut only where that lowers J. When OMPL has no exact
/// path in time, the grid A* (grid_planner.hpp) provides it (source = Grid).
/// Not thread-safe: one plan() at a time (the nodelet runs it on its own worker thread).
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "vegetation_nav/core/planning/cost_field.hpp"
#include "vegetation_nav/core/planning/cost_grid.hpp"
#include "vegetation_nav/core/planning/grid_planner.hpp"

namespace vegetation_nav {
namespace planning {

/// Parameters (nodelet private params carry the same names).
struct GlobalPlannerConfig {
  /// "rrtstar", "informed_rrtstar", "bitstar" or "prmstar" (plannerNames()).
  std::string planner = "bitstar";
  /// "r2": (x, y), straight segments. "dubins": SE(2) with a minimum turning radius (forward
  /// only); the path's headings then matter and the goal's yaw is honoured. Dubins needs
  /// planner "bitstar" (the others assume symmetric motions). The grid fallback ignores the
  /// turning radius.
  std::string state_space = "r2";
  double turning_radius_m = 1.0;  ///< dubins only
  CostModelConfig cost;
  double time_budget_s = 1.0;      ///< [s] OMPL's time; the anytime planners use all of it
  double goal_tolerance_m = 0.05;  ///< [m] OMPL goal region (state-space distance)
  /// [m] RRT*'s steering range; 0 = OMPL's default (20 % of the map's diagonal).
  double range_m = 0.0;
  /// Stop OMPL at its first exact solution (the fastest, roughest answer).
  bool stop_at_first_solution = false;
  bool simplify = true;  ///< cost-aware shortcutting of the OMPL path
  SimplifyConfig simplifier;
  /// Grid A* when OMPL has no exact path within the budget (and for paths it cannot find).
  bool grid_fallback = true;
  /// [m] a start within robot_radius_m of an obstacle (not in it) is planned from the nearest
  /// free cell at most this far away; the path begins with the short way out. A robot that
  /// brushed an obstacle's margin (one seen late, a kerb) drives out instead of stopping for
  /// good. 0 = such a start is refused (start_invalid).
  double start_escape_m = 1.0;
  GridPlannerConfig grid;
  /// > 0: OMPL's seed (ompl::RNG::setSeed, before the planner is built) -> with
  /// max_iterations, repeatable plans (tests). 0: OMPL seeds itself from the clock.
  uint32_t seed = 0;
  /// > 0: also stop after this many planner iterations (checks of the termination condition),
  /// which, unlike a time budget, does not depend on the machine's speed.
  int max_iterations = 0;
  bool quiet_ompl = true;  ///< OMPL's log level WARN (its INFO lines are per solve)

  /// Flat names for the planner and the cost model (`planner`, `vegetation_weight`, ...),
  /// `simplifier/*` and `grid/*` for the nested ones.
  void visit(ConfigVisitor& v);
  bool validate(std::string* why) const;
};

/// The planners `planner` accepts.
const std::vector<std::string>& plannerNames();

/// A pose in the grid's frame.
struct Pose2 {
  double x = 0.0, y = 0.0;  ///< [m]
  double yaw = 0.0;         ///< [rad]
};

enum class PlanStatus : uint8_t {
  Solved = 0,       ///< exact path (source says OMPL or grid fallback)
  Approximate,      ///< OMPL's closest approach, goal not reached (grid_fallback off)
  UnreachableGoal,  ///< no valid path exists (goal enclosed by obstacles)
  StartInvalid,     ///< start off the map or inside an (inflated) obstacle
  GoalInvalid,      ///< goal inside an (inflated) obstacle
  GoalOffMap,       ///< goal outside the grid
  TimedOut,         ///< OMPL found nothing in time and grid_fallback is off
  NoGrid,           ///< plan() before setGrid(), or non-finite poses
};
const char* statusName(PlanStatus s);

enum class PathSource : uint8_t { None = 0, Ompl, Grid };
const char* sourceName(PathSource s);

struct PlanResult {
  PlanStatus status = PlanStatus::NoGrid;
  PathSource source = PathSource::None;
  std::vector<Pose2> path;  ///< start .. goal; yaw = heading of the segment ahead
  PathCost cost;            ///< of `path` (CostField J and its split)
  double raw_cost = 0.0;    ///< J of OMPL's path before simplification (0 if none)
  double time_s = 0.0;      ///< [s] whole plan() call
  double ompl_time_s = 0.0;  ///< [s] inside OMPL's solve
  /// [s] from the start of the solve to OMPL's first exact solution; NaN if it had none.
  double first_solution_s = 0.0;
  int simplifications = 0;  ///< accepted shortcuts
  std::string message;      ///< human-readable detail (why unreachable, fallback reason)
  bool ok() const { return status == PlanStatus::Solved; }
};

/// Counters since construction (they feed the nodelet's diagnostics).
struct GlobalPlannerStats {
  uint64_t grids = 0;          ///< setGrid() calls accepted
  uint64_t grids_rejected = 0;  ///< setGrid() calls refused (bad grid)
  uint64_t plans = 0;
  uint64_t solved_ompl = 0;
  uint64_t solved_grid = 0;  ///< by the fallback
  uint64_t approximate = 0;
  uint64_t unreachable = 0;
  uint64_t start_invalid = 0;
  uint64_t goal_invalid = 0;
  uint64_t goal_off_map = 0;
  uint64_t timed_out = 0;
  uint64_t no_grid = 0;
  double last_plan_s = 0.0;
  double last_cost = 0.0;
};

class GlobalPlanner {
 public:
  /// @throws std::invalid_argument if !config.validate().
  explicit GlobalPlanner(const GlobalPlannerConfig& config);
  ~GlobalPlanner();
  GlobalPlanner(const GlobalPlanner&) = delete;
  GlobalPlanner& operator=(const GlobalPlanner&) = delete;

  /// Prepares a new grid (inflation, rates, components: ~0.1 s for 1000 x 1000 cells).
  /// False + *why (grid kept) if it does not validate.
  bool setGrid(const CostGrid& grid, std::string* why);
  /// Shares an already prepared field (its cost model wins over config().cost).
  void setField(std::shared_ptr<const CostField> field);
  std::shared_ptr<const CostField> field() const { return field_; }

  PlanResult plan(const Pose2& start, const Pose2& goal);

  /// J of a path over the current field (+inf if invalid; NaN-free). For replanning decisions.
  PathCost evaluate(const std::vector<Pose2>& path) const;

  const GlobalPlannerConfig& config() const { return config_; }
  const GlobalPlannerStats& stats() const { return stats_; }

 private:
  void count(const PlanResult& r);
  GlobalPlannerConfig config_;
  GlobalPlannerStats stats_;
  std::shared_ptr<const CostField> field_;
};

}  // namespace planning
}  // namespace vegetation_nav
