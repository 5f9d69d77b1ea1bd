#pragma once
/// @file The grid reference planner: A* over the cells of a CostField with the same cost as
/// the OMPL planner (a move between neighbouring cell centres costs exactly what
/// CostField::segmentCost says for that segment). 8-connected by default (diagonal moves need
/// both side cells free: the segment touches them at the corner); 16-connected adds the
/// (1, 2) knight moves, which cut the 8-connected metric error (up to 8 % longer than the
/// straight line) to under 3 %. It measures the OMPL path quality and is the GlobalPlanner's
/// fallback when OMPL finds no path in time.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "vegetation_nav/core/planning/cost_field.hpp"

namespace vegetation_nav {
namespace planning {

struct GridPlannerConfig {
  int connectivity = 8;  ///< 8 or 16
  /// Heuristic weight (1 = optimal A*; > 1 faster, at most that factor worse).
  double heuristic_weight = 1.0;
  bool validate(std::string* why) const;
};

struct GridPlanResult {
  bool found = false;
  std::vector<Eigen::Vector2d> path;  ///< start, cell centres (collinear runs merged), goal
  double cost = 0.0;                  ///< grid cost of the path (== field.pathCost(path).cost)
  size_t expanded = 0;                ///< cells taken off the open list
  std::string message;                ///< why not found
};

class GridPlanner {
 public:
  /// @throws std::invalid_argument if !config.validate().
  explicit GridPlanner(const GridPlannerConfig& config = GridPlannerConfig());
  /// Plans from start to goal [m] over `field`. Start and goal must be valid states; the
  /// path joins them to the centres of their cells.
  GridPlanResult plan(const CostField& field, const Eigen::Vector2d& start,
                      const Eigen::Vector2d& goal) const;
  const GridPlannerConfig& config() const { return config_; }

 private:
  GridPlannerConfig config_;
};

}  // namespace planning
}  // namespace vegetation_nav
