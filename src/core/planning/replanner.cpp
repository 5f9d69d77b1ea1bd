#include "vegetation_nav/core/planning/replanner.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace vegetation_nav {
namespace planning {

namespace {
// A map update must raise the remainder's J by the factor AND by this much [m of street] to
// trigger a replan: near the goal a few centimetres of new cost would otherwise be "much worse".
constexpr double kMinIncrease = 1.0;

std::string costText(const PathCost& c) {
  char b[160];
  std::snprintf(b, sizeof(b), "J %.2f (%.2f m, %.2f m on vegetation, %.2f m unknown)", c.cost,
                c.length_m, c.vegetation_m, c.unknown_m);
  return b;
}
}  // namespace

const char* reasonName(ReplanReason r) {
  switch (r) {
    case ReplanReason::None: return "none";
    case ReplanReason::NewGoal: return "new_goal";
    case ReplanReason::FirstMap: return "first_map";
    case ReplanReason::PathBlocked: return "path_blocked";
    case ReplanReason::PathWorse: return "path_worse";
    case ReplanReason::Periodic: return "periodic";
  }
  return "unknown";
}

void ReplannerConfig::visit(ConfigVisitor& v) {
  planner.visit(v);
  v.field("replan_period_s", &replan_period_s, 0.0, 3600.0,
          "[s] replan this often while a goal is active (0 = only on goals and map changes)");
  v.field("cost_increase_factor", &cost_increase_factor, 1.0, 1e6,
          "replan at once when a map update raises the remaining path's cost by this factor");
  v.field("min_improvement", &min_improvement, 0.0, 1.0,
          "a periodic replan replaces the path only if it is this share cheaper");
  v.field("goal_reached_m", &goal_reached_m, 0.0, 100.0, "[m] planning stops this close to the goal");
}

bool ReplannerConfig::validate(std::string* why) const {
  if (!planner.validate(why)) return false;
  auto bad = [&](const std::string& w) {
    if (why) *why = "replanner: " + w;
    return false;
  };
  if (!(replan_period_s >= 0 && replan_period_s <= 3600)) return bad("replan_period_s in [0, 3600]");
  if (!(cost_increase_factor >= 1 && std::isfinite(cost_increase_factor)))
    return bad("cost_increase_factor >= 1");
  if (!(min_improvement >= 0 && min_improvement < 1)) return bad("min_improvement in [0, 1)");
  if (!(goal_reached_m >= 0 && goal_reached_m <= 100)) return bad("goal_reached_m in [0, 100]");
  return true;
}

std::vector<Eigen::Vector2d> pathRemainder(const std::vector<Pose2>& path, double x, double y) {
  std::vector<Eigen::Vector2d> out;
  if (path.empty()) return out;
  const Eigen::Vector2d p(x, y);
  if (path.size() == 1 || !std::isfinite(x) || !std::isfinite(y)) {
    for (const Pose2& q : path) out.emplace_back(q.x, q.y);
    return out;
  }
  double best = std::numeric_limits<double>::infinity();
  size_t seg = 0;
  Eigen::Vector2d proj(path[0].x, path[0].y);
  for (size_t k = 0; k + 1 < path.size(); ++k) {
    const Eigen::Vector2d a(path[k].x, path[k].y), b(path[k + 1].x, path[k + 1].y);
    const Eigen::Vector2d d = b - a;
    const double l2 = d.squaredNorm();
    const double t = l2 > 0 ? std::min(1.0, std::max(0.0, (p - a).dot(d) / l2)) : 0.0;
    const Eigen::Vector2d q = a + t * d;
    const double e = (q - p).squaredNorm();
    if (e < best) {
      best = e;
      seg = k;
      proj = q;
    }
  }
  out.push_back(proj);
  for (size_t k = seg + 1; k < path.size(); ++k) {
    const Eigen::Vector2d q(path[k].x, path[k].y);
    if ((q - out.back()).norm() > 1e-9) out.push_back(q);
  }
  if (out.size() == 1) out.push_back(out.back());
  return out;
}

Replanner::Replanner(const ReplannerConfig& config) : config_(config), planner_(config.planner) {
  std::string why;
  if (!config.validate(&why)) throw std::invalid_argument(why);
}

void Replanner::setGoal(const Pose2& goal) {
  goal_ = goal;
  has_goal_ = true;
  path_.clear();
  pending_ = ReplanReason::NewGoal;
  waiting_for_map_ = false;
  ++stats_.goals;
}

void Replanner::cancelGoal() {
  has_goal_ = false;
  path_.clear();
  pending_ = ReplanReason::None;
  waiting_for_map_ = false;
}

ReplanReason Replanner::setField(std::shared_ptr<const CostField> field, const Pose2* robot) {
  const std::shared_ptr<const CostField> old = planner_.field();
  planner_.setField(field);
  ++stats_.maps;
  if (!has_goal_ || !field) return ReplanReason::None;
  auto raise = [&](ReplanReason r) {
    if (pending_ == ReplanReason::None) pending_ = r;
    return r;
  };
  if (waiting_for_map_) {
    waiting_for_map_ = false;
    return raise(ReplanReason::FirstMap);
  }
  if (path_.empty() || !old) return ReplanReason::None;
  std::vector<Eigen::Vector2d> rem;
  if (robot) {
    rem = pathRemainder(path_, robot->x, robot->y);
  } else {
    for (const Pose2& q : path_) rem.emplace_back(q.x, q.y);
  }
  const PathCost now_cost = field->pathCost(rem);
  if (!now_cost.valid) return raise(ReplanReason::PathBlocked);
  const PathCost before = old->pathCost(rem);
  if (before.valid && now_cost.cost > config_.cost_increase_factor * before.cost &&
      now_cost.cost > before.cost + kMinIncrease)
    return raise(ReplanReason::PathWorse);
  return ReplanReason::None;
}

ReplanReason Replanner::due(double now) const {
  if (!has_goal_) return ReplanReason::None;
  if (pending_ != ReplanReason::None) return pending_;
  if (waiting_for_map_) return ReplanReason::None;  // a map will make it due
  if (config_.replan_period_s > 0 && planned_once_ &&
      (now - last_plan_ >= config_.replan_period_s || now < last_plan_))
    return ReplanReason::Periodic;
  return ReplanReason::None;
}

ReplanOutcome Replanner::plan(const Pose2& robot, double now) {
  ReplanOutcome o;
  o.reason = pending_ != ReplanReason::None ? pending_ : ReplanReason::Periodic;
  pending_ = ReplanReason::None;
  planned_once_ = true;
  last_plan_ = now;
  if (!has_goal_) return o;
  switch (o.reason) {
    case ReplanReason::NewGoal: ++stats_.replans_goal; break;
    case ReplanReason::FirstMap: ++stats_.replans_first_map; break;
    case ReplanReason::PathBlocked: ++stats_.replans_blocked; break;
    case ReplanReason::PathWorse: ++stats_.replans_worse; break;
    default: ++stats_.replans_periodic; break;
  }
  const bool had_path = !path_.empty();
  const double to_goal = std::hypot(goal_.x - robot.x, goal_.y - robot.y);
  if (std::isfinite(to_goal) && to_goal <= config_.goal_reached_m) {
    has_goal_ = false;
    path_.clear();
    ++stats_.goals_reached;
    o.status = "goal_reached";
    o.message = "within " + std::to_string(to_goal) + " m of the goal";
    return o;
  }
  if (!planner_.field()) {
    waiting_for_map_ = true;
    ++stats_.failures;
    o.status = "no_map";
    o.message = "no cost map yet; planning when the first one arrives";
    o.publish = true;
    o.path_changed = had_path;
    path_.clear();
    return o;
  }
  ++stats_.plans;
  o.result = planner_.plan(robot, goal_);
  const PlanResult& r = o.result;
  if (!r.ok()) {
    ++stats_.failures;
    path_.clear();
    o.status = statusName(r.status);
    o.message = r.message;
    o.publish = true;
    o.path_changed = had_path;
    return o;
  }
  o.status = "solved";
  if (o.reason == ReplanReason::Periodic && had_path) {
    const PathCost cur = planner_.field()->pathCost(pathRemainder(path_, robot.x, robot.y));
    if (cur.valid && r.cost.cost > (1.0 - config_.min_improvement) * cur.cost) {
      ++stats_.paths_kept;
      o.message = "kept the current path (" + costText(cur) + "; new " + costText(r.cost) + ")";
      o.publish = true;
      o.path = path_;
      return o;
    }
    ++stats_.paths_replaced;
  }
  path_ = r.path;
  o.publish = true;
  o.path_changed = true;
  o.path = path_;
  o.message = std::string(sourceName(r.source)) + " path, " + costText(r.cost);
  if (!r.message.empty()) o.message += "; " + r.message;
  return o;
}

}  // namespace planning
}  // namespace vegetation_nav
