// GlobalPlanner::start_escape_m: a robot that ended up within robot_radius_m of an obstacle
// (one seen late, a kerb in the closed loop) is planned out of the margin instead of being
// refused for good (start_invalid), which left the closed loop standing.
#include <gtest/gtest.h>

#include <cmath>

#include "vegetation_nav/core/planning/global_planner.hpp"

using namespace vegetation_nav::planning;

namespace {
// 10 m x 10 m of street with a wall along x in [5.0, 5.2), y in [2, 8).
CostGrid wallGrid() {
  CostGrid g(0.0, 0.0, 0.1, 100, 100, 0.0f);
  for (int iy = 20; iy < 80; ++iy)
    for (int ix = 50; ix < 52; ++ix) g.at(ix, iy) = CostGrid::kLethal;
  return g;
}
GlobalPlannerConfig config(double escape) {
  GlobalPlannerConfig c;
  c.cost.robot_radius_m = 0.4;
  c.time_budget_s = 0.2;
  c.seed = 3;
  c.start_escape_m = escape;
  return c;
}
}  // namespace

TEST(StartEscape, AStartInTheMarginIsPlannedOutOfIt) {
  GlobalPlanner p(config(1.0));
  std::string why;
  ASSERT_TRUE(p.setGrid(wallGrid(), &why)) << why;
  const Pose2 start{4.8, 5.0, 0.0};  // 0.2 m from the wall: inside the 0.4 m margin
  ASSERT_FALSE(p.field()->valid(start.x, start.y));
  const PlanResult r = p.plan(start, {1.0, 5.0, 0.0});
  ASSERT_EQ(r.status, PlanStatus::Solved) << r.message;
  ASSERT_GE(r.path.size(), 2u);
  EXPECT_DOUBLE_EQ(r.path.front().x, start.x);  // the path starts where the robot is
  EXPECT_DOUBLE_EQ(r.path.front().y, start.y);
  const Pose2& out = r.path[1];
  EXPECT_TRUE(p.field()->valid(out.x, out.y));
  EXPECT_LT(std::hypot(out.x - start.x, out.y - start.y), 0.35);  // the nearest free cell
  EXPECT_LT(out.x, start.x);  // away from the wall
  EXPECT_NE(r.message.find("free cell"), std::string::npos) << r.message;
  EXPECT_TRUE(std::isfinite(r.cost.cost));
  EXPECT_NEAR(r.cost.length_m, 3.8, 0.1);
}

TEST(StartEscape, OffInsideAnObstacleOrTooFarStaysInvalid) {
  std::string why;
  GlobalPlanner off(config(0.0));
  ASSERT_TRUE(off.setGrid(wallGrid(), &why));
  PlanResult r = off.plan({4.8, 5.0, 0.0}, {1.0, 5.0, 0.0});
  EXPECT_EQ(r.status, PlanStatus::StartInvalid);
  EXPECT_NE(r.message.find("robot_radius_m"), std::string::npos) << r.message;
  GlobalPlanner on(config(1.0));
  ASSERT_TRUE(on.setGrid(wallGrid(), &why));
  r = on.plan({5.1, 5.0, 0.0}, {1.0, 5.0, 0.0});  // in the wall itself
  EXPECT_EQ(r.status, PlanStatus::StartInvalid);
  EXPECT_NE(r.message.find("inside an obstacle"), std::string::npos) << r.message;
  GlobalPlanner near(config(0.1));  // no free cell within 0.1 m of a start 0.2 m from the wall
  ASSERT_TRUE(near.setGrid(wallGrid(), &why));
  r = near.plan({4.8, 5.0, 0.0}, {1.0, 5.0, 0.0});
  EXPECT_EQ(r.status, PlanStatus::StartInvalid);
  EXPECT_TRUE(r.path.empty());
}
