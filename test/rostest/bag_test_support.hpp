#pragma once
// What the rostest nodes that play a simulated bag into a running pipeline share
// (node_pipeline_bag, node_robot_bag), on top of rostest_fixture.hpp (tools, temp dir, model):
// loading nodelets into the manager, the paced bag playback and the sweep checks. Header-only:
// each test node is one executable.
#include <gtest/gtest.h>
#include <nodelet/NodeletLoad.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/PointCloud2.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

#include "rostest_fixture.hpp"
#include "vegetation_nav/core/sweep/sweep.hpp"
#include "vegetation_nav/ros/sweep_conversions.hpp"

namespace vegetation_nav {
namespace bag_test {

/// Removes `dir` unless VEGNAV_KEEP_TEST_DIR is set (to look at a failed run's fixture).
inline void removeTempDir(const std::string& dir) {
  if (!dir.empty() && std::getenv("VEGNAV_KEEP_TEST_DIR") == nullptr)
    (void)std::system(("rm -rf " + dir).c_str());
}

/// Loads nodelet `name` of `type` into the running `manager` (its parameters set before).
inline bool loadNodelet(const std::string& manager, const std::string& name, const std::string& type) {
  ros::NodeHandle nh;
  ros::ServiceClient load = nh.serviceClient<nodelet::NodeletLoad>(manager + "/load_nodelet");
  if (!load.waitForExistence(ros::Duration(20.0))) {
    ADD_FAILURE() << "no service " << manager << "/load_nodelet";
    return false;
  }
  nodelet::NodeletLoad srv;
  srv.request.name = name;
  srv.request.type = type;
  if (!load.call(srv) || !srv.response.success) {
    ADD_FAILURE() << "loading " << type << " as " << name << " into " << manager << " failed";
    return false;
  }
  return true;
}

/// Waits (wall time) until `ready` holds or `seconds` have passed; the last value of `ready`.
inline bool waitFor(const std::function<bool()>& ready, double seconds) {
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(seconds);
  while (!ready() && ros::WallTime::now() < give_up) ros::WallDuration(0.05).sleep();
  return ready();
}

/// Plays the bag at `path` paced at `rate` x its recorded time, /clock before each message;
/// `on_message` publishes (or keeps) each message. *begin / *end (if given): the bag's span.
inline void playBag(const std::string& path, double rate, ros::Publisher& clock,
                    const std::function<void(const rosbag::MessageInstance&)>& on_message,
                    ros::Time* begin = nullptr, ros::Time* end = nullptr) {
  rosbag::Bag bag;
  bag.open(path, rosbag::bagmode::Read);
  rosbag::View view(bag);
  const ros::Time bag0 = view.getBeginTime();
  if (begin) *begin = bag0;
  if (end) *end = view.getEndTime();
  const ros::WallTime wall0 = ros::WallTime::now();
  for (const rosbag::MessageInstance& mi : view) {
    const ros::WallTime due = wall0 + ros::WallDuration((mi.getTime() - bag0).toSec() / rate);
    const ros::WallDuration wait = due - ros::WallTime::now();
    if (wait > ros::WallDuration(0)) wait.sleep();
    rosgraph_msgs::Clock c;
    c.clock = mi.getTime();
    clock.publish(c);
    on_message(mi);
  }
}

/// Tilt reversals of a recorded joint (hysteresis `hysteresis` rad): a nodding sweep each.
inline int countTiltReversals(const std::vector<double>& tilts, double hysteresis = 0.01) {
  int reversals = 0, dir = 0;
  double extreme = tilts.empty() ? 0.0 : tilts.front();
  for (double a : tilts) {
    if (dir == 0) {
      if (std::fabs(a - extreme) > hysteresis) dir = a > extreme ? 1 : -1, extreme = a;
    } else if (dir > 0) {
      if (a > extreme)
        extreme = a;
      else if (a < extreme - hysteresis)
        ++reversals, dir = -1, extreme = a;
    } else {
      if (a < extreme)
        extreme = a;
      else if (a > extreme + hysteresis)
        ++reversals, dir = 1, extreme = a;
    }
  }
  return reversals;
}

/// A SweepAssembler cloud as the contract says: the point fields in order, in odom, organized
/// (scans x 181 beams), at least a quarter of the points valid.
inline void expectSweep(const sensor_msgs::PointCloud2& m) {
  const std::vector<std::string> fields = {"x",     "y",         "z",    "remission",
                                           "range", "incidence", "beam", "scan"};
  ASSERT_GE(m.fields.size(), fields.size());
  for (size_t i = 0; i < fields.size(); ++i) EXPECT_EQ(m.fields[i].name, fields[i]);
  EXPECT_EQ(m.header.frame_id, "odom");
  EXPECT_GT(m.height, 1u);
  EXPECT_EQ(m.width, 181u);
  Sweep sw;
  std::string why;
  ASSERT_TRUE(fromMsg(m, &sw, &why)) << why;
  size_t valid = 0;
  for (const auto& p : sw.points) valid += p.valid();
  EXPECT_GT(valid, sw.points.size() / 4);
}

/// main() of such a test node: gtest on a ROS node whose callbacks spin on two threads while
/// the test body waits and plays.
inline int runTestsSpinning(int argc, char** argv, const char* node_name) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, node_name);
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const int rc = RUN_ALL_TESTS();
  spinner.stop();
  ros::shutdown();
  return rc;
}

}  // namespace bag_test
}  // namespace vegetation_nav
