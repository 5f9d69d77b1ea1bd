// LiveSimulator: commanded (v, w) drive the platform to the expected pose, the streams come at
// their rates in stamp order, and the same commands at the same sim times give identical
// streams however the caller steps.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "vegetation_nav/core/sim/live_simulator.hpp"

using namespace vegetation_nav;
using namespace vegetation_nav::sim;

namespace {

struct RecordingSink : public SimSink {
  uint64_t hash = 1469598103934665603ull;
  int platform = 0, scans = 0, imu = 0, odom = 0, joint = 0, loc = 0, terrain = 0;
  double last_stamp = -1.0;
  bool ordered = true;
  SimLocalization last_loc;
  SimOdom last_odom;

  void mix(const void* p, size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (size_t i = 0; i < n; ++i) hash = (hash ^ b[i]) * 1099511628211ull;
  }
  void mixD(double d) { mix(&d, sizeof d); }
  void stamp(double t) {
    if (t < last_stamp - 1e-12) ordered = false;
    last_stamp = t;
    mixD(t);
  }
  void onPlatform(const SimPlatformInfo&) override { ++platform; }
  void onScan(const SimScan& s) override {
    ++scans;
    stamp(s.scan.stamp);
    mix(s.scan.ranges.data(), s.scan.ranges.size() * sizeof(float));
    mix(s.scan.intensities.data(), s.scan.intensities.size() * sizeof(float));
  }
  void onImu(const SimImu& m) override {
    ++imu;
    stamp(m.stamp);
    mix(m.linear_acceleration.data(), 3 * sizeof(double));
    mix(m.angular_velocity.data(), 3 * sizeof(double));
  }
  void onOdom(const SimOdom& o) override {
    ++odom;
    stamp(o.stamp);
    mix(o.odom_T_base.matrix().data(), 16 * sizeof(double));
    last_odom = o;
  }
  void onJoint(const SimJoint& j) override {
    ++joint;
    stamp(j.stamp);
    mixD(j.tilt);
  }
  void onLocalization(const SimLocalization& l) override {
    ++loc;
    stamp(l.stamp);
    mix(l.map_T_odom.matrix().data(), 16 * sizeof(double));
    last_loc = l;
  }
  void onTruthTerrain(double t, Material m) override {
    ++terrain;
    mixD(t);
    mix(&m, sizeof m);
  }
};

SimConfig navConfig(bool laser) {
  SimConfig c;
  c.scenario = "navigation";
  c.seed = 3;
  c.laser = laser;
  return c;
}

double yawOf(const Eigen::Isometry3d& t) { return std::atan2(t.linear()(1, 0), t.linear()(0, 0)); }

}  // namespace

TEST(LiveSimulator, KnownCommandsReachTheExpectedPose) {
  RecordingSink sink;
  LiveSimulator live(navConfig(false), sink);
  live.setStartPose(0.0, -2.0, M_PI / 2);  // on the west street, heading north
  std::string err;
  ASSERT_TRUE(live.init(&err)) << err;
  EXPECT_EQ(sink.platform, 1);
  EXPECT_EQ(live.time(), 0.0);
  EXPECT_EQ(live.platform().name, "powerbot");
  // 10 s at 0.5 m/s, stop, then 0.5 rad/s for pi s, stop. The acceleration ramps are
  // symmetric, so the distance is exactly 5 m and the turn exactly pi/2.
  live.setCommand(0.5, 0.0);
  ASSERT_TRUE(live.runUntil(10.0));
  EXPECT_NEAR(live.time(), 10.0, 1e-9);
  EXPECT_NEAR(live.truth().v, 0.5, 1e-9);
  live.setCommand(0.0, 0.0);
  ASSERT_TRUE(live.runUntil(12.0));
  EXPECT_NEAR(live.truth().v, 0.0, 1e-9);
  live.setCommand(0.0, 0.5);
  ASSERT_TRUE(live.runUntil(12.0 + M_PI));
  live.setCommand(0.0, 0.0);
  ASSERT_TRUE(live.runUntil(16.0));
  const LiveState s = live.truth();
  EXPECT_NEAR(s.t, 16.0, 1e-9);
  EXPECT_NEAR(s.x, 0.0, 2e-3);
  EXPECT_NEAR(s.y, 3.0, 3e-3);
  EXPECT_NEAR(std::remainder(s.yaw - M_PI, 2 * M_PI), 0.0, 2e-3);
  EXPECT_NEAR(s.v, 0.0, 1e-9);
  EXPECT_NEAR(s.w, 0.0, 1e-9);
  // the emitted truth agrees; odometry saw about the same motion (it drifts by design)
  const Eigen::Isometry3d& tb = sink.last_loc.map_T_base_true;
  EXPECT_NEAR(tb.translation().x(), 0.0, 0.01);
  EXPECT_NEAR(tb.translation().y(), 3.0, 0.01);
  const Eigen::Vector3d od = sink.last_odom.odom_T_base.translation();
  EXPECT_NEAR(od.norm(), 5.0, 0.3);
  EXPECT_NEAR(std::remainder(yawOf(sink.last_odom.odom_T_base) - M_PI / 2, 2 * M_PI), 0.0, 0.1);
  // commands beyond the platform's limits are clamped, non-finite ones stop it
  live.setCommand(99.0, 0.0);
  ASSERT_TRUE(live.runUntil(22.0));
  EXPECT_NEAR(live.truth().v, live.platform().max_speed, 1e-9);
  live.setCommand(NAN, INFINITY);
  ASSERT_TRUE(live.runUntil(26.0));
  EXPECT_NEAR(live.truth().v, 0.0, 1e-9);
  EXPECT_NEAR(live.truth().w, 0.0, 1e-9);
  // time does not go back
  ASSERT_TRUE(live.runUntil(1.0));
  EXPECT_NEAR(live.time(), 26.0, 1e-9);
}

