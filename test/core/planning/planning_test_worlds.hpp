#pragma once
// Small hand-built cost grids shared by the planning tests.
#include "vegetation_nav/core/planning/cost_grid.hpp"

namespace vegetation_nav {
namespace planning {
namespace test {

/// Fills the cells whose centres lie in [x0, x1) x [y0, y1) with `value`.
inline void fill(CostGrid* g, double x0, double y0, double x1, double y1, float value) {
  for (int iy = 0; iy < g->height; ++iy)
    for (int ix = 0; ix < g->width; ++ix) {
      const double x = g->cellCenterX(ix), y = g->cellCenterY(iy);
      if (x >= x0 && x < x1 && y >= y0 && y < y1) g->at(ix, iy) = value;
    }
}

/// Fig. 8 in miniature (30 m x 20 m, 0.2 m cells): a lawn with a U-shaped street around it.
/// Start (2, 2) and goal (28, 2) are on the street; the straight line between them (26 m)
/// crosses the lawn, the street around is about 50 m.
///   y 14..18: street across the top; x 0..4 and x 26..30: streets down the sides.
inline CostGrid streetAroundLawn(double resolution = 0.2) {
  CostGrid g(0.0, 0.0, resolution, static_cast<int>(30.0 / resolution + 0.5),
             static_cast<int>(20.0 / resolution + 0.5), 1.0f);
  fill(&g, 0, 0, 4, 18, 0.0f);
  fill(&g, 0, 14, 30, 18, 0.0f);
  fill(&g, 26, 0, 30, 18, 0.0f);
  return g;
}

/// A free 20 m x 10 m street field (0.1 m) with a wall across x = 10 that leaves one gap of
/// `gap` m at y in [4, 4 + gap).
inline CostGrid wallWithGap(double gap, double resolution = 0.1) {
  CostGrid g(0.0, 0.0, resolution, static_cast<int>(20.0 / resolution + 0.5),
             static_cast<int>(10.0 / resolution + 0.5), 0.0f);
  fill(&g, 10.0, 0.0, 10.4, 4.0, CostGrid::kLethal);
  fill(&g, 10.0, 4.0 + gap, 10.4, 10.0, CostGrid::kLethal);
  return g;
}

}  // namespace test
}  // namespace planning
}  // namespace vegetation_nav
