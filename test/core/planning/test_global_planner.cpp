// GlobalPlanner (OMPL): the objective prefers a longer street path to a shorter grass path
// (and w = 0 takes the grass), paths avoid lethal cells, the grid fallback, unreachable goals,
// repeatable seeded plans, and the OMPL objective equals the CostField integral.
#include <gtest/gtest.h>

#include <cmath>

#include "planning_test_worlds.hpp"
#include "vegetation_nav/core/planning/global_planner.hpp"
#include "vegetation_nav/core/planning/ompl_problem.hpp"

using namespace vegetation_nav::planning;
using Vec2 = Eigen::Vector2d;

namespace {
GlobalPlannerConfig baseConfig(const std::string& planner) {
  GlobalPlannerConfig c;
  c.planner = planner;
  c.cost.robot_radius_m = 0.3;
  c.cost.vegetation_weight = 10.0;
  c.time_budget_s = 0.5;
  c.grid_fallback = false;  // test OMPL itself
  c.seed = 7;
  return c;
}

// Every vertex valid and every segment valid over the planner's own field.
void expectValidPath(const GlobalPlanner& p, const PlanResult& r) {
  ASSERT_FALSE(r.path.empty());
  const CostField& f = *p.field();
  for (size_t i = 0; i < r.path.size(); ++i) {
    EXPECT_TRUE(f.valid(r.path[i].x, r.path[i].y)) << "vertex " << i;
    if (i > 0) {
      EXPECT_TRUE(f.segmentValid(Vec2(r.path[i - 1].x, r.path[i - 1].y),
                                 Vec2(r.path[i].x, r.path[i].y)))
          << "segment " << i;
    }
  }
}
}  // namespace

class EveryPlanner : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryPlanner, PrefersTheLongerStreetOverTheShorterGrassPath) {
  const CostGrid g = test::streetAroundLawn();
  GlobalPlanner p(baseConfig(GetParam()));
  std::string why;
  ASSERT_TRUE(p.setGrid(g, &why)) << why;
  const PlanResult r = p.plan({2, 2, 0}, {28, 2, 0});
  ASSERT_EQ(r.status, PlanStatus::Solved) << statusName(r.status) << ": " << r.message;
  EXPECT_EQ(r.source, PathSource::Ompl);
  expectValidPath(p, r);
  EXPECT_LT(r.cost.vegetation_m, 0.5) << "drove " << r.cost.vegetation_m << " m on grass";
  EXPECT_GT(r.cost.length_m, 40.0);
  EXPECT_LE(r.cost.cost, r.raw_cost + 1e-9);  // simplification never makes it worse
  EXPECT_NEAR(r.path.back().x, 28.0, 1e-9);
  EXPECT_NEAR(r.path.back().y, 2.0, 1e-9);
  EXPECT_TRUE(std::isfinite(r.first_solution_s));
  // the grid optimum (same objective) bounds how good OMPL can be
  const GridPlanResult gr = GridPlanner().plan(*p.field(), Vec2(2, 2), Vec2(28, 2));
  ASSERT_TRUE(gr.found);
  std::vector<Vec2> smooth = gr.path;
  simplifyPath(*p.field(), SimplifyConfig(), &smooth);
  EXPECT_LT(r.cost.cost, 1.25 * p.field()->pathCost(smooth).cost);

  // w = 0: vegetation is free, the short path over the lawn wins
  GlobalPlannerConfig c0 = baseConfig(GetParam());
  c0.cost.vegetation_weight = 0.0;
  GlobalPlanner p0(c0);
  ASSERT_TRUE(p0.setGrid(g, &why));
  const PlanResult r0 = p0.plan({2, 2, 0}, {28, 2, 0});
  ASSERT_EQ(r0.status, PlanStatus::Solved) << r0.message;
  EXPECT_LT(r0.cost.length_m, 28.0);
  EXPECT_GT(r0.cost.vegetation_m, 15.0);
}

INSTANTIATE_TEST_SUITE_P(Planners, EveryPlanner,
                         ::testing::Values("rrtstar", "informed_rrtstar", "bitstar", "prmstar"));

