// Replanner: the GlobalPlanner nodelet's policy without ROS. A new goal plans at once; a map
// update that blocks the path or makes it much more expensive replans at once; a periodic
// replan keeps the path unless a clearly cheaper one exists; failures publish an empty path
// with the planner's status; a goal waiting for a map is planned on the first map.
#include <gtest/gtest.h>

#include <memory>

#include "planning_test_worlds.hpp"
#include "vegetation_nav/core/planning/replanner.hpp"

using namespace vegetation_nav::planning;
using vegetation_nav::planning::test::fill;
using vegetation_nav::planning::test::streetAroundLawn;

namespace {

ReplannerConfig config() {
  ReplannerConfig c;
  c.planner.time_budget_s = 0.2;
  c.planner.seed = 7;
  c.planner.max_iterations = 3000;
  c.replan_period_s = 2.0;
  return c;
}

std::shared_ptr<const CostField> field(const CostGrid& g, const ReplannerConfig& c) {
  return std::make_shared<const CostField>(g, c.planner.cost);
}

double vegetationMetres(const CostGrid& g, const ReplannerConfig& c, const std::vector<Pose2>& p) {
  std::vector<Eigen::Vector2d> q;
  for (const Pose2& x : p) q.emplace_back(x.x, x.y);
  return CostField(g, c.planner.cost).pathCost(q).vegetation_m;
}

}  // namespace

TEST(Replanner, NewGoalPlansAtOnceAndTheStreetIsChosen) {
  const ReplannerConfig c = config();
  Replanner rp(c);
  EXPECT_EQ(rp.due(0.0), ReplanReason::None);  // no goal
  const CostGrid g = streetAroundLawn();
  rp.setField(field(g, c), nullptr);
  rp.setGoal({28, 2, 0});
  EXPECT_EQ(rp.due(0.0), ReplanReason::NewGoal);
  const ReplanOutcome o = rp.plan({2, 2, 0}, 0.0);
  EXPECT_EQ(o.reason, ReplanReason::NewGoal);
  ASSERT_TRUE(o.ok()) << o.status << ": " << o.message;
  EXPECT_TRUE(o.publish);
  EXPECT_TRUE(o.path_changed);
  ASSERT_GE(o.path.size(), 2u);
  EXPECT_LT(vegetationMetres(g, c, o.path), 0.5);
  EXPECT_EQ(rp.due(1.0), ReplanReason::None);
  EXPECT_EQ(rp.due(2.0), ReplanReason::Periodic);
}

TEST(Replanner, MapUpdatesThatBlockOrWorsenThePathReplanAtOnce) {
  const ReplannerConfig c = config();
  Replanner rp(c);
  // an unknown world: the straight line is the plan
  CostGrid unknown(0.0, 0.0, 0.2, 150, 100, CostGrid::kUnknown);
  rp.setField(field(unknown, c), nullptr);
  rp.setGoal({28, 2, 0});
  ASSERT_TRUE(rp.plan({2, 2, 0}, 0.0).ok());
  // the same map again: nothing to do
  EXPECT_EQ(rp.setField(field(unknown, c), nullptr), ReplanReason::None);
  // the lawn becomes known: the straight remainder now costs ~10x more
  const Pose2 robot{3, 2, 0};
  EXPECT_EQ(rp.setField(field(streetAroundLawn(), c), &robot), ReplanReason::PathWorse);
  EXPECT_EQ(rp.due(0.5), ReplanReason::PathWorse);
  ReplanOutcome o = rp.plan(robot, 0.5);
  ASSERT_TRUE(o.ok()) << o.message;
  EXPECT_TRUE(o.path_changed);
  EXPECT_LT(vegetationMetres(streetAroundLawn(), c, o.path), 0.5);
  // a wall across the street ahead: the path is blocked -> replanned through the lawn's edge
  CostGrid walled = streetAroundLawn();
  fill(&walled, 14, 14, 15, 18, CostGrid::kLethal);
  EXPECT_EQ(rp.setField(field(walled, c), &robot), ReplanReason::PathBlocked);
  o = rp.plan(robot, 0.6);
  ASSERT_TRUE(o.ok()) << o.message;
  std::vector<Eigen::Vector2d> q;
  for (const Pose2& x : o.path) q.emplace_back(x.x, x.y);
  EXPECT_TRUE(CostField(walled, c.planner.cost).pathCost(q).valid);
  const ReplannerStats& s = rp.stats();
  EXPECT_EQ(s.replans_goal, 1u);
  EXPECT_EQ(s.replans_worse, 1u);
  EXPECT_EQ(s.replans_blocked, 1u);
}

