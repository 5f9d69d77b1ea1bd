#pragma once
// What the rostest nodes that play a simulated bag into a running pipeline share
// (node_pipeline_bag, node_robot_bag): the fixture (the package's tools next to the test
// executable, a temp dir, a small remission model), loading nodelets into the manager, the
// paced bag playback and the sweep checks. Header-only: each test node is one executable.
#include <gtest/gtest.h>
#include <limits.h>
#include <nodelet/NodeletLoad.h>
#include <ros/master.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/PointCloud2.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

#include "vegetation_nav/core/sweep/sweep.hpp"
#include "vegetation_nav/ros/sweep_conversions.hpp"

namespace vegetation_nav {
namespace bag_test {

/// The folder of this executable: the package's tools (simulate, train_remission, ...) sit
/// next to it in the devel space.
inline std::string executableDir() {
  char exe[PATH_MAX] = {0};
  const ssize_t n = ::readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n <= 0) return "";
  const std::string path(exe, size_t(n));
  return path.substr(0, path.rfind('/'));
}

/// A fresh /tmp/<prefix>_XXXXXX; empty on failure.
inline std::string makeTempDir(const std::string& prefix) {
  std::string tmpl = "/tmp/" + prefix + "_XXXXXX";
  if (::mkdtemp(&tmpl[0]) == nullptr) return "";
  return tmpl;
}

/// Removes `dir` unless VEGNAV_KEEP_TEST_DIR is set (to look at a failed run's fixture).
inline void removeTempDir(const std::string& dir) {
  if (!dir.empty() && std::getenv("VEGNAV_KEEP_TEST_DIR") == nullptr)
    (void)std::system(("rm -rf " + dir).c_str());
}

/// Runs `cmd` with its output in <dir>/log.txt; a failure is a test failure showing that log.
inline int run(const std::string& cmd, const std::string& dir) {
  const std::string full = cmd + " > " + dir + "/log.txt 2>&1";
  const int rc = std::system(full.c_str());
  if (rc != 0) {
    std::string log;
    if (FILE* f = std::fopen((dir + "/log.txt").c_str(), "r")) {
      char buf[4096];
      size_t n;
      while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) log.append(buf, n);
      std::fclose(f);
    }
    ADD_FAILURE() << "command failed (" << rc << "): " << cmd << "\n" << log;
  }
  return rc;
}

/// A small remission model at <dir>/model: a 30 s nodding Pioneer on the training scenario
/// (seed 11), its truth-labelled training set, train_remission at one grid point.
inline bool trainSmallRemissionModel(const std::string& bin, const std::string& dir) {
  return run(bin + "/simulate --scenario training --seed 11 --duration 30 --quiet --output " + dir +
                 "/train",
             dir) == 0 &&
         run(bin + "/process_bag --quiet --bag " + dir + "/train/training.bag --truth-training-set " +
                 dir + "/train.csv",
             dir) == 0 &&
         run(bin + "/train_remission --input " + dir + "/train.csv --output " + dir +
                 "/model --search-samples 500 --train-samples 3000 --log2-l -5:-5 --log2-c 1:1",
             dir) == 0;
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

/// Whether `node` subscribes to `topic`, by the master's system state.
inline bool subscribes(const std::string& topic, const std::string& node) {
  XmlRpc::XmlRpcValue args, result, payload;
  args[0] = ros::this_node::getName();
  if (!ros::master::execute("getSystemState", args, result, payload, true)) return false;
  XmlRpc::XmlRpcValue& subs = payload[1];
  for (int i = 0; i < subs.size(); ++i) {
    if (std::string(subs[i][0]) != topic) continue;
    for (int j = 0; j < subs[i][1].size(); ++j)
      if (std::string(subs[i][1][j]) == node) return true;
  }
  return false;
}

/// Waits (wall time) until `ready` holds or `seconds` have passed; the last value of `ready`.
inline bool waitFor(const std::function<bool()>& ready, double seconds) {
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(seconds);
  while (!ready() && ros::WallTime::now() < give_up) ros::WallDuration(0.05).sleep();
  return ready();
}

/// Plays the bag at `path` paced at `rate` x its recorded time, /clock before each message;
/// `on_message` publishes (or keeps) each message.
inline void playBag(const std::string& path, double rate, ros::Publisher& clock,
                    const std::function<void(const rosbag::MessageInstance&)>& on_message) {
  rosbag::Bag bag;
  bag.open(path, rosbag::bagmode::Read);
  rosbag::View view(bag);
  const ros::Time bag0 = view.getBeginTime();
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
