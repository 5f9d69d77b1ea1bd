// The planner's cost grid and cost field: OccupancyGrid conversion, validity on lethal cells
// (with the robot radius), the exact cell integral, components, cost-aware simplification and
// the grid reference planner.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "planning_test_worlds.hpp"
#include "vegetation_nav/core/planning/cost_field.hpp"
#include "vegetation_nav/core/planning/grid_planner.hpp"

using namespace vegetation_nav::planning;
using Vec2 = Eigen::Vector2d;

TEST(CostGrid, FromOccupancyConventions) {
  const std::vector<int8_t> d = {-1, 0, 50, 99, 100, -128, 127, 0, 1, 2, 3, 4};
  CostGrid g;
  std::string why;
  ASSERT_TRUE(CostGrid::fromOccupancy(1.0, 2.0, 0.5, 4, 3, d, &g, &why)) << why;
  EXPECT_TRUE(CostGrid::isUnknown(g.at(0, 0)));
  EXPECT_FLOAT_EQ(g.at(1, 0), 0.0f);
  EXPECT_NEAR(g.at(2, 0), 50.0 / 99.0, 1e-6);
  EXPECT_FLOAT_EQ(g.at(3, 0), 1.0f);
  EXPECT_TRUE(CostGrid::isLethal(g.at(0, 1)));
  EXPECT_TRUE(CostGrid::isUnknown(g.at(1, 1)));
  EXPECT_TRUE(CostGrid::isLethal(g.at(2, 1)));
  int ix, iy;
  ASSERT_TRUE(g.cellOf(1.0 + 3 * 0.5 + 0.1, 2.0 + 2 * 0.5 + 0.1, &ix, &iy));
  EXPECT_EQ(ix, 3);
  EXPECT_EQ(iy, 2);
  EXPECT_FALSE(g.inside(0.99, 2.5));
  EXPECT_FALSE(g.inside(3.0, 2.5));  // x = origin + width * resolution is outside
  // size mismatch and a bad geometry are refused
  EXPECT_FALSE(CostGrid::fromOccupancy(0, 0, 0.5, 4, 4, d, &g, &why));
  EXPECT_NE(why.find("12 values"), std::string::npos) << why;
  EXPECT_FALSE(CostGrid::fromOccupancy(0, 0, 0.0, 4, 3, d, &g, &why));
  // the map's cost layer: P(v) = 1 is 80; above it (below lethal) saturates at 1
  ASSERT_TRUE(CostGrid::fromOccupancy(0, 0, 0.5, 4, 3, d, &g, &why, 80)) << why;
  EXPECT_NEAR(g.at(2, 0), 50.0 / 80.0, 1e-6);
  EXPECT_FLOAT_EQ(g.at(3, 0), 1.0f);  // 99
  EXPECT_TRUE(CostGrid::isLethal(g.at(0, 1)));  // 100
  EXPECT_FALSE(CostGrid::fromOccupancy(0, 0, 0.5, 4, 3, d, &g, &why, 101));
  CostGrid bad(0, 0, 0.1, 2, 2, 0.5f);
  bad.cost[3] = 1.5f;
  EXPECT_FALSE(bad.validate(&why));
}

TEST(CostField, ValidityOnLethalCellsWithRobotRadius) {
  CostGrid g(0, 0, 0.1, 100, 100, 0.0f);
  test::fill(&g, 5.0, 5.0, 5.1, 5.1, CostGrid::kLethal);  // one lethal cell, centre (5.05, 5.05)
  CostModelConfig c;
  c.robot_radius_m = 0.3;
  const CostField f(g, c);
  EXPECT_FALSE(f.valid(5.05, 5.05));
  EXPECT_TRUE(f.lethal(50, 50));
  // within 0.3 m (cell centres 3 cells away) blocked, 4 cells away free
  EXPECT_FALSE(f.valid(5.05 + 0.3, 5.05));
  EXPECT_TRUE(f.blocked(50, 50));
  EXPECT_TRUE(f.blocked(53, 50));
  EXPECT_FALSE(f.blocked(54, 50));
  EXPECT_TRUE(f.valid(5.05 + 0.4, 5.05));
  EXPECT_TRUE(f.blocked(52, 52));   // (2, 2) cells: 0.283 m
  EXPECT_FALSE(f.blocked(53, 52));  // (3, 2) cells: 0.361 m
  // off the map is invalid
  EXPECT_FALSE(f.valid(-0.01, 5.0));
  EXPECT_FALSE(f.valid(10.0, 5.0));
  EXPECT_TRUE(f.valid(9.99, 5.0));
  // segments through the blocked disk are invalid, around it valid
  EXPECT_FALSE(f.segmentValid(Vec2(1, 5.05), Vec2(9, 5.05)));
  EXPECT_TRUE(f.segmentValid(Vec2(1, 6.0), Vec2(9, 6.0)));
  EXPECT_FALSE(f.segmentValid(Vec2(1, 6.0), Vec2(11, 6.0)));  // leaves the map
  EXPECT_FALSE(std::isfinite(f.segmentJ(Vec2(1, 5.05), Vec2(9, 5.05))));
  // radius 0: only the cell itself
  CostModelConfig c0;
  c0.robot_radius_m = 0.0;
  const CostField f0(g, c0);
  EXPECT_TRUE(f0.blocked(50, 50));
  EXPECT_FALSE(f0.blocked(51, 50));
}