TEST(Replanner, PeriodicReplansKeepThePathUnlessClearlyCheaper) {
  ReplannerConfig c = config();
  Replanner rp(c);
  const CostGrid g = streetAroundLawn();
  rp.setField(field(g, c), nullptr);
  rp.setGoal({28, 2, 0});
  const ReplanOutcome first = rp.plan({2, 2, 0}, 0.0);
  ASSERT_TRUE(first.ok());
  // same map: an equally good path is not swapped in, the current one is published again
  ReplanOutcome o = rp.plan({2, 2, 0}, 2.0);
  EXPECT_EQ(o.reason, ReplanReason::Periodic);
  ASSERT_TRUE(o.ok());
  EXPECT_TRUE(o.publish);
  EXPECT_FALSE(o.path_changed);
  ASSERT_EQ(o.path.size(), first.path.size());
  EXPECT_EQ(o.path.back().x, first.path.back().x);
  EXPECT_EQ(rp.stats().paths_kept, 1u);
  // the lawn turns out to be street: a much cheaper path replaces it
  CostGrid open = g;
  fill(&open, 0, 0, 30, 20, 0.0f);
  rp.setField(field(open, c), nullptr);
  o = rp.plan({2, 2, 0}, 4.0);
  ASSERT_TRUE(o.ok());
  EXPECT_TRUE(o.path_changed);
  EXPECT_EQ(rp.stats().paths_replaced, 1u);
}

TEST(Replanner, FailuresPublishAnEmptyPathWithTheirStatus) {
  const ReplannerConfig c = config();
  Replanner rp(c);
  // no map yet: no_map, then planned on the first map
  rp.setGoal({28, 2, 0});
  ReplanOutcome o = rp.plan({2, 2, 0}, 0.0);
  EXPECT_EQ(o.status, "no_map");
  EXPECT_TRUE(o.publish);
  EXPECT_TRUE(o.path.empty());
  EXPECT_EQ(rp.due(5.0), ReplanReason::None);  // waits for the map, not the clock
  CostGrid g = streetAroundLawn();
  // an enclosure in the lawn
  fill(&g, 10, 4, 16, 4.6, CostGrid::kLethal);
  fill(&g, 10, 9.4, 16, 10, CostGrid::kLethal);
  fill(&g, 10, 4, 10.6, 10, CostGrid::kLethal);
  fill(&g, 15.4, 4, 16, 10, CostGrid::kLethal);
  EXPECT_EQ(rp.setField(field(g, c), nullptr), ReplanReason::FirstMap);
  o = rp.plan({2, 2, 0}, 0.1);
  ASSERT_TRUE(o.ok()) << o.message;
  // a goal inside the enclosure: unreachable, an empty path replaces the old one
  rp.setGoal({13, 7, 0});
  o = rp.plan({2, 2, 0}, 0.2);
  EXPECT_EQ(o.status, "unreachable_goal");
  EXPECT_TRUE(o.publish);
  EXPECT_TRUE(o.path.empty());
  EXPECT_TRUE(rp.path().empty());
  EXPECT_FALSE(o.message.empty());
  EXPECT_EQ(rp.due(2.2), ReplanReason::Periodic);  // retried
  rp.setGoal({50, 2, 0});
  EXPECT_EQ(rp.plan({2, 2, 0}, 0.3).status, "goal_off_map");
  rp.setGoal({10.3, 7, 0});
  EXPECT_EQ(rp.plan({2, 2, 0}, 0.4).status, "goal_invalid");
  EXPECT_EQ(rp.stats().failures, 4u);
}

TEST(Replanner, GoalReachedStopsPlanning) {
  const ReplannerConfig c = config();
  Replanner rp(c);
  rp.setField(field(streetAroundLawn(), c), nullptr);
  rp.setGoal({28, 2, 0});
  const ReplanOutcome o = rp.plan({27.9, 2.1, 0}, 0.0);
  EXPECT_EQ(o.status, "goal_reached");
  EXPECT_FALSE(o.publish);
  EXPECT_FALSE(rp.hasGoal());
  EXPECT_EQ(rp.due(10.0), ReplanReason::None);
  EXPECT_EQ(rp.stats().goals_reached, 1u);
}

TEST(Replanner, RemainderStartsAtTheClosestPoint) {
  const std::vector<Pose2> p = {{0, 0, 0}, {10, 0, 0}, {10, 10, 0}};
  const auto r = pathRemainder(p, 10.5, 4.0);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_NEAR(r[0].x(), 10.0, 1e-12);
  EXPECT_NEAR(r[0].y(), 4.0, 1e-12);
  EXPECT_NEAR(r[1].y(), 10.0, 1e-12);
  EXPECT_EQ(pathRemainder({}, 0, 0).size(), 0u);
  EXPECT_EQ(pathRemainder(p, -5, -5).size(), 3u);
}

TEST(ReplannerConfig, RejectsBadValues) {
  std::string why;
  ReplannerConfig c;
  EXPECT_TRUE(c.validate(&why)) << why;
  c.cost_increase_factor = 0.5;
  EXPECT_FALSE(c.validate(&why));
  c = ReplannerConfig();
  c.min_improvement = 1.0;
  EXPECT_FALSE(c.validate(&why));
  c = ReplannerConfig();
  c.planner.planner = "nope";
  EXPECT_FALSE(c.validate(&why));
  EXPECT_THROW(Replanner{c}, std::invalid_argument);
}
