#pragma once
/// @file The planner's input: a ROS-free 2D cost grid. One float per cell: the vegetation cost
/// in [0, 1] (0 street, 1 certain vegetation), or one of two sentinels, unknown and lethal.
/// Cell (0, 0) has its lower-left corner at (origin_x, origin_y); cells are row-major, x
/// fastest, axis-aligned with the planning frame (nav_msgs/OccupancyGrid's layout without the
/// origin's rotation). Any grid fills it in a loop; fromOccupancy() reads OccupancyGrid values.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace vegetation_nav {
namespace planning {

struct CostGrid {
  /// Sentinel: nothing is known about the cell (planned over at CostModelConfig::unknown_cost).
  static constexpr float kUnknown = -1.0f;
  /// Sentinel: the cell is an obstacle (never entered, inflated by the robot radius).
  static constexpr float kLethal = std::numeric_limits<float>::infinity();

  double origin_x = 0.0;    ///< [m] x of the lower-left corner of cell (0, 0)
  double origin_y = 0.0;    ///< [m]
  double resolution = 0.1;  ///< [m] cell edge
  int width = 0;            ///< cells along x
  int height = 0;           ///< cells along y
  std::vector<float> cost;  ///< width * height: [0, 1], kUnknown or kLethal

  CostGrid() = default;
  /// A grid of width x height cells, all `fill`.
  CostGrid(double origin_x, double origin_y, double resolution, int width, int height,
           float fill = kUnknown);

  static bool isLethal(float c) { return c == kLethal; }
  /// Negative values and NaN count as unknown.
  static bool isUnknown(float c) { return !(c >= 0.0f); }

  size_t index(int ix, int iy) const { return static_cast<size_t>(iy) * width + ix; }
  float at(int ix, int iy) const { return cost[index(ix, iy)]; }
  float& at(int ix, int iy) { return cost[index(ix, iy)]; }
  bool insideCell(int ix, int iy) const { return ix >= 0 && iy >= 0 && ix < width && iy < height; }
  /// Cell of (x, y) [m]; false when outside the grid.
  bool cellOf(double x, double y, int* ix, int* iy) const;
  bool inside(double x, double y) const;
  double cellCenterX(int ix) const { return origin_x + (ix + 0.5) * resolution; }
  double cellCenterY(int iy) const { return origin_y + (iy + 0.5) * resolution; }
  double maxX() const { return origin_x + width * resolution; }
  double maxY() const { return origin_y + height * resolution; }

  /// A copy grown by `fill` cells (kUnknown: optimistic exploration beyond a map that does not
  /// reach the goal yet) so that it covers [min_x, max_x] x [min_y, max_y] [m]. New cells lie
  /// on the same lattice, so every cell keeps its position and value; the grid is never
  /// shrunk. Non-finite bounds leave it as it is.
  CostGrid extendedTo(double min_x, double min_y, double max_x, double max_y,
                      float fill = kUnknown) const;

  /// Geometry sane (finite origin, resolution > 0, sizes > 0 and below 2^15 per side so that
  /// cell indices fit in int32) and every value in [0, 1] or a sentinel.
  bool validate(std::string* why) const;

  /// From nav_msgs/OccupancyGrid conventions (`data`, width * height values): negative
  /// unknown, >= lethal_value lethal, otherwise the vegetation cost min(1, v / full_cost_value).
  /// Defaults: 0..99 cost, 100 lethal. The map's `cost` layer (core/map) writes P(v) = 1 as
  /// VegetationMapConfig::vegetation_cost_max (80): pass that as full_cost_value.
  static bool fromOccupancy(double origin_x, double origin_y, double resolution, int width,
                            int height, const std::vector<int8_t>& data, CostGrid* out,
                            std::string* why, int full_cost_value = 99, int lethal_value = 100);
};

}  // namespace planning
}  // namespace vegetation_nav
