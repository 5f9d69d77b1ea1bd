// The simulator's `navigation` scenario is the paper's Fig. 8 and a fair test of issue 13's
// goals: the goal 80 m straight ahead, the straight line obstacle-free but over a lawn, and a
// street around it whose grass-free optimum is at most ~1.2x the straight line (so "length
// <= 1.3x shortest" can be met honestly). Checked on the ground-truth cost grid for a few
// seeds; the layout changes with the seed.
#include <gtest/gtest.h>

#include <cmath>

#include "vegetation_nav/core/planning/cost_field.hpp"
#include "vegetation_nav/core/planning/grid_planner.hpp"
#include "vegetation_nav/core/planning/truth_cost_grid.hpp"
#include "vegetation_nav/core/sim/scenarios.hpp"

using namespace vegetation_nav;
using namespace vegetation_nav::planning;

TEST(NavigationWorld, StraightLineOverTheLawnAndAShortStreetAround) {
  double previous_length = 0.0;
  for (uint64_t seed : {1, 2, 3}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    sim::Scenario sc;
    std::string why;
    ASSERT_TRUE(sim::buildScenario("navigation", seed, 0.05, 0.0, &sc, &why)) << why;
    ASSERT_TRUE(sc.info.has_goal);
    ASSERT_GE(sc.path.size(), 3u);
    const Eigen::Vector2d s(sc.path.front().x, sc.path.front().y);
    const Eigen::Vector2d g(sc.info.goal_x, sc.info.goal_y);
    // 80 m ahead: along the start heading (towards the second waypoint)
    EXPECT_NEAR((g - s).norm(), 80.0, 1e-9);
    const Eigen::Vector2d heading(sc.path[1].x - s.x(), sc.path[1].y - s.y());
    EXPECT_GT(heading.normalized().dot((g - s).normalized()), 0.99);
    EXPECT_EQ(sc.info.platform, "powerbot");

    TruthCostConfig tc;
    tc.resolution = 0.2;
    CostGrid grid;
    ASSERT_TRUE(truthCostGrid(sc.world, tc, &grid, &why)) << why;
    CostModelConfig cm;
    cm.vegetation_weight = 100.0;  // grass-free if at all possible
    const CostField field(grid, cm);
    // the straight line: obstacle-free, over the lawn for most of its length
    const PathCost line = field.segmentCost(s, g);
    EXPECT_TRUE(line.valid);
    EXPECT_GT(line.vegetation_m, 40.0);
    // the street around: grass-free, within 1.2x of the straight line
    GridPlannerConfig gc;
    gc.connectivity = 16;
    const GridPlanResult r = GridPlanner(gc).plan(field, s, g);
    ASSERT_TRUE(r.found) << r.message;
    std::vector<Eigen::Vector2d> p = r.path;
    simplifyPath(field, SimplifyConfig(), &p);
    const PathCost street = field.pathCost(p);
    EXPECT_LT(street.vegetation_m, 0.05);
    EXPECT_GT(street.length_m, 1.05 * 80.0);  // a real detour, not a straight street
    EXPECT_LT(street.length_m, 1.2 * 80.0);
    // the scripted drive stays on the street and is not much longer
    int on_grass = 0;
    for (size_t i = 1; i < sc.path.size(); ++i)
      for (double t = 0; t < 1.0; t += 0.05) {
        const double x = sc.path[i - 1].x + t * (sc.path[i].x - sc.path[i - 1].x);
        const double y = sc.path[i - 1].y + t * (sc.path[i].y - sc.path[i - 1].y);
        if (isVegetation(sc.world.materialAt(x, y))) ++on_grass;
      }
    EXPECT_EQ(on_grass, 0);
    EXPECT_LT(sc.info.path_length, 1.3 * 80.0);
    // the layout varies with the seed
    EXPECT_NE(street.length_m, previous_length);
    previous_length = street.length_m;
  }
}
