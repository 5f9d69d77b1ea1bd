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

  OmplProblem problem(f, config_, start, goal);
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
    const GridPlanResult g = GridPlanner(config_.grid).plan(f, Eigen::Vector2d(start.x, start.y),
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
  return finish(PlanStatus::Solved, "");
}

}  // namespace planning
}  // namespace vegetation_nav
