// rosrun vegetation_nav simulate --scenario S --seed N --output DIR [options]
// Runs the simulated campus (core sim::Simulator) and records what a real robot would record
// into DIR/<scenario>.bag, ground truth under /truth/ only, plus DIR/<scenario>_truth.grid.
// The live counterpart (same topics, driven by cmd_vel): sim_live.
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/LaserScan.h>
#include <std_msgs/UInt8.h>
#include <sys/stat.h>
#include <tf2_msgs/TFMessage.h>

#include <boost/make_shared.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "vegetation_nav/core/sim/simulator.hpp"
#include "vegetation_nav/ros/conversions.hpp"
#include "vegetation_nav/ros/sim_messages.hpp"

using namespace vegetation_nav;

namespace {

void usage(FILE* f) {
  std::fprintf(f,
               "usage: simulate --scenario S --seed N --output DIR [options]\n"
               "  --scenario S       training | test | campus | navigation | vibration | hata\n"
               "  --seed N           world layout and noise (default 1)\n"
               "  --output DIR       writes DIR/<scenario>.bag and DIR/<scenario>_truth.grid\n"
               "  --sensor FILE      sensor model (default: built-in LMS291 = "
               "config/sensors/lms291.yaml)\n"
               "  --canopy FILE      grass canopy model (default: built-in = config/sim_canopy.yaml)\n"
               "  --duration SEC     stop after SEC simulated seconds (default: whole path)\n"
               "  --platform P       pioneer2at | powerbot | pioneer_at (default: scenario's)\n"
               "  --mount-height H   [m] laser tilt unit height (Hata-Wolf H)\n"
               "  --speed V          [m/s] cruise speed override\n"
               "  --imu-rate HZ      XSens rate (default 100)\n"
               "  --start-time SEC   bag time of sim time 0 (default 1000000000)\n"
               "  --compression C    none | lz4 | bz2 (default lz4)\n"
               "  --no-truth-scans   omit /truth/material and /truth/incidence (smaller bag)\n"
               "  --driver-topics-only  only what robot drivers publish: /scan, /joint_states,\n"
               "                     /imu/data, /odom (no /tf, /tf_static, /truth/*)\n"
               "  --quiet            no progress lines\n");
}

bool parseDouble(const char* s, double* out) {
  char* end = nullptr;
  const double v = std::strtod(s, &end);
  if (end == s || *end != '\0' || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

class BagSink : public sim::SimSink {
 public:
  // driver_only: a real robot's bag of its drivers' topics, for the robot.launch bring-up.
  BagSink(rosbag::Bag* bag, double t0, bool truth_scans, bool driver_only)
      : bag_(bag), t0_(t0), truth_scans_(truth_scans && !driver_only), driver_only_(driver_only) {}
  ros::Time at(double t) const { return toRosTime(t0_ + t); }

  // Messages from ros/sim_messages.hpp: the very ones the sim_live node publishes.
  void onPlatform(const sim::SimPlatformInfo& p) override {
    if (driver_only_) return;
    const tf2_msgs::TFMessage m = sim_msgs::platformTf(p, at(0));
    // latched, like a robot_state_publisher's, so `rosbag play` delivers it to late joiners
    auto hdr = boost::make_shared<ros::M_string>();
    // rosbag takes a custom header as the whole connection record: without type, md5sum and
    // definition the topic is stored untyped and no reader (or `rosbag play`) can use it.
    (*hdr)["type"] = ros::message_traits::datatype<tf2_msgs::TFMessage>();
    (*hdr)["md5sum"] = ros::message_traits::md5sum<tf2_msgs::TFMessage>();
    (*hdr)["message_definition"] = ros::message_traits::definition<tf2_msgs::TFMessage>();
    (*hdr)["callerid"] = "/simulate";
    (*hdr)["latching"] = "1";
    bag_->write("/tf_static", at(0), m, hdr);
  }
  void onScan(const sim::SimScan& s) override {
    const ros::Time t = at(s.scan.stamp);
    sensor_msgs::LaserScan m, material, incidence;
    sim_msgs::scanMsgs(s, t0_, &m, truth_scans_ ? &material : nullptr,
                       truth_scans_ ? &incidence : nullptr);
    bag_->write("/scan", t, m);
    ++scans;
    if (!truth_scans_) return;
    bag_->write("/truth/material", t, material);
    bag_->write("/truth/incidence", t, incidence);
  }
  void onImu(const sim::SimImu& s) override {
    const ros::Time t = at(s.stamp);
    bag_->write("/imu/data", t, sim_msgs::imuMsg(s, t));
  }
  void onOdom(const sim::SimOdom& s) override {
    const ros::Time t = at(s.stamp);
    bag_->write("/odom", t, sim_msgs::odomMsg(s, t));
    if (driver_only_) return;
    tf2_msgs::TFMessage tf;
    tf.transforms.push_back(sim_msgs::odomTf(s, t));
    bag_->write("/tf", t, tf);
  }
  void onJoint(const sim::SimJoint& s) override {
    const ros::Time t = at(s.stamp);
    bag_->write("/joint_states", t, sim_msgs::jointMsg(s, t));
    if (driver_only_) return;
    tf2_msgs::TFMessage tf;
    tf.transforms.push_back(sim_msgs::laserTf(s, t));
    bag_->write("/tf", t, tf);
  }
  void onLocalization(const sim::SimLocalization& s) override {
    if (driver_only_) return;
    const ros::Time t = at(s.stamp);
    tf2_msgs::TFMessage tf;
    tf.transforms.push_back(sim_msgs::mapOdomTf(s, t));
    bag_->write("/tf", t, tf);
    bag_->write("/truth/pose", t, sim_msgs::truthPoseMsg(s, t));
  }
  void onTruthTerrain(double stamp, Material terrain) override {
    if (driver_only_) return;
    bag_->write("/truth/terrain", at(stamp), sim_msgs::terrainMsg(terrain));
  }

  long scans = 0;

 private:
  rosbag::Bag* bag_;
  double t0_;
  bool truth_scans_;
  bool driver_only_;
};

}  // namespace

int main(int argc, char** argv) {
  sim::SimConfig cfg;
  std::string out_dir, compression = "lz4";
  double t0 = 1e9;
  bool quiet = false, truth_scans = true, driver_only = false, have_scenario = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto need = [&](const char* what) -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "simulate: %s needs a value\n", what);
        std::exit(2);
      }
      return argv[++i];
    };
    double v;
    if (a == "--help" || a == "-h") {
      usage(stdout);
      return 0;
    } else if (a == "--scenario") {
      cfg.scenario = need("--scenario");
      have_scenario = true;
    } else if (a == "--seed") {
      const char* s = need("--seed");
      char* end = nullptr;
      const unsigned long long n = std::strtoull(s, &end, 10);
      if (end == s || *end != '\0' || s[0] == '-') {
        std::fprintf(stderr, "simulate: --seed must be a non-negative integer, got '%s'\n", s);
        return 2;
      }
      cfg.seed = n;
    } else if (a == "--output") {
      out_dir = need("--output");
    } else if (a == "--sensor") {
      cfg.sensor_file = need("--sensor");
    } else if (a == "--canopy") {
      cfg.canopy_file = need("--canopy");
    } else if (a == "--platform") {
      cfg.platform = need("--platform");
    } else if (a == "--compression") {
      compression = need("--compression");
    } else if (a == "--quiet") {
      quiet = true;
    } else if (a == "--no-truth-scans") {
      truth_scans = false;
    } else if (a == "--driver-topics-only") {
      driver_only = true;
    } else if (a == "--duration" || a == "--mount-height" || a == "--speed" || a == "--imu-rate" ||
               a == "--start-time") {
      const char* s = need(a.c_str());
      if (!parseDouble(s, &v)) {
        std::fprintf(stderr, "simulate: %s: not a number: '%s'\n", a.c_str(), s);
        return 2;
      }
      if (a == "--duration")
        cfg.duration = v;
      else if (a == "--mount-height")
        cfg.mount_height = v;
      else if (a == "--speed")
        cfg.speed = v;
      else if (a == "--imu-rate")
        cfg.imu_rate = v;
      else
        t0 = v;
    } else {
      std::fprintf(stderr, "simulate: unknown argument '%s'\n", a.c_str());
      usage(stderr);
      return 2;
    }
  }
  if (!have_scenario || out_dir.empty()) {
    std::fprintf(stderr, "simulate: --scenario and --output are required\n");
    usage(stderr);
    return 2;
  }
  if (!(t0 >= 1.0 && t0 < 4e9)) {
    std::fprintf(stderr, "simulate: --start-time must be in [1, 4e9) s\n");
    return 2;
  }
  rosbag::compression::CompressionType ctype;
  if (compression == "none")
    ctype = rosbag::compression::Uncompressed;
  else if (compression == "lz4")
    ctype = rosbag::compression::LZ4;
  else if (compression == "bz2")
    ctype = rosbag::compression::BZ2;
  else {
    std::fprintf(stderr, "simulate: --compression must be none, lz4 or bz2\n");
    return 2;
  }
  sim::Simulator simulator(cfg);
  std::string err;
  const auto w0 = std::chrono::steady_clock::now();
  if (!simulator.init(&err)) {
    std::fprintf(stderr, "simulate: %s\n", err.c_str());
    return 1;
  }
  ::mkdir(out_dir.c_str(), 0755);
  struct stat st;
  if (::stat(out_dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
    std::fprintf(stderr, "simulate: cannot create output directory '%s'\n", out_dir.c_str());
    return 1;
  }
  const std::string bag_path = out_dir + "/" + cfg.scenario + ".bag";
  const std::string tmp_path = bag_path + ".partial";
  const std::string truth_path = out_dir + "/" + cfg.scenario + "_truth.grid";
  if (!simulator.world().writeTruth(truth_path, &err)) {
    std::fprintf(stderr, "simulate: %s\n", err.c_str());
    return 1;
  }
  rosbag::Bag bag;
  try {
    bag.open(tmp_path, rosbag::bagmode::Write);
    bag.setCompression(ctype);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "simulate: cannot write '%s': %s\n", tmp_path.c_str(), e.what());
    return 1;
  }
  BagSink sink(&bag, t0, truth_scans, driver_only);
  double next_report = 0.0;
  auto progress = [&](double t, double total) {
    if (quiet || (t < next_report && t < total)) return;
    next_report = t + std::max(10.0, 0.05 * total);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    std::fprintf(stderr, "simulate: %5.1f %%  sim %7.1f / %.1f s  (%.1fx real time)\n",
                 total > 0 ? 100.0 * t / total : 100.0, t, total, wall > 0 ? t / wall : 0.0);
  };
  bool ok = false;
  try {
    ok = simulator.run(sink, progress, &err);
    bag.close();
  } catch (const std::exception& e) {
    err = e.what();
    ok = false;
  }
  if (!ok) {
    std::fprintf(stderr, "simulate: %s\n", err.c_str());
    std::remove(tmp_path.c_str());
    return 1;
  }
  if (std::rename(tmp_path.c_str(), bag_path.c_str()) != 0) {
    std::fprintf(stderr, "simulate: cannot rename to '%s'\n", bag_path.c_str());
    return 1;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  struct stat bs, ts;
  ::stat(bag_path.c_str(), &bs);
  ::stat(truth_path.c_str(), &ts);
  const auto& info = simulator.scenario();
  std::printf("scenario: %s\nseed: %llu\nplatform: %s\nsensor: %s\n", cfg.scenario.c_str(),
              static_cast<unsigned long long>(cfg.seed), simulator.platform().name.c_str(),
              simulator.sensor().name.c_str());
  std::printf("bag: %s\nbag_bytes: %lld\ntruth_file: %s\ntruth_bytes: %lld\n", bag_path.c_str(),
              static_cast<long long>(bs.st_size), truth_path.c_str(),
              static_cast<long long>(ts.st_size));
  std::printf("path_length_m: %.1f\nsim_seconds: %.1f\nwall_seconds: %.2f\nsim_speed: %.1f\n",
              info.path_length, simulator.totalDuration(), wall,
              wall > 0 ? simulator.totalDuration() / wall : 0.0);
  std::printf("scans: %ld\n", sink.scans);
  if (info.has_goal) std::printf("goal_x: %.2f\ngoal_y: %.2f\n", info.goal_x, info.goal_y);
  return 0;
}