TEST(GlobalPlanner, PathsGoAroundLethalCells) {
  const CostGrid g = test::wallWithGap(1.5);
  GlobalPlannerConfig c = baseConfig("bitstar");
  c.cost.robot_radius_m = 0.4;
  GlobalPlanner p(c);
  ASSERT_TRUE(p.setGrid(g, nullptr));
  const PlanResult r = p.plan({2, 8, 0}, {18, 8, 0});
  ASSERT_EQ(r.status, PlanStatus::Solved) << r.message;
  expectValidPath(p, r);
  // it passes through the gap (y in [4, 5.5) at x = 10)
  bool through_gap = false;
  for (size_t i = 1; i < r.path.size(); ++i) {
    const auto& a = r.path[i - 1];
    const auto& b = r.path[i];
    if ((a.x - 10.2) * (b.x - 10.2) <= 0 && b.x != a.x) {
      const double y = a.y + (b.y - a.y) * (10.2 - a.x) / (b.x - a.x);
      through_gap = y > 4.0 && y < 5.5;
    }
  }
  EXPECT_TRUE(through_gap);
}

TEST(GlobalPlanner, GridFallbackWhenOmplHasNoTime) {
  const CostGrid g = test::streetAroundLawn();
  GlobalPlannerConfig c = baseConfig("rrtstar");
  c.time_budget_s = 0.0;
  c.grid_fallback = true;
  GlobalPlanner p(c);
  ASSERT_TRUE(p.setGrid(g, nullptr));
  const PlanResult r = p.plan({2, 2, 0}, {28, 2, 0});
  ASSERT_EQ(r.status, PlanStatus::Solved) << r.message;
  EXPECT_EQ(r.source, PathSource::Grid);
  EXPECT_NE(r.message.find("grid fallback"), std::string::npos) << r.message;
  expectValidPath(p, r);
  EXPECT_LT(r.cost.vegetation_m, 0.5);
  EXPECT_EQ(p.stats().solved_grid, 1u);
  // the same without the fallback: a clear timeout and no path
  c.grid_fallback = false;
  GlobalPlanner q(c);
  ASSERT_TRUE(q.setGrid(g, nullptr));
  const PlanResult t = q.plan({2, 2, 0}, {28, 2, 0});
  EXPECT_EQ(t.status, PlanStatus::TimedOut) << t.message;
  EXPECT_TRUE(t.path.empty());
  EXPECT_EQ(q.stats().timed_out, 1u);
}

TEST(GlobalPlanner, GridFallbackThroughANarrowPassage) {
  // a gap of 0.9 m for a robot of radius 0.4: 1 free cell column; a few RRT* iterations
  // never thread it, the grid planner does
  const CostGrid g = test::wallWithGap(0.9);
  GlobalPlannerConfig c = baseConfig("rrtstar");
  c.cost.robot_radius_m = 0.4;
  c.max_iterations = 200;
  c.time_budget_s = 5.0;
  c.grid_fallback = false;
  {
    GlobalPlanner p(c);
    ASSERT_TRUE(p.setGrid(g, nullptr));
    const PlanResult r = p.plan({2, 8, 0}, {18, 8, 0});
    ASSERT_NE(r.status, PlanStatus::Solved) << "OMPL threaded the gap: make it harder";
    EXPECT_TRUE(r.status == PlanStatus::Approximate || r.status == PlanStatus::TimedOut);
  }
  c.grid_fallback = true;
  GlobalPlanner p(c);
  ASSERT_TRUE(p.setGrid(g, nullptr));
  const PlanResult r = p.plan({2, 8, 0}, {18, 8, 0});
  ASSERT_EQ(r.status, PlanStatus::Solved) << r.message;
  EXPECT_EQ(r.source, PathSource::Grid);
  expectValidPath(p, r);
}

