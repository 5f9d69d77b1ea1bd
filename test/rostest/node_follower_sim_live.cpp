// Test node of follower_sim_live.test: the sim_live node (navigation world, sim time, faster
// than real time) and the PathFollower nodelet in closed loop over ROS. A path along the
// scenario's own street (its scripted path up to x = 30 m) is published once; the follower
// drives the simulated Powerbot through cmd_vel to its end. Checks the goal is reached, the
// true pose never left the street, and sim_live's streams (scan with intensities, odom, IMU,
// joint states, /clock, /truth/goal) at their rates.
#include <geometry_msgs/PoseStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/LaserScan.h>
#include <std_msgs/String.h>

#include <atomic>
#include <cmath>
#include <functional>
#include <mutex>
#include <vector>

#include "vegetation_nav/core/sim/scenarios.hpp"
#include "vegetation_nav/ros/planning_conversions.hpp"

using namespace vegetation_nav;

namespace {

/// A subscription with a lambda (NodeHandle::subscribe cannot deduce it).
template <class M, class F>
ros::Subscriber subscribe(ros::NodeHandle& nh, const std::string& topic, int queue, F f) {
  return nh.subscribe<M>(topic, queue, boost::function<void(const boost::shared_ptr<const M>&)>(f));
}
std::mutex g_mutex;
std::vector<geometry_msgs::PoseStamped> g_truth;
std::vector<std::string> g_status;
geometry_msgs::PoseStamped g_goal;
bool g_have_goal = false;
std::atomic<int> g_scans{0}, g_scans_with_intensities{0}, g_odom{0}, g_imu{0}, g_joint{0};
std::atomic<double> g_first_clock{0}, g_last_clock{0};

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
}  // namespace

TEST(SimLiveAndPathFollower, FollowsTheStreetInClosedLoop) {
  ros::NodeHandle nh, pnh("~");
  int seed = 1;
  pnh.getParam("seed", seed);
  sim::Scenario sc;
  std::string why;
  ASSERT_TRUE(sim::buildScenario("navigation", seed, 0.05, 0.0, &sc, &why)) << why;
  std::vector<ros::Subscriber> subs;
  subs.push_back(subscribe<geometry_msgs::PoseStamped>(nh, "/truth/pose", 100, [](const geometry_msgs::PoseStampedConstPtr& m) {
    std::lock_guard<std::mutex> lock(g_mutex);
    g_truth.push_back(*m);
  }));
  subs.push_back(subscribe<geometry_msgs::PoseStamped>(nh, "/truth/goal", 1, [](const geometry_msgs::PoseStampedConstPtr& m) {
    std::lock_guard<std::mutex> lock(g_mutex);
    g_goal = *m;
    g_have_goal = true;
  }));
  subs.push_back(subscribe<std_msgs::String>(nh, "/follower_status", 20, [](const std_msgs::StringConstPtr& m) {
    std::lock_guard<std::mutex> lock(g_mutex);
    g_status.push_back(m->data);
  }));
  subs.push_back(subscribe<sensor_msgs::LaserScan>(nh, "/scan", 200, [](const sensor_msgs::LaserScanConstPtr& m) {
    ++g_scans;
    if (m->intensities.size() == m->ranges.size() && m->ranges.size() == 181 && m->header.frame_id == "laser")
      ++g_scans_with_intensities;
  }));
  subs.push_back(subscribe<nav_msgs::Odometry>(nh, "/odom", 200, [](const nav_msgs::OdometryConstPtr&) { ++g_odom; }));
  subs.push_back(subscribe<sensor_msgs::Imu>(nh, "/imu/data", 400, [](const sensor_msgs::ImuConstPtr&) { ++g_imu; }));
  subs.push_back(subscribe<sensor_msgs::JointState>(nh, "/joint_states", 200, [](const sensor_msgs::JointStateConstPtr&) { ++g_joint; }));
  subs.push_back(subscribe<rosgraph_msgs::Clock>(nh, "/clock", 10, [](const rosgraph_msgs::ClockConstPtr& m) {
    if (g_first_clock.load() == 0) g_first_clock = m->clock.toSec();
    g_last_clock = m->clock.toSec();
  }));
  ros::Publisher path_pub = nh.advertise<nav_msgs::Path>("/sim_path", 1, true);
  ros::AsyncSpinner spinner(2);
  spinner.start();
  ASSERT_TRUE(waitFor([] { return !g_truth.empty() && g_have_goal; }, 60.0)) << "sim_live is not running";
  {
    std::lock_guard<std::mutex> lock(g_mutex);
    EXPECT_EQ(g_goal.header.frame_id, "map");
    EXPECT_NEAR(g_goal.pose.position.x, sc.info.goal_x, 1e-6);
    EXPECT_NEAR(g_goal.pose.position.y, sc.info.goal_y, 1e-6);
    EXPECT_NEAR(g_truth.back().pose.position.x, sc.path.front().x, 0.05);  // still at the start
  }
  std::vector<planning::Pose2> street;
  for (const sim::Waypoint& w : sc.path)
    if (w.x <= 30.0) street.push_back({w.x, w.y, 0.0});
  ASSERT_GE(street.size(), 3u);
  auto path = boost::make_shared<nav_msgs::Path>();
  toMsg(street, "map", ros::Time::now(), path.get());
  const int scans0 = g_scans, odom0 = g_odom, imu0 = g_imu, joint0 = g_joint;
  const double clock0 = g_last_clock;
  path_pub.publish(nav_msgs::PathConstPtr(path));
  ASSERT_TRUE(waitFor([] {
    for (const auto& s : g_status)
      if (s == "goal_reached") return true;
    return false;
  }, 100.0)) << "the follower did not reach the end of the street";
  ros::WallDuration(0.5).sleep();
  const double sim_s = g_last_clock - clock0;
  std::lock_guard<std::mutex> lock(g_mutex);
  bool following = false;
  for (const auto& s : g_status) following = following || s == "following";
  EXPECT_TRUE(following);
  const auto& end = g_truth.back().pose.position;
  EXPECT_NEAR(end.x, street.back().x, 0.5);
  EXPECT_NEAR(end.y, street.back().y, 0.5);
  int on_grass = 0;
  for (const auto& p : g_truth)
    if (isVegetation(sc.world.materialAt(p.pose.position.x, p.pose.position.y))) ++on_grass;
  EXPECT_EQ(on_grass, 0) << "of " << g_truth.size() << " true poses";
  // the robot's streams at their rates (sim time): scans 75 Hz, odom 50, IMU 100, joint 100
  ASSERT_GT(sim_s, 20.0);
  EXPECT_NEAR((g_scans - scans0) / sim_s, 75.0, 5.0);
  EXPECT_EQ(g_scans_with_intensities.load(), g_scans.load());
  EXPECT_NEAR((g_odom - odom0) / sim_s, 50.0, 4.0);
  EXPECT_NEAR((g_imu - imu0) / sim_s, 100.0, 8.0);
  EXPECT_NEAR((g_joint - joint0) / sim_s, 100.0, 8.0);
  // start_time_s is honoured: the clock starts there (this node may join a few sim seconds late
  // on a loaded machine, at 4x real time).
  EXPECT_GE(g_first_clock.load(), 1e9);
  EXPECT_LT(g_first_clock.load(), 1e9 + 10.0);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "node_follower_sim_live");
  return RUN_ALL_TESTS();
}
