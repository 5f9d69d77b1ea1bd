// PoseHistory: the in-memory map -> odom buffer of evaluate_navigation (interpolation as tf
// does it, the attitude rate that gates scan lines posed during a kerb climb, time jumps).
#include <gtest/gtest.h>

#include <cmath>

#include "vegetation_nav/core/datasets/pose_history.hpp"

using namespace vegetation_nav;

namespace {
Eigen::Isometry3d pitched(double x, double pitch_deg) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, 0, 0);
  T.linear() = Eigen::AngleAxisd(pitch_deg * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  return T;
}
double pitchDeg(const Eigen::Isometry3d& T) {
  return std::atan2(-T.linear()(2, 0), T.linear()(0, 0)) * 180.0 / M_PI;
}
}  // namespace

TEST(PoseHistory, InterpolatesAndMeasuresTheAttitudeRate) {
  PoseHistory h;
  PoseLookup l;
  EXPECT_FALSE(h.lookup(0.0, &l));  // nothing yet: tf would wait
  h.add(0.0, pitched(0.0, 0.0));
  h.add(0.1, pitched(0.1, 0.0));
  h.add(0.2, pitched(0.2, 15.0));  // the front wheels climb a 12 cm kerb
  h.add(0.3, pitched(0.3, 15.0));
  ASSERT_TRUE(h.lookup(0.05, &l));
  EXPECT_NEAR(l.pose.translation().x(), 0.05, 1e-9);
  EXPECT_NEAR(l.attitude_rate_deg_s, 0.0, 1e-6);
  ASSERT_TRUE(h.lookup(0.15, &l));
  EXPECT_NEAR(pitchDeg(l.pose), 7.5, 1e-6);
  EXPECT_NEAR(l.attitude_rate_deg_s, 150.0, 1e-6);
  ASSERT_TRUE(h.lookup(0.25, &l));
  EXPECT_NEAR(l.attitude_rate_deg_s, 0.0, 1e-6);
  // before the oldest sample: the oldest pose; past the newest: wait (as tf does)
  ASSERT_TRUE(h.lookup(-1.0, &l));
  EXPECT_NEAR(l.pose.translation().x(), 0.0, 1e-9);
  ASSERT_TRUE(h.lookup(0.3, &l));
  EXPECT_NEAR(l.pose.translation().x(), 0.3, 1e-9);
  EXPECT_FALSE(h.lookup(0.31, &l));
  EXPECT_FALSE(h.lookup(std::nan(""), &l));
  // with extrapolation allowed: the newest pose up to that far
  PoseHistory e(10.0, 1.0);
  e.add(0.0, pitched(0.0, 0.0));
  e.add(0.1, pitched(0.1, 0.0));
  ASSERT_TRUE(e.lookup(0.8, &l));
  EXPECT_NEAR(l.pose.translation().x(), 0.1, 1e-9);
  EXPECT_FALSE(e.lookup(1.5, &l));
}

TEST(PoseHistory, KeepsAWindowAndRestartsOnATimeJump) {
  PoseHistory h(1.0);
  for (int i = 0; i <= 50; ++i) h.add(0.1 * i, pitched(0.1 * i, 0.0));
  EXPECT_LE(h.size(), 13u);  // 1 s at 10 Hz, plus the bracketing sample
  EXPECT_NEAR(h.newestStamp(), 5.0, 1e-9);
  h.add(std::nan(""), pitched(9, 0));  // ignored
  EXPECT_NEAR(h.newestStamp(), 5.0, 1e-9);
  h.add(1.0, pitched(7.0, 0.0));  // the bag looped
  EXPECT_EQ(h.timeJumps(), 1u);
  EXPECT_EQ(h.size(), 1u);
  PoseLookup l;
  ASSERT_TRUE(h.lookup(1.0, &l));
  EXPECT_NEAR(l.pose.translation().x(), 7.0, 1e-9);
}