TEST(GlobalPlanner, UnreachableGoalsHaveAClearStatusAndNoPath) {
  CostGrid g(0, 0, 0.1, 200, 100, 0.0f);
  // a closed ring of walls around (15, 5)
  test::fill(&g, 13.0, 3.0, 17.0, 3.2, CostGrid::kLethal);
  test::fill(&g, 13.0, 6.8, 17.0, 7.0, CostGrid::kLethal);
  test::fill(&g, 13.0, 3.0, 13.2, 7.0, CostGrid::kLethal);
  test::fill(&g, 16.8, 3.0, 17.0, 7.0, CostGrid::kLethal);
  // a block
  test::fill(&g, 5.0, 5.0, 7.0, 7.0, CostGrid::kLethal);
  GlobalPlannerConfig c = baseConfig("bitstar");
  c.grid_fallback = true;
  c.time_budget_s = 5.0;  // none of these may reach OMPL
  c.stop_at_first_solution = true;
  GlobalPlanner p(c);
  ASSERT_TRUE(p.setGrid(g, nullptr));
  struct Case {
    Pose2 start, goal;
    PlanStatus status;
    const char* words;
  };
  const Case cases[] = {
      {{1, 1, 0}, {15, 5, 0}, PlanStatus::UnreachableGoal, "not connected"},
      {{1, 1, 0}, {6, 6, 0}, PlanStatus::GoalInvalid, "inside an obstacle"},
      {{1, 1, 0}, {7.2, 6, 0}, PlanStatus::GoalInvalid, "robot_radius_m"},
      {{1, 1, 0}, {25, 5, 0}, PlanStatus::GoalOffMap, "off the map"},
      {{1, 1, 0}, {5, -0.5, 0}, PlanStatus::GoalOffMap, "off the map"},
      {{6, 6, 0}, {1, 1, 0}, PlanStatus::StartInvalid, "inside an obstacle"},
      {{-1, 1, 0}, {1, 1, 0}, PlanStatus::StartInvalid, "off the map"},
      {{1, 1, 0}, {NAN, 1, 0}, PlanStatus::NoGrid, "not finite"},
  };
  for (const Case& k : cases) {
    const PlanResult r = p.plan(k.start, k.goal);
    EXPECT_EQ(r.status, k.status) << statusName(r.status) << ": " << r.message;
    EXPECT_TRUE(r.path.empty());
    EXPECT_EQ(r.source, PathSource::None);
    EXPECT_NE(r.message.find(k.words), std::string::npos) << r.message;
    EXPECT_EQ(r.ompl_time_s, 0.0) << "OMPL ran for an impossible request";
  }
  EXPECT_EQ(p.stats().unreachable, 1u);
  EXPECT_EQ(p.stats().goal_invalid, 2u);
  EXPECT_EQ(p.stats().goal_off_map, 2u);
  EXPECT_EQ(p.stats().start_invalid, 2u);
  // a reachable goal in the same grid still plans
  EXPECT_TRUE(p.plan({1, 1, 0}, {19, 9, 0}).ok());
  // and without a grid
  GlobalPlanner empty(c);
  EXPECT_EQ(empty.plan({1, 1, 0}, {2, 2, 0}).status, PlanStatus::NoGrid);
}

TEST(GlobalPlanner, SeededPlansRepeat) {
  const CostGrid g = test::streetAroundLawn();
  GlobalPlannerConfig c = baseConfig("rrtstar");
  c.max_iterations = 1500;
  c.time_budget_s = 30.0;
  std::vector<Pose2> first;
  for (int run = 0; run < 2; ++run) {
    GlobalPlanner p(c);
    ASSERT_TRUE(p.setGrid(g, nullptr));
    const PlanResult r = p.plan({2, 2, 0}, {28, 2, 0});
    ASSERT_TRUE(r.ok()) << r.message;
    if (run == 0) {
      first = r.path;
      continue;
    }
    ASSERT_EQ(r.path.size(), first.size());
    for (size_t i = 0; i < first.size(); ++i) {
      EXPECT_EQ(r.path[i].x, first[i].x);
      EXPECT_EQ(r.path[i].y, first[i].y);
    }
  }
  // another seed gives another tree (and almost surely other vertices)
  c.seed = 8;
  GlobalPlanner p(c);
  ASSERT_TRUE(p.setGrid(g, nullptr));
  const PlanResult r = p.plan({2, 2, 0}, {28, 2, 0});
  ASSERT_TRUE(r.ok());
  bool differs = r.path.size() != first.size();
  for (size_t i = 0; !differs && i < first.size(); ++i)
    differs = r.path[i].x != first[i].x || r.path[i].y != first[i].y;
  EXPECT_TRUE(differs);
}

TEST(GlobalPlanner, OmplObjectiveIsTheFieldIntegral) {
  const CostGrid g = test::streetAroundLawn();
  GlobalPlannerConfig c = baseConfig("rrtstar");
  const CostField f(g, c.cost);
  OmplProblem prob(f, c, {2, 2, 0}, {28, 2, 0});
  auto si = prob.setup().getSpaceInformation();
  const auto obj = prob.setup().getOptimizationObjective();
  ompl::base::ScopedState<> a(si->getStateSpace()), b(si->getStateSpace());
  a[0] = 2.0;
  a[1] = 2.0;
  b[0] = 28.0;
  b[1] = 2.0;
  EXPECT_NEAR(obj->motionCost(a.get(), b.get()).value(),
              f.segmentJ(Vec2(2, 2), Vec2(28, 2)), 1e-9);
  EXPECT_NEAR(obj->motionCostHeuristic(a.get(), b.get()).value(), 26.0, 1e-9);
  EXPECT_LE(obj->motionCostHeuristic(a.get(), b.get()).value(),
            obj->motionCost(a.get(), b.get()).value());
}

