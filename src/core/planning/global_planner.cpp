#include "vegetation_nav/core/planning/global_planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "vegetation_nav/core/planning/ompl_problem.hpp"

namespace vegetation_nav {
namespace planning {

const std::vector<std::string>& plannerNames() {
  static const std::vector<std::string> n = {"rrtstar", "informed_rrtstar", "bitstar", "prmstar"};
  return n;
}

const char* statusName(PlanStatus s) {
  switch (s) {
    case PlanStatus::Solved: return "solved";
    case PlanStatus::Approximate: return "approximate";
    case PlanStatus::UnreachableGoal: return "unreachable_goal";
    case PlanStatus::StartInvalid: return "start_invalid";
    case PlanStatus::GoalInvalid: return "goal_invalid";
    case PlanStatus::GoalOffMap: return "goal_off_map";
    case PlanStatus::TimedOut: return "timed_out";
    case PlanStatus::NoGrid: return "no_grid";
  }
  return "unknown";
}

const char* sourceName(PathSource s) {
  switch (s) {
    case PathSource::None: return "none";
    case PathSource::Ompl: return "ompl";
    case PathSource::Grid: return "grid";
  }
  return "unknown";
}

void GlobalPlannerConfig::visit(ConfigVisitor& v) {
  v.field("planner", &planner, plannerNames(), "OMPL planner");
  v.field("state_space", &state_space, {"r2", "dubins"},
          "r2: straight segments; dubins: SE(2), forward only, minimum turning radius (bitstar)");
  v.field("turning_radius_m", &turning_radius_m, 1e-3, 1e3, "[m] dubins only");
  cost.visit(v);
  v.field("time_budget_s", &time_budget_s, 0.0, 3600.0, "[s] OMPL's time per solve");
  v.field("goal_tolerance_m", &goal_tolerance_m, 0.0, 10.0, "[m] OMPL goal region");
  v.field("range_m", &range_m, 0.0, 1e6, "[m] RRT* steering range (0 = OMPL's default)");
  v.field("stop_at_first_solution", &stop_at_first_solution, "stop OMPL at its first exact path");
  v.field("simplify", &simplify, "cost-aware shortcutting of the OMPL path");
  v.nested("simplifier", &simplifier);
  v.field("grid_fallback", &grid_fallback, "grid A* when OMPL has no exact path in time");
  v.field("start_escape_m", &start_escape_m, 0.0, 100.0,
          "[m] a start within robot_radius_m of an obstacle is planned from the nearest free cell "
          "this close (0 = refused as start_invalid)");
  v.nested("grid", &grid);
  std::size_t s = seed;
  v.field("seed", &s, 0, 4294967295u, "OMPL seed (0 = from the clock)");
  seed = static_cast<uint32_t>(s);
  v.field("max_iterations", &max_iterations, 0, 2000000000,
          "also stop OMPL after this many iterations (0 = off)");
  v.field("quiet_ompl", &quiet_ompl, "OMPL log level WARN");
}

bool GlobalPlannerConfig::validate(std::string* why) const {
  auto bad = [&](const std::string& w) {
    if (why) *why = "global planner: " + w;
    return false;
  };
  if (std::find(plannerNames().begin(), plannerNames().end(), planner) == plannerNames().end())
    return bad("unknown planner '" + planner + "' (rrtstar, informed_rrtstar, bitstar, prmstar)");
  if (state_space != "r2" && state_space != "dubins")
    return bad("state_space must be r2 or dubins, got '" + state_space + "'");
  if (!(turning_radius_m > 0 && turning_radius_m < 1e3)) return bad("turning_radius_m > 0");
  // RRT*'s rewiring and PRM*'s undirected roadmap assume a motion costs the same both ways;
  // forward-only Dubins curves do not (OMPL only warns, then plans badly).
  if (state_space == "dubins" && planner != "bitstar")
    return bad("state_space dubins needs planner bitstar (" + planner +
               " assumes symmetric motions)");
  if (!(time_budget_s >= 0 && time_budget_s <= 3600)) return bad("time_budget_s in [0, 3600]");
  if (!(goal_tolerance_m >= 0 && goal_tolerance_m <= 10)) return bad("goal_tolerance_m in [0, 10]");
  if (!(range_m >= 0 && std::isfinite(range_m))) return bad("range_m >= 0");
  if (max_iterations < 0) return bad("max_iterations >= 0");
  if (simplifier.random_shortcuts < 0 || simplifier.max_failures < 0)
    return bad("simplifier counts must be >= 0");
  std::string w;
  if (!cost.validate(&w)) return bad(w);
  if (!grid.validate(&w)) return bad(w);
  return true;
}

GlobalPlanner::GlobalPlanner(const GlobalPlannerConfig& config) : config_(config) {
  std::string why;
  if (!config.validate(&why)) throw std::invalid_argument(why);
  if (config.quiet_ompl) ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
}

GlobalPlanner::~GlobalPlanner() = default;

bool GlobalPlanner::setGrid(const CostGrid& grid, std::string* why) {
  std::string w;
  if (!grid.validate(&w)) {
    ++stats_.grids_rejected;
    if (why) *why = w;
    return false;
  }
  field_ = std::make_shared<const CostField>(grid, config_.cost);
  ++stats_.grids;
  return true;
}

void GlobalPlanner::setField(std::shared_ptr<const CostField> field) {
  field_ = std::move(field);
  if (field_) ++stats_.grids;
}

PathCost GlobalPlanner::evaluate(const std::vector<Pose2>& path) const {
  if (!field_) {
    PathCost c;
    c.valid = false;
    c.cost = std::numeric_limits<double>::infinity();
    return c;
  }
  std::vector<Eigen::Vector2d> p;
  p.reserve(path.size());
  for (const Pose2& q : path) p.emplace_back(q.x, q.y);
  return field_->pathCost(p);
}

void GlobalPlanner::count(const PlanResult& r) {
  ++stats_.plans;
  switch (r.status) {
    case PlanStatus::Solved:
      ++(r.source == PathSource::Grid ? stats_.solved_grid : stats_.solved_ompl);
      break;
    case PlanStatus::Approximate: ++stats_.approximate; break;
    case PlanStatus::UnreachableGoal: ++stats_.unreachable; break;
    case PlanStatus::StartInvalid: ++stats_.start_invalid; break;
    case PlanStatus::GoalInvalid: ++stats_.goal_invalid; break;
    case PlanStatus::GoalOffMap: ++stats_.goal_off_map; break;
    case PlanStatus::TimedOut: ++stats_.timed_out; break;
    case PlanStatus::NoGrid: ++stats_.no_grid; break;
  }
  stats_.last_plan_s = r.time_s;
  stats_.last_cost = r.ok() ? r.cost.cost : 0.0;
}

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::vector<Pose2> toPoses(const std::vector<Eigen::Vector2d>& p, double goal_yaw) {
  std::vector<Pose2> out(p.size());
  for (size_t i = 0; i < p.size(); ++i) {
    out[i].x = p[i].x();
    out[i].y = p[i].y();
    if (i + 1 < p.size())
      out[i].yaw = std::atan2(p[i + 1].y() - p[i].y(), p[i + 1].x() - p[i].x());
    else
      out[i].yaw = std::isfinite(goal_yaw) ? goal_yaw : (i > 0 ? out[i - 1].yaw : 0.0);
  }
  return out;
}
}  // namespace

PlanResult GlobalPlanner::plan(const Pose2& start, const Pose2& goal) {
  const auto t0 = Clock::now();
  PlanResult r;
  auto finish = [&](PlanStatus s, const std::string& msg) -> PlanResult {
    r.status = s;
    if (!msg.empty()) r.message = r.message.empty() ? msg : r.message + "; " + msg;
    r.time_s = since(t0);
    count(r);
    return r;
  };
  if (!field_) return finish(PlanStatus::NoGrid, "no cost grid yet");
  if (!std::isfinite(start.x) || !std::isfinite(start.y) || !std::isfinite(goal.x) ||
      !std::isfinite(goal.y))
    return finish(PlanStatus::NoGrid, "start or goal is not finite");
  const CostField& f = *field_;
  int sx, sy, gx, gy;
  if (!f.cellOf(start.x, start.y, &sx, &sy)) return finish(PlanStatus::StartInvalid, "start is off the map");
  // A start in an obstacle's margin: plan from the nearest free cell (the way out first).
  Pose2 from = start;
  bool escaped = false;
  if (f.blocked(sx, sy) && !f.lethal(sx, sy) && config_.start_escape_m > 0) {
    const int k = static_cast<int>(std::ceil(config_.start_escape_m / f.resolution()));
    double best = std::numeric_limits<double>::infinity();
    for (int dy = -k; dy <= k; ++dy)
      for (int dx = -k; dx <= k; ++dx) {
        const int ix = sx + dx, iy = sy + dy;
        if (!f.insideCell(ix, iy) || f.blocked(ix, iy)) continue;
        const Eigen::Vector2d c = f.cellCenter(ix, iy);
        const double d = std::hypot(c.x() - start.x, c.y() - start.y);
        if (d <= config_.start_escape_m && d < best) {
          best = d;
          from.x = c.x(), from.y = c.y();
          escaped = true;
        }
      }
    if (escaped) {
      f.cellOf(from.x, from.y, &sx, &sy);
      r.message = "start within robot_radius_m of an obstacle: planned from the free cell " +
                  std::to_string(best).substr(0, 4) + " m away";
    }
  }
  if (f.blocked(sx, sy))
    return finish(PlanStatus::StartInvalid,
                  f.lethal(sx, sy) ? "start is inside an obstacle"
                                   : "start is within robot_radius_m of an obstacle");
  if (!f.cellOf(goal.x, goal.y, &gx, &gy)) return finish(PlanStatus::GoalOffMap, "goal is off the map");
  if (f.blocked(gx, gy))
    return finish(PlanStatus::GoalInvalid,
                  f.lethal(gx, gy) ? "goal is inside an obstacle"
                                   : "goal is within robot_radius_m of an obstacle");
  if (f.component(sx, sy) != f.component(gx, gy))
    return finish(PlanStatus::UnreachableGoal,
                  "goal is not connected to the start (enclosed by obstacles)");

  OmplProblem problem(f, config_, from, goal);
  OmplOutcome out = problem.solve();
  r.ompl_time_s = out.solve_time_s;
  r.first_solution_s = out.first_solution_s;
  std::vector<Eigen::Vector2d> path;
  if (out.exact) {
    path = std::move(out.path);
    r.raw_cost = f.pathCost(path).cost;
    r.source = PathSource::Ompl;
    if (config_.simplify && config_.state_space == "r2")
      r.simplifications = simplifyPath(f, config_.simplifier, &path);
  } else if (config_.grid_fallback) {
    r.message = out.approximate ? "OMPL found only an approximate path" : "OMPL found no path";
    r.message += " in " + std::to_string(out.solve_time_s) + " s; grid fallback";
    const GridPlanResult g = GridPlanner(config_.grid).plan(f, Eigen::Vector2d(from.x, from.y),
                                                            Eigen::Vector2d(goal.x, goal.y));
    if (!g.found) return finish(PlanStatus::UnreachableGoal, g.message);
    path = g.path;
    r.source = PathSource::Grid;
    if (config_.simplify) r.simplifications = simplifyPath(f, config_.simplifier, &path);
  } else if (out.approximate) {
    path = std::move(out.path);
    r.raw_cost = f.pathCost(path).cost;
    r.source = PathSource::Ompl;
    r.path = toPoses(path, std::numeric_limits<double>::quiet_NaN());
    r.cost = f.pathCost(path);
    return finish(PlanStatus::Approximate,
                  "OMPL reached within " + std::to_string(out.goal_distance) + " m of the goal");
  } else {
    return finish(PlanStatus::TimedOut,
                  "OMPL found no path in " + std::to_string(out.solve_time_s) + " s");
  }
  r.cost = f.pathCost(path);
  if (config_.state_space == "dubins" && r.source == PathSource::Ompl)
    r.path = std::move(out.poses);  // headings from the Dubins curves
  else
    r.path = toPoses(path, goal.yaw);
  if (escaped) {
    // the way out is not a valid motion (it starts in the margin): its length, at street cost
    const double out_m = std::hypot(from.x - start.x, from.y - start.y);
    r.cost.cost += out_m;
    r.cost.length_m += out_m;
    Pose2 s0 = start;
    s0.yaw = std::atan2(from.y - start.y, from.x - start.x);
    r.path.insert(r.path.begin(), s0);
  }
  return finish(PlanStatus::Solved, "");
}

}  // namespace planning
}  // namespace vegetation_nav
