// Test node of navigation_sim_live.test: the closed loop of launch/navigation_demo.launch over
// ROS for a short course, faster than real time. sim_live (navigation world) + SweepAssembler ->
// RemissionClassifier -> VegetationMap -> GlobalPlanner -> PathFollower -> cmd_vel in one
// manager, no prior map; the demo's send_goal sends a goal `goal_ahead_m` ahead (the test: 6 m,
// on the street before its bend for every seed; 80 = Fig. 8's course) and the robot waits for
// its first map (the goal lies beyond it: window_margin_m). Fixture: a small remission model
// from a simulated campus drive of the same platform (seed 11, truth labels: the model is not
// what is tested here), then the classifier is loaded into the manager. Checks: the goal is
// reached (true pose within 1 m of the scenario's goal), the driven path stays off the grass
// (share over truth vegetation), the planner solved and the map published cost grids.
// follower_sim_live.test covers sim_live's streams and the follower alone.
#include <geometry_msgs/PoseStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nodelet/NodeletLoad.h>
#include <ros/ros.h>
#include <std_msgs/String.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "vegetation_nav/core/evaluation/driven_path.hpp"
#include "vegetation_nav/core/sim/scenarios.hpp"
#include "rostest_fixture.hpp"

using namespace vegetation_nav;

namespace {

template <class M, class F>
ros::Subscriber subscribe(ros::NodeHandle& nh, const std::string& topic, int queue, F f) {
  return nh.subscribe<M>(topic, queue, boost::function<void(const boost::shared_ptr<const M>&)>(f));
}
std::mutex g_mutex;
std::vector<geometry_msgs::PoseStamped> g_truth;
std::vector<std::string> g_planner, g_follower;
std::atomic<int> g_cost_grids{0};
std::atomic<uint64_t> g_cost_cells{0};
std::string g_bin, g_tmp;

bool waitFor(const std::function<bool()>& done, double timeout) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout);
  while (ros::ok() && ros::WallTime::now() < end) {
    {
      std::lock_guard<std::mutex> lock(g_mutex);
      if (done()) return true;
    }
    ros::WallDuration(0.05).sleep();
  }
  return false;
}

bool contains(const std::vector<std::string>& v, const std::string& s) {
  for (const auto& x : v)
    if (x == s) return true;
  return false;
}
}  // namespace