TEST(GlobalPlanner, DubinsOptionPlansForwardCurves) {
  const CostGrid g = test::streetAroundLawn();
  GlobalPlannerConfig c = baseConfig("bitstar");  // RRT* and PRM* need symmetric motions
  c.state_space = "dubins";
  c.turning_radius_m = 1.5;
  c.time_budget_s = 1.0;
  c.goal_tolerance_m = 0.5;
  c.grid_fallback = true;
  GlobalPlanner p(c);
  ASSERT_TRUE(p.setGrid(g, nullptr));
  const PlanResult r = p.plan({2, 2, M_PI / 2}, {28, 2, -M_PI / 2});
  ASSERT_TRUE(r.ok()) << r.message;
  if (r.source != PathSource::Ompl) GTEST_SKIP() << "OMPL (dubins) found no path in 1 s";
  expectValidPath(p, r);
  EXPECT_LT(r.cost.vegetation_m, 1.0);
  // dense poses: consecutive headings change by no more than the radius allows
  for (size_t i = 1; i < r.path.size(); ++i) {
    const double ds = std::hypot(r.path[i].x - r.path[i - 1].x, r.path[i].y - r.path[i - 1].y);
    double dyaw = std::remainder(r.path[i].yaw - r.path[i - 1].yaw, 2 * M_PI);
    EXPECT_LE(std::abs(dyaw), ds / c.turning_radius_m + 1e-3) << i;
  }
}

TEST(GlobalPlannerConfig, RejectsBadParameters) {
  std::string why;
  GlobalPlannerConfig c;
  EXPECT_TRUE(c.validate(&why)) << why;
  c.planner = "rrt";
  EXPECT_FALSE(c.validate(&why));
  EXPECT_NE(why.find("unknown planner"), std::string::npos);
  c = GlobalPlannerConfig();
  c.cost.vegetation_weight = -1;
  EXPECT_FALSE(c.validate(&why));
  c = GlobalPlannerConfig();
  c.time_budget_s = NAN;
  EXPECT_FALSE(c.validate(&why));
  c = GlobalPlannerConfig();
  c.state_space = "dubins";
  c.planner = "rrtstar";
  EXPECT_FALSE(c.validate(&why));
  EXPECT_NE(why.find("symmetric"), std::string::npos) << why;
  c.planner = "bitstar";
  EXPECT_TRUE(c.validate(&why)) << why;
  c = GlobalPlannerConfig();
  c.state_space = "se3";
  EXPECT_FALSE(c.validate(&why));
  EXPECT_THROW(GlobalPlanner{c}, std::invalid_argument);
  GlobalPlanner p{GlobalPlannerConfig()};
  CostGrid bad(0, 0, 0.1, 10, 10, 0.0f);
  bad.cost.resize(5);
  EXPECT_FALSE(p.setGrid(bad, &why));
  EXPECT_EQ(p.stats().grids_rejected, 1u);
}

TEST(GlobalPlanner, UnknownCellsCostUnknownCost) {
  // a 10 m x 6 m unknown block between start and goal on a known street field
  CostGrid g(0, 0, 0.2, 100, 50, 0.0f);
  test::fill(&g, 5.0, 2.0, 15.0, 8.0, CostGrid::kUnknown);
  for (double u : {0.05, 5.0}) {
    GlobalPlannerConfig c = baseConfig("bitstar");
    c.cost.unknown_cost = u;
    GlobalPlanner p(c);
    ASSERT_TRUE(p.setGrid(g, nullptr));
    const PlanResult r = p.plan({1, 5, 0}, {19, 5, 0});
    ASSERT_TRUE(r.ok()) << r.message;
    if (u < 1) {
      // optimistic: straight through (J 18.5) beats the detour around the block (J 20)
      EXPECT_NEAR(r.cost.unknown_m, 10.0, 0.3);
      EXPECT_LT(r.cost.length_m, 18.5);
    } else {
      EXPECT_LT(r.cost.unknown_m, 0.3);  // around the block
      EXPECT_GT(r.cost.length_m, 19.0);
    }
    EXPECT_NEAR(r.cost.cost, r.cost.length_m + u * r.cost.unknown_m, 1e-6);
  }
}