TEST(CostField, CornerBetweenTwoLethalCellsIsClosed) {
  CostGrid g(0, 0, 1.0, 4, 4, 0.0f);
  g.at(1, 2) = CostGrid::kLethal;
  g.at(2, 1) = CostGrid::kLethal;
  CostModelConfig c;
  c.robot_radius_m = 0.0;
  const CostField f(g, c);
  // the diagonal (1,1) -> (2,2) squeezes through the shared corner of two lethal cells
  EXPECT_FALSE(f.segmentValid(Vec2(1.5, 1.5), Vec2(2.5, 2.5)));
  EXPECT_TRUE(f.segmentValid(Vec2(0.5, 0.5), Vec2(1.5, 1.5)));
  // the cells still connect around the pair
  EXPECT_EQ(f.component(1, 1), f.component(2, 2));
  // close the ring around (3, 3): it becomes its own component
  g.at(2, 3) = CostGrid::kLethal;
  g.at(3, 2) = CostGrid::kLethal;
  const CostField f2(g, c);
  EXPECT_NE(f2.component(3, 3), f2.component(0, 0));
  EXPECT_EQ(f2.component(1, 2), -1);
}

TEST(CostField, ExactIntegralOverAThinStrip) {
  CostGrid g(0, 0, 0.1, 40, 40, 0.0f);
  test::fill(&g, 1.0, 0.0, 1.1, 4.0, 1.0f);  // a grass strip one cell wide at x in [1.0, 1.1)
  CostModelConfig c;
  c.vegetation_weight = 10.0;
  c.robot_radius_m = 0.0;
  const CostField f(g, c);
  const Vec2 a(0.55, 0.55), b(1.55, 1.05);  // slope 1/2 crosses the strip
  const PathCost pc = f.segmentCost(a, b);
  ASSERT_TRUE(pc.valid);
  const double in_strip = 0.1 * std::sqrt(1.25);
  EXPECT_NEAR(pc.length_m, (b - a).norm(), 1e-12);
  EXPECT_NEAR(pc.vegetation_m, in_strip, 1e-9);
  EXPECT_NEAR(pc.cost, (b - a).norm() + 10.0 * in_strip, 1e-9);
  EXPECT_NEAR(f.segmentJ(a, b), pc.cost, 1e-12);
  EXPECT_NEAR(f.segmentJ(b, a), pc.cost, 1e-9);  // symmetric
  // a segment that stays left of the strip has no vegetation
  EXPECT_NEAR(f.segmentCost(Vec2(0.1, 0.1), Vec2(0.95, 3.9)).vegetation_m, 0.0, 1e-12);
  // unknown cells cost unknown_cost per metre
  CostGrid u(0, 0, 0.1, 40, 40, CostGrid::kUnknown);
  CostModelConfig cu = c;
  cu.unknown_cost = 0.5;
  const CostField fu(u, cu);
  const PathCost pu = fu.segmentCost(Vec2(0.05, 0.05), Vec2(3.05, 0.05));
  EXPECT_NEAR(pu.unknown_m, 3.0, 1e-9);
  EXPECT_NEAR(pu.cost, 4.5, 1e-9);
}

TEST(CostField, VegetationInflationKeepsTheFootprintOffGrass) {
  CostGrid g(0, 0, 0.1, 40, 10, 0.0f);
  test::fill(&g, 2.0, 0.0, 4.0, 1.0, 1.0f);
  CostModelConfig c;
  c.vegetation_inflation_m = 0.3;
  const CostField f(g, c);
  EXPECT_FLOAT_EQ(f.vegetation(17, 5), 1.0f);  // 0.3 m left of the lawn
  EXPECT_FLOAT_EQ(f.vegetation(16, 5), 0.0f);
  EXPECT_FLOAT_EQ(f.rate(17, 5), 10.0f);
}

