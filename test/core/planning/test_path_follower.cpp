// PathFollower (pure pursuit): follows straight and cornered paths to the goal, turns on the
// spot when facing away, stops for lethal cells ahead, refuses bad input; and closes the loop
// with the live simulator on the navigation world's street.
#include <gtest/gtest.h>

#include <cmath>

#include "planning_test_worlds.hpp"
#include "vegetation_nav/core/planning/path_follower.hpp"
#include "vegetation_nav/core/sim/live_simulator.hpp"

using namespace vegetation_nav;
using namespace vegetation_nav::planning;

namespace {
// A unicycle with the commanded speeds applied exactly (the follower limits accelerations).
struct Unicycle {
  Pose2 p;
  void step(const FollowCommand& c, double dt) {
    p.yaw += c.w * dt;
    p.x += c.v * std::cos(p.yaw) * dt;
    p.y += c.v * std::sin(p.yaw) * dt;
  }
};

struct FollowRun {
  bool reached = false;
  double max_cross_track = 0.0;
  double time = 0.0;
  double max_v = 0.0, max_w = 0.0;
};

FollowRun follow(PathFollower& f, Unicycle& u, double t_max, const CostField* field = nullptr) {
  FollowRun r;
  const double dt = 0.05;
  for (double t = 0; t < t_max; t += dt) {
    const FollowCommand c = f.compute(u.p, dt, field);
    if (c.state == FollowState::GoalReached) {
      r.reached = true;
      r.time = t;
      break;
    }
    r.max_cross_track = std::max(r.max_cross_track, c.cross_track_m);
    r.max_v = std::max(r.max_v, std::abs(c.v));
    r.max_w = std::max(r.max_w, std::abs(c.w));
    u.step(c, dt);
  }
  return r;
}

std::vector<Pose2> polyline(const std::vector<std::pair<double, double>>& xy) {
  std::vector<Pose2> p;
  for (const auto& q : xy) p.push_back({q.first, q.second, 0.0});
  return p;
}
}  // namespace

TEST(PathFollower, FollowsAStraightPathToTheGoal) {
  PathFollowerConfig c;
  PathFollower f(c);
  ASSERT_TRUE(f.setPath(polyline({{0, 0}, {10, 0}})));
  Unicycle u;
  u.p = {0.0, 0.4, 0.2};  // offset and slightly turned
  const FollowRun r = follow(f, u, 60);
  ASSERT_TRUE(r.reached);
  EXPECT_NEAR(u.p.x, 10.0, c.goal_tolerance_m);
  EXPECT_NEAR(u.p.y, 0.0, 0.1);
  EXPECT_LE(r.max_v, c.max_speed + 1e-9);
  EXPECT_LE(r.max_w, c.max_yaw_rate + 1e-9);
  EXPECT_LT(r.time, 10.0 / c.max_speed + 5.0);
  EXPECT_EQ(f.stats().goals_reached, 1u);
  // stays stopped at the goal
  const FollowCommand again = f.compute(u.p, 0.05);
  EXPECT_EQ(again.state, FollowState::GoalReached);
  EXPECT_EQ(again.v, 0.0);
}

TEST(PathFollower, CornersStayCloseToThePath) {
  PathFollowerConfig c;
  c.lookahead_m = 1.0;
  PathFollower f(c);
  // the street around the lawn of the planner tests: up, across, down
  ASSERT_TRUE(f.setPath(polyline({{2, 2}, {2, 16}, {28, 16}, {28, 2}})));
  Unicycle u;
  u.p = {2.0, 2.0, M_PI / 2};
  const FollowRun r = follow(f, u, 200);
  ASSERT_TRUE(r.reached);
  EXPECT_NEAR(u.p.x, 28.0, 0.35);
  EXPECT_NEAR(u.p.y, 2.0, 0.35);
  EXPECT_LT(r.max_cross_track, 0.6);  // the corner cut of a 1 m lookahead
}

TEST(PathFollower, TurnsOnTheSpotWhenFacingAway) {
  PathFollower f{PathFollowerConfig()};
  ASSERT_TRUE(f.setPath(polyline({{0, 0}, {5, 0}})));
  const FollowCommand c = f.compute({0, 0, M_PI}, 0.05);
  EXPECT_EQ(c.state, FollowState::Following);
  EXPECT_EQ(c.v, 0.0);
  EXPECT_GT(std::abs(c.w), 0.5);
}

