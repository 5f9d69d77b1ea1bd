#include "vegetation_nav/core/planning/path_follower.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace vegetation_nav {
namespace planning {

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

const char* followStateName(FollowState s) {
  switch (s) {
    case FollowState::Idle: return "idle";
    case FollowState::Following: return "following";
    case FollowState::GoalReached: return "goal_reached";
    case FollowState::BlockedAhead: return "blocked_ahead";
    case FollowState::BadInput: return "bad_input";
  }
  return "unknown";
}

bool PathFollowerConfig::validate(std::string* why) const {
  auto bad = [&](const std::string& w) {
    if (why) *why = "path follower: " + w;
    return false;
  };
  if (!(lookahead_m > 0 && lookahead_m < 100)) return bad("lookahead_m in (0, 100)");
  if (!(max_speed > 0 && max_speed < 20)) return bad("max_speed in (0, 20)");
  if (!(min_speed >= 0 && min_speed <= max_speed)) return bad("min_speed in [0, max_speed]");
  if (!(max_yaw_rate > 0 && max_yaw_rate < 20)) return bad("max_yaw_rate in (0, 20)");
  if (!(max_accel > 0 && max_decel > 0)) return bad("max_accel and max_decel must be > 0");
  if (!(goal_tolerance_m > 0 && goal_tolerance_m < 100)) return bad("goal_tolerance_m > 0");
  if (!(rotate_in_place_rad > 0 && rotate_in_place_rad <= kPi))
    return bad("rotate_in_place_rad in (0, pi]");
  if (!(stop_distance_m >= 0 && stop_clearance_m >= 0 && std::isfinite(stop_distance_m) &&
        std::isfinite(stop_clearance_m)))
    return bad("stop_distance_m and stop_clearance_m must be >= 0");
  return true;
}

PathFollower::PathFollower(const PathFollowerConfig& config) : config_(config) {
  std::string why;
  if (!config.validate(&why)) throw std::invalid_argument(why);
}

bool PathFollower::setPath(const std::vector<Pose2>& path) {
  for (const Pose2& p : path) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) {
      ++stats_.bad_paths;
      clearPath();
      return false;
    }
  }
  pts_.clear();
  for (const Pose2& p : path) {
    const Eigen::Vector2d q(p.x, p.y);
    if (pts_.empty() || (q - pts_.back()).norm() > 1e-9) pts_.push_back(q);
  }
  if (pts_.size() == 1) pts_.push_back(pts_.back());  // a single point: a goal where we stand
  s_.assign(pts_.size(), 0.0);
  for (size_t i = 1; i < pts_.size(); ++i) s_[i] = s_[i - 1] + (pts_[i] - pts_[i - 1]).norm();
  s_proj_ = 0.0;
  done_ = false;
  ++stats_.paths;
  return true;
}

void PathFollower::clearPath() {
  pts_.clear();
  s_.clear();
  s_proj_ = 0.0;
  done_ = false;
}

Eigen::Vector2d PathFollower::pointAt(double s) const {
  if (s <= 0) return pts_.front();
  if (s >= s_.back()) return pts_.back();
  const size_t k = std::upper_bound(s_.begin(), s_.end(), s) - s_.begin() - 1;
  const double l = s_[k + 1] - s_[k];
  const double t = l > 0 ? (s - s_[k]) / l : 0.0;
  return pts_[k] + t * (pts_[k + 1] - pts_[k]);
}

bool PathFollower::blockedAhead(const CostField& f, double s_from) const {
  const double step = 0.5 * f.resolution();
  const int r = static_cast<int>(std::ceil(config_.stop_clearance_m / f.resolution()));
  const double r2 = config_.stop_clearance_m * config_.stop_clearance_m;
  const double s_to = std::min(s_.back(), s_from + config_.stop_distance_m);
  for (double s = s_from; s <= s_to + 1e-9; s += step) {
    const Eigen::Vector2d p = pointAt(s);
    int cx, cy;
    if (!f.cellOf(p.x(), p.y(), &cx, &cy)) continue;  // off the map: not known to be lethal
    for (int dy = -r; dy <= r; ++dy) {
      for (int dx = -r; dx <= r; ++dx) {
        const int ix = cx + dx, iy = cy + dy;
        if (!f.insideCell(ix, iy) || !f.lethal(ix, iy)) continue;
        if ((f.cellCenter(ix, iy) - p).squaredNorm() <= r2 + 0.5 * f.resolution() * f.resolution())
          return true;
      }
    }
  }
  return false;
}

