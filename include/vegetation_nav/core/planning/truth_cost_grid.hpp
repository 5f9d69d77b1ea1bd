#pragma once
/// @file A CostGrid from the simulator's ground truth (evaluation only: the robot never sees
/// it). Vegetation cost = share of truth samples in the cell on vegetation materials; lethal =
/// a primitive (wall, trunk, bush, box, column) reaching into the robot's height band over the
/// cell; unknown = outside the simulated world. Curbs and steps are not lethal here (the map's
/// `cost` layer decides steps from its own heights). bench_planner and evaluate_navigation use
/// it as the best map the robot could ever build, to measure the planner alone.
#include <string>

#include "vegetation_nav/core/planning/cost_grid.hpp"
#include "vegetation_nav/core/sim/world.hpp"

namespace vegetation_nav {
namespace planning {

struct TruthCostConfig {
  double origin_x = -10.0;  ///< [m] lower-left corner of the grid
  double origin_y = -29.0;  ///< [m]
  double size_x_m = 100.0;  ///< [m]
  double size_y_m = 100.0;  ///< [m]
  double resolution = 0.1;  ///< [m]
  int samples = 2;          ///< truth samples per cell and axis (vegetation share, obstacles)
  /// [m] band above the ground in which a primitive is an obstacle for the robot: from
  /// min_obstacle_height_m (lower parts are steps) to robot_height_m (tree crowns above pass).
  double min_obstacle_height_m = 0.05;
  double robot_height_m = 1.2;
  bool validate(std::string* why) const;
};

/// False + *why on a bad config.
bool truthCostGrid(const sim::World& world, const TruthCostConfig& config, CostGrid* out,
                   std::string* why);

}  // namespace planning
}  // namespace vegetation_nav