TEST(LiveSimulator, StreamsComeAtTheirRatesInStampOrder) {
  RecordingSink sink;
  const SimConfig cfg = navConfig(true);
  LiveSimulator live(cfg, sink);
  std::string err;
  ASSERT_TRUE(live.init(&err)) << err;
  live.setCommand(0.6, 0.1);
  for (int k = 1; k <= 20; ++k) ASSERT_TRUE(live.runUntil(0.1 * k));
  EXPECT_TRUE(sink.ordered);
  // delivered: everything stamped up to 2.0 s - latency
  const double span = 2.0 - LiveSimulator::latency();
  auto expect = [&](int n, double rate, const char* what) {
    EXPECT_NEAR(n, span * rate, 2.0) << what;
  };
  expect(sink.scans, live.sensor().scan_rate_hz, "scans");
  expect(sink.imu, cfg.imu_rate, "imu");
  expect(sink.odom, cfg.odom_rate, "odom");
  expect(sink.joint, cfg.joint_rate, "joint");
  expect(sink.loc, cfg.localization_rate, "localization");
  EXPECT_EQ(sink.terrain, sink.imu);
  EXPECT_GT(live.truth().v, 0.5);
}

TEST(LiveSimulator, SameCommandsSameStreamsWhateverTheStepping) {
  auto drive = [](const std::vector<double>& steps_a, const std::vector<double>& steps_b) {
    RecordingSink sink;
    LiveSimulator live(navConfig(true), sink);
    std::string err;
    EXPECT_TRUE(live.init(&err)) << err;
    live.setCommand(0.8, 0.0);
    for (double t : steps_a) live.runUntil(t);
    live.setCommand(0.4, -0.3);  // at exactly 1.0 s in both runs
    for (double t : steps_b) live.runUntil(t);
    return sink;
  };
  const RecordingSink a = drive({1.0}, {2.5});
  const RecordingSink b = drive({0.25, 0.5, 0.75, 1.0}, {1.3, 1.6, 1.9, 2.2, 2.5});
  EXPECT_GT(a.scans, 100);
  EXPECT_EQ(a.scans, b.scans);
  EXPECT_EQ(a.imu, b.imu);
  EXPECT_EQ(a.hash, b.hash);
  // a different command changes the streams (the hash sees the motion)
  RecordingSink sink;
  LiveSimulator live(navConfig(true), sink);
  ASSERT_TRUE(live.init(nullptr));
  live.setCommand(0.8, 0.0);
  live.runUntil(1.0);
  live.setCommand(0.4, 0.3);
  live.runUntil(2.5);
  EXPECT_NE(sink.hash, a.hash);
}

TEST(LiveSimulator, BadConfigAndUninitialisedUse) {
  RecordingSink sink;
  SimConfig c = navConfig(false);
  c.scenario = "nowhere";
  LiveSimulator live(c, sink);
  EXPECT_FALSE(live.runUntil(1.0));
  std::string err;
  EXPECT_FALSE(live.init(&err));
  EXPECT_NE(err.find("unknown scenario"), std::string::npos) << err;
  LiveSimulator nan_start(navConfig(false), sink);
  nan_start.setStartPose(NAN, 0, 0);
  EXPECT_FALSE(nan_start.init(&err));
  EXPECT_NE(err.find("finite"), std::string::npos) << err;
}