TEST(Simplify, NeverCutsAcrossGrassButCutsWhenGrassIsFree) {
  // an L-shaped street around a lawn corner
  CostGrid g(0, 0, 0.1, 200, 200, 1.0f);
  test::fill(&g, 0, 0, 20, 3, 0.0f);
  test::fill(&g, 17, 0, 20, 20, 0.0f);
  const std::vector<Vec2> along = {Vec2(1, 1.5), Vec2(18.5, 1.5), Vec2(18.5, 19)};
  for (double w : {10.0, 0.0}) {
    CostModelConfig c;
    c.vegetation_weight = w;
    c.robot_radius_m = 0.0;
    const CostField f(g, c);
    std::vector<Vec2> p = along;
    const PathCost before = f.pathCost(p);
    SimplifyConfig sc;
    simplifyPath(f, sc, &p);
    const PathCost after = f.pathCost(p);
    EXPECT_LE(after.cost, before.cost + 1e-9) << "w = " << w;
    EXPECT_EQ(p.front(), along.front());
    EXPECT_EQ(p.back(), along.back());
    if (w > 0) {
      EXPECT_LT(after.vegetation_m, 0.2) << "cut across the lawn";
      EXPECT_GT(after.length_m, 30.0);
    } else {
      EXPECT_LT(after.length_m, 26.0) << "should cut the corner when grass is free";
    }
  }
}

TEST(GridPlanner, PrefersTheStreetAndMatchesTheContinuousCost) {
  const CostGrid g = test::streetAroundLawn();
  CostModelConfig c;
  c.robot_radius_m = 0.0;
  c.vegetation_weight = 10.0;
  const CostField f(g, c);
  const GridPlanner gp;
  const GridPlanResult r = gp.plan(f, Vec2(2, 2), Vec2(28, 2));
  ASSERT_TRUE(r.found) << r.message;
  const PathCost pc = f.pathCost(r.path);
  EXPECT_NEAR(pc.cost, r.cost, 1e-9);
  EXPECT_LT(pc.vegetation_m, 0.01);
  EXPECT_GT(pc.length_m, 45.0);
  // w = 0: straight across (8-connected: exactly the straight line here)
  CostModelConfig c0 = c;
  c0.vegetation_weight = 0.0;
  const CostField f0(g, c0);
  const GridPlanResult r0 = gp.plan(f0, Vec2(2, 2), Vec2(28, 2));
  ASSERT_TRUE(r0.found);
  EXPECT_NEAR(f0.pathCost(r0.path).length_m, 26.0, 0.4);
  EXPECT_GT(f0.pathCost(r0.path).vegetation_m, 20.0);
}

TEST(GridPlanner, SixteenConnectedIsCloserToTheStraightLine) {
  CostGrid g(0, 0, 0.1, 200, 200, 0.0f);
  CostModelConfig c;
  c.robot_radius_m = 0.0;
  const CostField f(g, c);
  const Vec2 a(1.05, 1.05), b(19.05, 10.05);  // direction (2, 1): worst case for 8-connected
  GridPlannerConfig g8, g16;
  g16.connectivity = 16;
  const GridPlanResult r8 = GridPlanner(g8).plan(f, a, b);
  const GridPlanResult r16 = GridPlanner(g16).plan(f, a, b);
  ASSERT_TRUE(r8.found && r16.found);
  const double straight = (b - a).norm();
  EXPECT_GT(r8.cost, straight * 1.04);  // octile vs euclidean at (2, 1): 8 %
  EXPECT_NEAR(r16.cost, straight, 1e-6);
  // simplification recovers the straight line from the 8-connected path
  std::vector<Vec2> p = r8.path;
  simplifyPath(f, SimplifyConfig(), &p);
  EXPECT_NEAR(f.pathCost(p).cost, straight, 1e-6);
}

