#include "vegetation_nav/core/evaluation/driven_path.hpp"

#include <algorithm>
#include <cmath>

#include "vegetation_nav/core/sim/material.hpp"

namespace vegetation_nav {

void DrivenPath::add(double x, double y) {
  if (!std::isfinite(x) || !std::isfinite(y)) return;
  const Eigen::Vector2d p(x, y);
  if (pts_.empty() || (p - pts_.back()).norm() >= min_step_) pts_.push_back(p);
}

DrivenPathScore DrivenPath::score(const sim::World& world, double step_m) const {
  return scorePolyline(pts_, world, step_m);
}

DrivenPathScore scorePolyline(const std::vector<Eigen::Vector2d>& pts, const sim::World& world,
                              double step_m) {
  DrivenPathScore s;
  const double step = step_m > 0 ? step_m : 0.02;
  for (std::size_t i = 1; i < pts.size(); ++i) {
    const Eigen::Vector2d d = pts[i] - pts[i - 1];
    const double len = d.norm();
    if (!(len > 0)) continue;
    s.length_m += len;
    const int n = std::max(1, static_cast<int>(std::ceil(len / step)));
    const double piece = len / n;
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector2d q = pts[i - 1] + d * ((k + 0.5) / n);
      if (isVegetation(world.materialAt(q.x(), q.y()))) s.vegetation_m += piece;
    }
  }
  return s;
}

}  // namespace vegetation_nav
