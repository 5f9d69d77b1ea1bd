// Test node of global_planner.test: a synthetic cost grid (paper Fig. 8 in miniature: a lawn,
// a street around it, a walled enclosure beyond) and a static tf map -> base_link; then goals.
// Checks the published path (on the street, start to goal), the replan when a map update puts
// a wall across it (the periodic replan is off), and the statuses of an unreachable goal, a
// goal off the map, a goal inside an obstacle and a goal where the robot stands.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PoseStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <std_msgs/String.h>
#include <tf2_ros/static_transform_broadcaster.h>

#include <cmath>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "vegetation_nav/ros/planning_conversions.hpp"

using namespace vegetation_nav;
using planning::CostGrid;

namespace {

/// A subscription with a lambda (NodeHandle::subscribe cannot deduce it).
template <class M, class F>
ros::Subscriber subscribe(ros::NodeHandle& nh, const std::string& topic, int queue, F f) {
  return nh.subscribe<M>(topic, queue, boost::function<void(const boost::shared_ptr<const M>&)>(f));
}

constexpr double kRobotX = 2.0, kRobotY = 2.0;

std::mutex g_mutex;
std::vector<std::string> g_status;
std::vector<nav_msgs::Path> g_paths;
std::map<std::string, std::string> g_diag;

void fill(CostGrid* g, double x0, double y0, double x1, double y1, float v) {
  for (int iy = 0; iy < g->height; ++iy)
    for (int ix = 0; ix < g->width; ++ix) {
      const double x = g->cellCenterX(ix), y = g->cellCenterY(iy);
      if (x >= x0 && x < x1 && y >= y0 && y < y1) g->at(ix, iy) = v;
    }
}

/// 30 m x 24 m at 0.1 m: lawn everywhere, a 4 m street up the west side, across at y 14..18
/// and down the east side; a walled 6 m x 4 m enclosure in the lawn north of the street.
CostGrid testGrid(bool wall_across_street) {
  CostGrid g(0.0, 0.0, 0.1, 300, 240, 1.0f);
  fill(&g, 0, 0, 4, 18, 0.0f);
  fill(&g, 0, 14, 30, 18, 0.0f);
  fill(&g, 26, 0, 30, 18, 0.0f);
  fill(&g, 12, 19, 18, 19.5, CostGrid::kLethal);
  fill(&g, 12, 22.5, 18, 23, CostGrid::kLethal);
  fill(&g, 12, 19, 12.5, 23, CostGrid::kLethal);
  fill(&g, 17.5, 19, 18, 23, CostGrid::kLethal);
  if (wall_across_street) fill(&g, 14, 14, 15, 18, CostGrid::kLethal);
  return g;
}

/// Waits (spinning elsewhere) until `done()` holds, up to `timeout` wall seconds.
bool waitFor(const std::function<bool()>& done, double timeout) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout);
  while (ros::ok() && ros::WallTime::now() < end) {
    {
      std::lock_guard<std::mutex> lock(g_mutex);
      if (done()) return true;
    }
    ros::WallDuration(0.02).sleep();
  }
  return false;
}

geometry_msgs::PoseStamped goal(double x, double y) {
  geometry_msgs::PoseStamped g;
  g.header.frame_id = "map";
  g.header.stamp = ros::Time::now();
  g.pose.position.x = x;
  g.pose.position.y = y;
  g.pose.orientation.w = 1.0;
  return g;
}

/// Metres of the path on cells with cost > 0 (lawn) and whether it touches a lethal cell,
/// sampled every 2 cm.
void inspect(const nav_msgs::Path& p, const CostGrid& g, double* on_lawn, bool* hits_lethal,
             double* length) {
  *on_lawn = 0;
  *hits_lethal = false;
  *length = 0;
  for (size_t i = 1; i < p.poses.size(); ++i) {
    const auto& a = p.poses[i - 1].pose.position;
    const auto& b = p.poses[i].pose.position;
    const double d = std::hypot(b.x - a.x, b.y - a.y);
    *length += d;
    const int n = std::max(1, static_cast<int>(d / 0.02));
    for (int k = 0; k < n; ++k) {
      const double t = (k + 0.5) / n;
      int ix, iy;
      if (!g.cellOf(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), &ix, &iy)) continue;
      const float c = g.at(ix, iy);
      if (CostGrid::isLethal(c)) *hits_lethal = true;
      else if (c > 0) *on_lawn += d / n;
    }
  }
}

}  // namespace