TEST(PathFollower, StopsForLethalCellsAhead) {
  CostGrid g(0, 0, 0.1, 200, 50, 0.0f);
  test::fill(&g, 3.0, 2.4, 3.2, 2.6, CostGrid::kLethal);  // on the path at x = 3
  CostModelConfig cm;
  cm.robot_radius_m = 0.0;
  const CostField field(g, cm);
  PathFollowerConfig c;
  c.stop_distance_m = 2.0;
  PathFollower f(c);
  ASSERT_TRUE(f.setPath(polyline({{0.5, 2.5}, {19, 2.5}})));
  // 2.5 m before the obstacle: beyond stop_distance -> drives
  FollowCommand k = f.compute({0.5, 2.5, 0}, 0.05, &field);
  EXPECT_EQ(k.state, FollowState::Following);
  EXPECT_GT(k.v, 0.0);
  // 1.5 m before: stops
  k = f.compute({1.5, 2.5, 0}, 0.05, &field);
  EXPECT_EQ(k.state, FollowState::BlockedAhead);
  EXPECT_EQ(k.v, 0.0);
  EXPECT_EQ(k.w, 0.0);
  EXPECT_EQ(f.stats().blocked, 1u);
  // the obstacle beside the corridor (0.6 m off the path) does not stop it
  CostGrid g2(0, 0, 0.1, 200, 50, 0.0f);
  test::fill(&g2, 3.0, 3.1, 3.2, 3.3, CostGrid::kLethal);
  const CostField field2(g2, cm);
  PathFollower f2(c);
  ASSERT_TRUE(f2.setPath(polyline({{0.5, 2.5}, {19, 2.5}})));
  EXPECT_EQ(f2.compute({1.5, 2.5, 0}, 0.05, &field2).state, FollowState::Following);
  // without a map there is nothing to check
  EXPECT_EQ(f.compute({1.5, 2.5, 0}, 0.05, nullptr).state, FollowState::Following);
}

TEST(PathFollower, BadInputStops) {
  PathFollower f{PathFollowerConfig()};
  EXPECT_EQ(f.compute({0, 0, 0}, 0.05).state, FollowState::Idle);
  EXPECT_FALSE(f.setPath(polyline({{0, 0}, {NAN, 1}})));
  EXPECT_FALSE(f.hasPath());
  EXPECT_EQ(f.stats().bad_paths, 1u);
  ASSERT_TRUE(f.setPath(polyline({{0, 0}, {5, 0}})));
  const FollowCommand c = f.compute({NAN, 0, 0}, 0.05);
  EXPECT_EQ(c.state, FollowState::BadInput);
  EXPECT_EQ(c.v, 0.0);
  EXPECT_EQ(f.compute({0, 0, 0}, -1.0).state, FollowState::BadInput);
  PathFollowerConfig bad;
  bad.lookahead_m = 0;
  EXPECT_THROW(PathFollower{bad}, std::invalid_argument);
}

TEST(PathFollower, ClosedLoopWithTheLiveSimulatorStaysOnTheStreet) {
  struct NoSink : sim::SimSink {} sink;
  sim::SimConfig cfg;
  cfg.scenario = "navigation";
  cfg.seed = 4;
  cfg.laser = false;
  sim::LiveSimulator live(cfg, sink);
  std::string err;
  ASSERT_TRUE(live.init(&err)) << err;
  // the scenario's own street corner: north on x = 0, then east on y = 26.5
  const double y0 = live.truth().y;
  PathFollowerConfig c;
  c.max_speed = 0.8;
  PathFollower f(c);
  ASSERT_TRUE(f.setPath(polyline({{0, y0}, {0, 26.5}, {15, 26.5}})));
  int on_grass = 0, samples = 0;
  bool reached = false;
  const double dt = 0.1;
  for (double t = dt; t < 120 && !reached; t += dt) {
    const sim::LiveState s = live.truth();
    const FollowCommand k = f.compute({s.x, s.y, s.yaw}, dt);
    reached = k.state == FollowState::GoalReached;
    live.setCommand(k.v, k.w);
    ASSERT_TRUE(live.runUntil(t));
    ++samples;
    if (isVegetation(live.world().materialAt(s.x, s.y))) ++on_grass;
  }
  ASSERT_TRUE(reached);
  EXPECT_NEAR(live.truth().x, 15.0, 0.4);
  EXPECT_NEAR(live.truth().y, 26.5, 0.4);
  EXPECT_EQ(on_grass, 0) << "of " << samples;
}