TEST(GridPlanner, UnreachableGoalIsReportedWithoutSearch) {
  CostGrid g(0, 0, 0.1, 100, 100, 0.0f);
  test::fill(&g, 6.0, 6.0, 9.0, 6.2, CostGrid::kLethal);
  test::fill(&g, 6.0, 8.8, 9.0, 9.0, CostGrid::kLethal);
  test::fill(&g, 6.0, 6.0, 6.2, 9.0, CostGrid::kLethal);
  test::fill(&g, 8.8, 6.0, 9.0, 9.0, CostGrid::kLethal);
  CostModelConfig c;
  c.robot_radius_m = 0.2;
  const CostField f(g, c);
  const GridPlanResult r = GridPlanner().plan(f, Vec2(1, 1), Vec2(7.5, 7.5));
  EXPECT_FALSE(r.found);
  EXPECT_EQ(r.expanded, 0u);
  EXPECT_TRUE(r.path.empty());
  EXPECT_NE(r.message.find("not connected"), std::string::npos) << r.message;
}

// A lawn seen only along its near edge: the unknown cells behind it, within reach, cost as
// much as the lawn; farther ones and the known street keep their own cost.
TEST(CostField, UnknownCellsNearVegetationInheritItsCost) {
  CostGrid g(0, 0, 0.1, 100, 40, CostGrid::kUnknown);
  test::fill(&g, 0.0, 0.0, 4.0, 4.0, 0.0f);   // known street, x < 4
  test::fill(&g, 4.0, 0.0, 5.0, 4.0, 1.0f);   // the seen strip of lawn, 4 <= x < 5
  CostModelConfig c;
  c.unknown_vegetation_reach_m = 2.0;
  const CostField f(g, c);
  int ix, iy;
  auto rateAt = [&](double x, double y) {
    EXPECT_TRUE(f.cellOf(x, y, &ix, &iy));
    return f.rate(ix, iy);
  };
  const float w = static_cast<float>(c.vegetation_weight), u = static_cast<float>(c.unknown_cost);
  EXPECT_FLOAT_EQ(rateAt(3.95, 2.0), 0.0f);  // known street beside the lawn: its own cost
  EXPECT_FLOAT_EQ(rateAt(4.5, 2.0), w);      // the lawn
  EXPECT_FLOAT_EQ(rateAt(6.85, 2.0), w);     // unknown, 1.9 m behind the strip
  EXPECT_FLOAT_EQ(rateAt(7.15, 2.0), u);     // unknown, 2.2 m behind: optimistic again
  EXPECT_FLOAT_EQ(f.vegetation(ix, iy), 0.0f);
  // off: every unknown cell costs unknown_cost
  c.unknown_vegetation_reach_m = 0.0;
  const CostField off(g, c);
  ASSERT_TRUE(off.cellOf(5.5, 2.0, &ix, &iy));
  EXPECT_FLOAT_EQ(off.rate(ix, iy), u);
  // so a path straight on behind the strip pays for 2 m more of lawn with it than without
  const PathCost with = f.pathCost({Vec2(3.5, 2.0), Vec2(9.5, 2.0)});
  const PathCost without = off.pathCost({Vec2(3.5, 2.0), Vec2(9.5, 2.0)});
  EXPECT_NEAR(with.cost - without.cost, 2.0 * (w - u), 0.15 * w);
  c.unknown_vegetation_reach_m = -1.0;
  std::string why;
  EXPECT_FALSE(c.validate(&why));
}

// The reach filter against a brute-force square max on a random grid (edges, several reaches).
TEST(CostField, UnknownVegetationReachMatchesABruteForceMax) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u01(0.f, 1.f);
  CostGrid g(0, 0, 0.1, 37, 23, 0.0f);
  for (float& c : g.cost) {
    const float r = u01(rng);
    c = r < 0.5f ? CostGrid::kUnknown : (r < 0.52f ? CostGrid::kLethal : u01(rng));
  }
  for (double reach : {0.1, 0.35, 1.0, 5.0}) {
    CostModelConfig c;
    c.robot_radius_m = 0.0;
    c.unknown_vegetation_reach_m = reach;
    const CostField f(g, c);
    const int k = static_cast<int>(std::floor(reach / 0.1 + 1e-9));
    for (int iy = 0; iy < g.height; ++iy)
      for (int ix = 0; ix < g.width; ++ix) {
        if (!CostGrid::isUnknown(g.at(ix, iy))) continue;
        float m = 0.f;
        for (int jy = std::max(0, iy - k); jy <= std::min(g.height - 1, iy + k); ++jy)
          for (int jx = std::max(0, ix - k); jx <= std::min(g.width - 1, ix + k); ++jx) {
            const float v = g.at(jx, jy);
            if (!CostGrid::isUnknown(v) && !CostGrid::isLethal(v)) m = std::max(m, v);
          }
        ASSERT_FLOAT_EQ(f.vegetation(ix, iy), m) << "reach " << reach << " cell " << ix << "," << iy;
      }
  }
}