TEST(GlobalPlannerNodelet, PlansAroundTheLawnReplansAndReportsBadGoals) {
  ros::NodeHandle nh;
  ros::Subscriber status_sub = subscribe<std_msgs::String>(nh, "/test_planner_status", 20, [](const std_msgs::StringConstPtr& m) {
    std::lock_guard<std::mutex> lock(g_mutex);
    g_status.push_back(m->data);
  });
  ros::Subscriber path_sub = subscribe<nav_msgs::Path>(nh, "/test_path", 20, [](const nav_msgs::PathConstPtr& m) {
    std::lock_guard<std::mutex> lock(g_mutex);
    g_paths.push_back(*m);
  });
  ros::Subscriber diag_sub = subscribe<diagnostic_msgs::DiagnosticArray>(nh, "/diagnostics", 20, [](const diagnostic_msgs::DiagnosticArrayConstPtr& m) {
    std::lock_guard<std::mutex> lock(g_mutex);
    for (const auto& s : m->status)
      if (s.name.find("global_planner") != std::string::npos)
        for (const auto& kv : s.values) g_diag[kv.key] = kv.value;
  });
  ros::Publisher cost_pub = nh.advertise<nav_msgs::OccupancyGrid>("/test_cost", 1, true);
  ros::Publisher goal_pub = nh.advertise<geometry_msgs::PoseStamped>("/test_goal", 1);
  tf2_ros::StaticTransformBroadcaster tf;
  geometry_msgs::TransformStamped robot;
  robot.header.frame_id = "map";
  robot.child_frame_id = "base_link";
  robot.header.stamp = ros::Time::now();
  robot.transform.translation.x = kRobotX;
  robot.transform.translation.y = kRobotY;
  robot.transform.rotation.w = 1.0;
  tf.sendTransform(robot);
  ros::AsyncSpinner spinner(2);
  spinner.start();

  const CostGrid grid = testGrid(false);
  auto msg = boost::make_shared<nav_msgs::OccupancyGrid>();
  toMsg(grid, "map", ros::Time::now(), msg.get(), 80, 100);
  cost_pub.publish(nav_msgs::OccupancyGridConstPtr(msg));
  ASSERT_TRUE(waitFor([] { return !g_status.empty(); }, 30.0)) << "no status from the planner";
  ASSERT_TRUE(waitFor([&] { return goal_pub.getNumSubscribers() > 0; }, 10.0));

  // 1. the street around the lawn
  size_t n_status = 0, n_paths = 0;
  auto next = [&](const std::string& want) {
    const bool got = waitFor([&] {
      for (size_t i = n_status; i < g_status.size(); ++i)
        if (g_status[i] == want) return true;
      return false;
    }, 15.0);
    std::lock_guard<std::mutex> lock(g_mutex);
    std::string seen;
    for (size_t i = n_status; i < g_status.size(); ++i) seen += g_status[i] + " ";
    n_status = g_status.size();
    return got ? std::string() : "waited for '" + want + "', got: " + seen;
  };
  auto lastPath = [&]() {
    EXPECT_TRUE(waitFor([&] { return g_paths.size() > n_paths; }, 15.0)) << "no new path";
    std::lock_guard<std::mutex> lock(g_mutex);
    n_paths = g_paths.size();
    return g_paths.empty() ? nav_msgs::Path() : g_paths.back();
  };
  {
    std::lock_guard<std::mutex> lock(g_mutex);
    n_status = g_status.size();
  }
  goal_pub.publish(goal(28.0, 2.0));
  ASSERT_EQ(next("solved"), "");
  nav_msgs::Path p = lastPath();
  EXPECT_EQ(p.header.frame_id, "map");
  ASSERT_GE(p.poses.size(), 2u);
  EXPECT_NEAR(p.poses.front().pose.position.x, kRobotX, 0.05);
  EXPECT_NEAR(p.poses.front().pose.position.y, kRobotY, 0.05);
  EXPECT_NEAR(p.poses.back().pose.position.x, 28.0, 0.05);
  EXPECT_NEAR(p.poses.back().pose.position.y, 2.0, 0.05);
  double lawn, length;
  bool lethal;
  inspect(p, grid, &lawn, &lethal, &length);
  EXPECT_LT(lawn, 0.3) << "the path crosses the lawn";
  EXPECT_FALSE(lethal);
  EXPECT_GT(length, 40.0);  // around: up, across, down (the straight line is 26 m)
  EXPECT_LT(length, 50.0);

  // 2. a wall across the street: the map update blocks the path -> replanned at once
  const CostGrid walled = testGrid(true);
  msg = boost::make_shared<nav_msgs::OccupancyGrid>();
  toMsg(walled, "map", ros::Time::now(), msg.get(), 80, 100);
  cost_pub.publish(nav_msgs::OccupancyGridConstPtr(msg));
  ASSERT_EQ(next("solved"), "");
  p = lastPath();
  ASSERT_GE(p.poses.size(), 2u);
  inspect(p, walled, &lawn, &lethal, &length);
  EXPECT_FALSE(lethal) << "the new path runs into the wall";
  EXPECT_NEAR(p.poses.back().pose.position.x, 28.0, 0.05);

  // 3. bad goals: a clear status each and an empty path
  goal_pub.publish(goal(15.0, 21.0));  // inside the enclosure
  ASSERT_EQ(next("unreachable_goal"), "");
  p = lastPath();
  EXPECT_TRUE(p.poses.empty());
  goal_pub.publish(goal(45.0, 5.0));
  ASSERT_EQ(next("goal_off_map"), "");
  goal_pub.publish(goal(12.2, 21.0));  // in the enclosure's wall
  ASSERT_EQ(next("goal_invalid"), "");
  // 4. a goal where the robot stands
  goal_pub.publish(goal(kRobotX + 0.1, kRobotY));
  ASSERT_EQ(next("goal_reached"), "");

  ASSERT_TRUE(waitFor([] { return g_diag.count("unreachable_goal") && g_diag["goals"] == "5"; }, 5.0))
      << "diagnostics";
  std::lock_guard<std::mutex> lock(g_mutex);
  EXPECT_EQ(g_diag["replans_path_blocked"], "1");
  EXPECT_EQ(g_diag["unreachable_goal"], "1");
  EXPECT_EQ(g_diag["goal_off_map"], "1");
  EXPECT_EQ(g_diag["goal_invalid"], "1");
  EXPECT_EQ(g_diag["goals_reached"], "1");
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "node_global_planner");
  return RUN_ALL_TESTS();
}
