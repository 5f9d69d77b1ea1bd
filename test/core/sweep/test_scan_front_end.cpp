// The shared scan front end: tilt from the pose (tf) or from the joint (interpolated, with a
// gap limit), fixed mode needs no tilt, time going backwards drops the sweep in progress.
#include <gtest/gtest.h>

#include <cmath>

#include "vegetation_nav/core/sim/sim_events.hpp"
#include "vegetation_nav/core/sweep/scan_front_end.hpp"

using namespace vegetation_nav;

namespace {

constexpr double kDeg = M_PI / 180.0;

PosedScan line(double stamp, double tilt, bool with_base = true) {
  PosedScan p;
  p.scan.stamp = stamp;
  p.scan.angle_min = -M_PI / 2;
  p.scan.angle_increment = M_PI / 180;
  p.scan.range_min = 0.05;
  p.scan.range_max = 80;
  p.scan.ranges.assign(181, 3.f);
  p.scan.intensities.assign(181, 100.f);
  Eigen::Isometry3d mount = Eigen::Isometry3d::Identity();
  mount.translation() = Eigen::Vector3d(0.1, 0, 0.5);
  p.base_T_laser = mount * sim::tiltToLaser(tilt);
  p.have_base = with_base;
  p.fixed_T_laser_begin = p.base_T_laser;
  return p;
}

/// Nodding 50 -> -30 -> 50 deg in `n` lines per half cycle.
double nod(int k, int n) {
  const int phase = k % (2 * n);
  const double f = phase < n ? double(phase) / n : 1.0 - double(phase - n) / n;
  return (50.0 - 80.0 * f) * kDeg;
}

}  // namespace

TEST(ScanFrontEnd, TiltFromPoseSegmentsNodding) {
  ScanFrontEndConfig c;
  c.assembler.compute_normals = false;
  ScanFrontEnd f(c);
  EXPECT_NEAR(ScanFrontEnd::tiltFromPose(line(0, -20 * kDeg).base_T_laser), -20 * kDeg, 1e-12);
  int sweeps = 0;
  Sweep s;
  for (int k = 0; k < 200; ++k) sweeps += f.addScan(line(0.02 * k, nod(k, 50)), &s);
  EXPECT_EQ(sweeps, 3);  // reversals at lines 50, 100, 150
  EXPECT_EQ(f.stats().scans, 200u);
}

TEST(ScanFrontEnd, TiltFromJointInterpolatesAndCountsGaps) {
  ScanFrontEndConfig c;
  c.assembler.compute_normals = false;
  c.tilt_source = "joint";
  ScanFrontEnd f(c);
  int sweeps = 0;
  Sweep s;
  for (int k = 0; k < 200; ++k) {
    // Joint at half the scan rate, offset: the tilt at a scan is interpolated.
    if (k % 2 == 0) f.addJointTilt(0.02 * k + 0.01, nod(k, 50));
    if (k > 0) sweeps += f.addScan(line(0.02 * k, 0.0, /*with_base=*/false), &s);
  }
  EXPECT_EQ(sweeps, 3);
  EXPECT_EQ(f.stats().scans_no_tilt, 0u);
  // No joint sample near the stamp: the line cannot be segmented, counted, not guessed.
  EXPECT_FALSE(f.addScan(line(100.0, 0.0, false), &s));
  EXPECT_EQ(f.stats().scans_no_tilt, 1u);
  f.addJointTilt(std::nan(""), 0.0);
  EXPECT_EQ(f.stats().joint_rejected, 1u);
}

TEST(ScanFrontEnd, FixedModeNeedsNoTiltAndTimeJumpResets) {
  ScanFrontEndConfig c;
  c.assembler.mode = "fixed";
  c.assembler.scans_per_sweep = 10;
  c.assembler.compute_normals = false;
  c.tilt_source = "joint";  // never fed: fixed mode must not care
  ScanFrontEnd f(c);
  Sweep s;
  for (int k = 0; k < 7; ++k) EXPECT_FALSE(f.addScan(line(5.0 + 0.02 * k, 0, false), &s));
  EXPECT_EQ(f.assembler().pendingScans(), 7u);
  // A bag loop: the 7 lines belong to another time and are dropped.
  EXPECT_FALSE(f.addScan(line(1.0, 0, false), &s));
  EXPECT_EQ(f.stats().time_jumps, 1u);
  EXPECT_EQ(f.assembler().pendingScans(), 1u);
  bool done = false;
  for (int k = 1; k < 10; ++k) done = f.addScan(line(1.0 + 0.02 * k, 0, false), &s);
  EXPECT_TRUE(done);
  EXPECT_EQ(s.scans, 10u);
  EXPECT_DOUBLE_EQ(s.rows.front().stamp, 1.0);
}

TEST(ScanFrontEnd, InvalidConfigThrows) {
  ScanFrontEndConfig c;
  c.tilt_source = "magic";
  EXPECT_THROW(ScanFrontEnd f(c), std::invalid_argument);
}
