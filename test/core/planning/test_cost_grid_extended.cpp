// CostGrid::extendedTo: the map's cost grid grown by unknown cells to hold the goal
// (evaluate_navigation, GlobalPlanner's goal_margin_m): cells keep position and value.
#include <gtest/gtest.h>

#include "vegetation_nav/core/planning/cost_field.hpp"
#include "vegetation_nav/core/planning/grid_planner.hpp"

using namespace vegetation_nav::planning;

TEST(CostGridExtended, KeepsEveryCellAndAddsUnknownOnTheLattice) {
  CostGrid g(1.0, -2.0, 0.1, 30, 20, 0.0f);
  g.at(0, 0) = 0.5f;
  g.at(29, 19) = CostGrid::kLethal;
  const CostGrid e = g.extendedTo(-3.05, -2.0, 10.0, 4.0);
  // lattice: the origin moves by whole cells (41 to cover -3.05), x to 10.0, y to 4.0
  EXPECT_NEAR(e.origin_x, 1.0 - 4.1, 1e-9);
  EXPECT_NEAR(e.origin_y, -2.0, 1e-9);
  EXPECT_LE(e.origin_x, -3.05);
  EXPECT_GE(e.maxX(), 10.0 - 1e-9);
  EXPECT_GE(e.maxY(), 4.0 - 1e-9);
  EXPECT_LT(e.maxX() - 10.0, 0.1);
  std::string why;
  ASSERT_TRUE(e.validate(&why)) << why;
  // every old cell at the same place with the same value
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) {
      int jx, jy;
      ASSERT_TRUE(e.cellOf(g.cellCenterX(ix), g.cellCenterY(iy), &jx, &jy));
      ASSERT_EQ(e.at(jx, jy), g.at(ix, iy)) << ix << "," << iy;
    }
  int ux, uy;
  ASSERT_TRUE(e.cellOf(-3.0, 3.9, &ux, &uy));
  EXPECT_TRUE(CostGrid::isUnknown(e.at(ux, uy)));
  size_t unknown = 0;
  for (float c : e.cost) unknown += CostGrid::isUnknown(c);
  EXPECT_EQ(unknown, e.cost.size() - g.cost.size());
}

TEST(CostGridExtended, CoveredOrBadBoxLeavesTheGrid) {
  const CostGrid g(0.0, 0.0, 0.1, 10, 10, 0.2f);
  const CostGrid same = g.extendedTo(0.2, 0.2, 0.8, 0.9);
  EXPECT_EQ(same.width, 10);
  EXPECT_EQ(same.height, 10);
  EXPECT_EQ(g.extendedTo(std::nan(""), 0, 5, 5).width, 10);
  EXPECT_EQ(g.extendedTo(5, 5, 0, 0).width, 10);  // min > max
}

TEST(CostGridExtended, AGoalBeyondTheMapBecomesPlannable) {
  // a 5 m x 5 m street map; the goal 20 m ahead lies off it until the grid is extended
  const CostGrid map(0.0, 0.0, 0.1, 50, 50, 0.0f);
  CostModelConfig cm;
  const Eigen::Vector2d start(1.05, 2.55), goal(20.05, 2.55);  // cell centres
  const CostField small(map, cm);
  int ix, iy;
  EXPECT_FALSE(small.cellOf(goal.x(), goal.y(), &ix, &iy));
  const CostGrid big = map.extendedTo(-5.0, -5.0, goal.x() + 5.0, 7.5);
  const CostField field(big, cm);
  const GridPlanResult r = GridPlanner(GridPlannerConfig()).plan(field, start, goal);
  ASSERT_TRUE(r.found) << r.message;
  const PathCost c = field.pathCost(r.path);
  EXPECT_NEAR(c.length_m, 19.0, 0.01);
  EXPECT_NEAR(c.unknown_m, 15.0, 0.15);  // the part beyond the map, at unknown_cost
  EXPECT_NEAR(c.cost, 19.0 + cm.unknown_cost * c.unknown_m, 1e-6);
}