FollowCommand PathFollower::compute(const Pose2& pose, double dt, const CostField* field) {
  ++stats_.commands;
  FollowCommand c;
  if (!std::isfinite(pose.x) || !std::isfinite(pose.y) || !std::isfinite(pose.yaw) ||
      !std::isfinite(dt) || dt < 0) {
    ++stats_.bad_input;
    v_prev_ = 0.0;
    c.state = FollowState::BadInput;
    return c;
  }
  if (!hasPath()) {
    v_prev_ = 0.0;
    c.state = FollowState::Idle;
    return c;
  }
  const Eigen::Vector2d p(pose.x, pose.y);
  // projection: the closest point of the path at or after the previous projection, searched
  // within a window so that a path passing near itself is not short-cut
  const double window = std::max(3.0 * config_.lookahead_m, 2.0);
  double best_d2 = std::numeric_limits<double>::infinity(), best_s = s_proj_;
  for (size_t k = 0; k + 1 < pts_.size(); ++k) {
    if (s_[k + 1] < s_proj_ - 1e-9) continue;
    if (s_[k] > s_proj_ + window) break;
    const Eigen::Vector2d a = pts_[k], d = pts_[k + 1] - pts_[k];
    const double l2 = d.squaredNorm();
    double t = l2 > 0 ? (p - a).dot(d) / l2 : 0.0;
    t = std::min(std::max(t, 0.0), 1.0);
    double s = s_[k] + t * std::sqrt(l2);
    if (s < s_proj_) {
      s = s_proj_;
      t = l2 > 0 ? (s - s_[k]) / std::sqrt(l2) : 0.0;
    }
    const double d2 = (a + t * d - p).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best_s = s;
    }
  }
  s_proj_ = best_s;
  c.cross_track_m = std::sqrt(best_d2);
  const double remaining = s_.back() - s_proj_;
  const double to_end = (pts_.back() - p).norm();
  c.distance_to_goal_m = std::max(remaining, to_end);
  if (done_ || (to_end <= config_.goal_tolerance_m && remaining <= config_.goal_tolerance_m + 1.0)) {
    if (!done_) ++stats_.goals_reached;
    done_ = true;
    v_prev_ = 0.0;
    c.state = FollowState::GoalReached;
    return c;
  }
  if (field && config_.stop_distance_m > 0 && blockedAhead(*field, s_proj_)) {
    ++stats_.blocked;
    v_prev_ = 0.0;
    c.state = FollowState::BlockedAhead;
    return c;
  }
  c.state = FollowState::Following;
  // lookahead point (the path end once it is closer than the lookahead)
  const Eigen::Vector2d target = pointAt(s_proj_ + config_.lookahead_m);
  const Eigen::Vector2d rel = target - p;
  const double cy = std::cos(pose.yaw), sy = std::sin(pose.yaw);
  const double lx = cy * rel.x() + sy * rel.y(), ly = -sy * rel.x() + cy * rel.y();
  const double l2 = std::max(lx * lx + ly * ly, 1e-9);
  const double heading_err = std::atan2(ly, lx);
  if (std::abs(heading_err) > config_.rotate_in_place_rad) {
    v_prev_ = 0.0;
    c.v = 0.0;
    c.w = std::copysign(std::min(config_.max_yaw_rate, 1.5 * std::abs(heading_err)), heading_err);
    return c;
  }
  const double k = 2.0 * ly / l2;
  double v = config_.max_speed;
  if (std::abs(k) > 1e-9) v = std::min(v, config_.max_yaw_rate / std::abs(k));
  v = std::min(v, std::sqrt(2.0 * config_.max_decel * std::max(0.0, to_end - 0.5 * config_.goal_tolerance_m)));
  v = std::max(v, config_.min_speed);
  v = std::min(v, v_prev_ + config_.max_accel * dt);
  v_prev_ = v;
  c.v = v;
  c.w = std::min(std::max(v * k, -config_.max_yaw_rate), config_.max_yaw_rate);
  return c;
}

}  // namespace planning
}  // namespace vegetation_nav
