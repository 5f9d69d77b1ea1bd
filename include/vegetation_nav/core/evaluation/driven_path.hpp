#pragma once
/// @file The path a robot really drove, scored against the simulator's ground truth
/// (evaluate_navigation, closed-loop tests): its length and how much of it lay over
/// vegetation. Evaluation only: the robot never sees the truth.
#include <Eigen/Core>
#include <vector>

#include "vegetation_nav/core/sim/world.hpp"

namespace vegetation_nav {

struct DrivenPathScore {
  double length_m = 0.0;      ///< polyline length
  double vegetation_m = 0.0;  ///< of it over truth vegetation (isVegetation)
  /// vegetation_m / length_m (0 for an empty path).
  double vegetationShare() const { return length_m > 0 ? vegetation_m / length_m : 0.0; }
};

class DrivenPath {
 public:
  /// `min_step_m`: a new position is kept once it is this far from the last kept one (the
  /// truth pose jitters at rest; a stop must not add length).
  explicit DrivenPath(double min_step_m = 0.05) : min_step_(min_step_m) {}
  void add(double x, double y);
  const std::vector<Eigen::Vector2d>& points() const { return pts_; }
  /// Length and metres over vegetation, the material sampled every `step_m` along each
  /// segment (at the sample's midpoint: each sample stands for its own piece).
  DrivenPathScore score(const sim::World& world, double step_m = 0.02) const;

 private:
  double min_step_;
  std::vector<Eigen::Vector2d> pts_;
};

/// Same for any polyline (e.g. a planned path).
DrivenPathScore scorePolyline(const std::vector<Eigen::Vector2d>& pts, const sim::World& world,
                              double step_m = 0.02);

}  // namespace vegetation_nav