TEST(NavigationSimLive, ReachesTheGoalInClosedLoopWithNoPriorMap) {
  g_bin = rostest_fixture::toolDir();
  g_tmp = rostest_fixture::makeTempDir("vegnav_navigation_");
  ASSERT_FALSE(g_tmp.empty());

  ros::NodeHandle nh, pnh("~");
  int seed = 2;
  int timeout = 150;
  pnh.getParam("seed", seed);
  pnh.getParam("timeout_s", timeout);
  double wall_cap_s = 150.0;
  pnh.getParam("wall_cap_s", wall_cap_s);
  sim::Scenario sc;
  std::string why;
  ASSERT_TRUE(sim::buildScenario("navigation", seed, 0.05, 0.0, &sc, &why)) << why;
  struct Goal {
    double x, y;
  };
  double ahead = 80.0;
  pnh.getParam("goal_ahead_m", ahead);
  // send_goal's goal: `ahead` along the start heading (towards the second waypoint)
  const double yaw0 = std::atan2(sc.path[1].y - sc.path[0].y, sc.path[1].x - sc.path[0].x);
  const Goal goal_xy{sc.path[0].x + ahead * std::cos(yaw0), sc.path[0].y + ahead * std::sin(yaw0)};
  const Goal* goal = &goal_xy;
  const DrivenPathScore line = scorePolyline(
      {Eigen::Vector2d(sc.path.front().x, sc.path.front().y), Eigen::Vector2d(goal->x, goal->y)}, sc.world);

  // --- fixture: a remission model of the same platform on another world ---
  ASSERT_TRUE(rostest_fixture::trainRemissionModel(g_bin, g_tmp, "campus", "campus", 11, 40, "--mode fixed", "model"));

  std::vector<ros::Subscriber> subs;
  subs.push_back(subscribe<geometry_msgs::PoseStamped>(nh, "/truth/pose", 100, [](const geometry_msgs::PoseStampedConstPtr& m) {
    std::lock_guard<std::mutex> lock(g_mutex);
    g_truth.push_back(*m);
  }));
  subs.push_back(subscribe<std_msgs::String>(nh, "/planner_status", 50, [](const std_msgs::StringConstPtr& m) {
    std::lock_guard<std::mutex> lock(g_mutex);
    g_planner.push_back(m->data);
  }));
  subs.push_back(subscribe<std_msgs::String>(nh, "/follower_status", 50, [](const std_msgs::StringConstPtr& m) {
    std::lock_guard<std::mutex> lock(g_mutex);
    g_follower.push_back(m->data);
  }));
  subs.push_back(subscribe<nav_msgs::OccupancyGrid>(nh, "/cost", 2, [](const nav_msgs::OccupancyGridConstPtr& m) {
    ++g_cost_grids;
    g_cost_cells = static_cast<uint64_t>(m->info.width) * m->info.height;
  }));
  ros::AsyncSpinner spinner(2);
  spinner.start();

  // --- the classifier into the running manager (the model exists only now) ---
  nh.setParam("/remission_classifier/model", g_tmp + "/model");
  nh.setParam("/remission_classifier/lazy", true);
  ros::ServiceClient load = nh.serviceClient<nodelet::NodeletLoad>("/navigation_manager/load_nodelet");
  ASSERT_TRUE(load.waitForExistence(ros::Duration(90.0)));  // a loaded 2-core machine
  nodelet::NodeletLoad srv;
  srv.request.name = "/remission_classifier";
  srv.request.type = "vegetation_nav/RemissionClassifier";
  ASSERT_TRUE(load.call(srv));
  ASSERT_TRUE(srv.response.success);

  ASSERT_TRUE(waitFor([] { return !g_truth.empty(); }, 30.0)) << "sim_live is not running";
  const size_t truth0 = [] { std::lock_guard<std::mutex> l(g_mutex); return g_truth.size(); }();

  // timeout_s counts sim time (the truth poses' stamps): on a loaded machine sim_live falls
  // behind its rate and a wall-clock budget failed with the robot still driving. The wall cap
  // only ends a stalled simulator before rostest's time-limit.
  const double sim0 = [] { std::lock_guard<std::mutex> l(g_mutex); return g_truth.back().header.stamp.toSec(); }();
  const bool reached = waitFor(
      [&] {
        return contains(g_follower, "goal_reached") ||
               g_truth.back().header.stamp.toSec() - sim0 > double(timeout);
      },
      std::max(double(timeout), wall_cap_s)) &&
      contains(g_follower, "goal_reached");
  std::lock_guard<std::mutex> lock(g_mutex);
  ASSERT_FALSE(g_truth.empty());
  const auto& end = g_truth.back().pose.position;
  DrivenPath driven;
  for (size_t k = truth0 > 0 ? truth0 - 1 : 0; k < g_truth.size(); ++k)
    driven.add(g_truth[k].pose.position.x, g_truth[k].pose.position.y);
  const DrivenPathScore s = driven.score(sc.world);
  ASSERT_TRUE(reached) << "the goal (" << goal->x << ", " << goal->y << ") was not reached; robot at ("
                       << end.x << ", " << end.y << ") after " << s.length_m << " m and "
                       << g_truth.back().header.stamp.toSec() - sim0 << " s sim time";
  EXPECT_LT(std::hypot(end.x - goal->x, end.y - goal->y), 1.0);
  EXPECT_TRUE(contains(g_planner, "solved"));
  EXPECT_GE(g_cost_grids.load(), 3);
  EXPECT_GT(s.length_m, 0.9 * std::hypot(goal->x - sc.path.front().x, goal->y - sc.path.front().y));
  EXPECT_LT(s.vegetationShare(), 0.01) << s.vegetation_m << " m of " << s.length_m << " m on grass "
                                       << "(the straight line: " << line.vegetation_m << " m)";
  EXPECT_GT(g_cost_cells.load(), 0u);
  if (std::getenv("VEGNAV_KEEP_TEST_DIR") == nullptr) (void)std::system(("rm -rf " + g_tmp).c_str());
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "node_navigation_sim_live");
  return RUN_ALL_TESTS();
}
