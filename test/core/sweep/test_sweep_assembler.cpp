// SweepAssembler: the Hata-Wolf geometry out of the tf chain, sweep segmentation (nodding
// reversal, fixed every N scans / D metres) and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "sweep_test_world.hpp"
#include "vegetation_nav/core/sim/sim_events.hpp"
#include "vegetation_nav/core/sweep/sweep_assembler.hpp"

using namespace vegetation_nav;
using vegetation_nav::sweeptest::World;

namespace {

constexpr double kDeg = M_PI / 180.0;

LaserScan flatScan(double stamp, float range = 5.f, int beams = 181) {
  LaserScan s;
  s.stamp = stamp;
  s.angle_min = -M_PI / 2;
  s.angle_increment = M_PI / (beams - 1);
  s.range_min = 0.05;
  s.range_max = 80.0;
  s.ranges.assign(beams, range);
  s.intensities.assign(beams, 200.f);
  return s;
}

SweepAssemblerConfig fixedConfig(int n) {
  SweepAssemblerConfig c;
  c.mode = "fixed";
  c.scans_per_sweep = n;
  return c;
}

}  // namespace

// Hata & Wolf (2009), eqs. 1-4: laser tilted -10 deg at height H on a robot at (px, py, theta).
// For beam angle alpha and range D the tf chain odom->base_link->tilt_link->laser must give
// d = D cos(10 deg), lz = H - D sin(10 deg) (centre beam) and lx, ly along theta + alpha. The
// paper's eqs. 3-4 write D where the planar distance of a tilted beam is D cos(10 deg)
// (= d for alpha = 0); the exact planar vector is checked for every beam.
TEST(SweepAssemblerGeometry, HataWolfClosedFormsFromTfChain) {
  const double H = 0.42, tilt = -10 * kDeg;
  SweepAssemblerConfig config = fixedConfig(10);
  config.compute_normals = false;
  SweepAssembler assembler(config);
  const Eigen::Isometry3d base_T_tilt = sweeptest::mount(H);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> range(0.5, 20.0);
  Sweep sweep;
  std::vector<LaserScan> scans;
  std::vector<Eigen::Vector3d> robot;  // px, py, theta
  for (int k = 0; k < 10; ++k) {
    const double t = 1.0 + k / 10.0;
    const double theta = 0.3 + 0.05 * k, px = 3.0 + 0.1 * k, py = -2.0 + 0.07 * k;
    Eigen::Isometry3d odom_T_base = Eigen::Isometry3d::Identity();
    odom_T_base.translation() = Eigen::Vector3d(px, py, 0);
    odom_T_base.linear() = Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    LaserScan scan = flatScan(t);
    for (auto& r : scan.ranges) r = static_cast<float>(range(rng));
    const Eigen::Isometry3d T = odom_T_base * base_T_tilt * sim::tiltToLaser(tilt);
    const bool done = assembler.addScan(scan, T, tilt, &sweep);
    EXPECT_EQ(done, k == 9);
    scans.push_back(scan);
    robot.emplace_back(px, py, theta);
  }
  ASSERT_EQ(sweep.scans, 10u);
  ASSERT_EQ(sweep.beams, 181u);
  // Every line carries its stamp and the laser position it was measured from.
  ASSERT_EQ(sweep.rows.size(), 10u);
  for (uint32_t s = 0; s < sweep.scans; ++s) {
    EXPECT_DOUBLE_EQ(sweep.rows[s].stamp, scans[s].stamp);
    const Eigen::Vector3d o =
        Eigen::Vector3d(robot[s].x(), robot[s].y(), 0.0) +
        Eigen::AngleAxisd(robot[s].z(), Eigen::Vector3d::UnitZ()) * base_T_tilt.translation();
    EXPECT_NEAR(sweep.rows[s].origin[0], o.x(), 1e-5);
    EXPECT_NEAR(sweep.rows[s].origin[1], o.y(), 1e-5);
    EXPECT_NEAR(sweep.rows[s].origin[2], o.z(), 1e-5);
  }
  const double c10 = std::cos(10 * kDeg), s10 = std::sin(10 * kDeg);
  for (uint32_t s = 0; s < sweep.scans; ++s) {
    const double px = robot[s].x(), py = robot[s].y(), theta = robot[s].z();
    for (uint32_t b = 0; b < sweep.beams; ++b) {
      const SweepPoint& p = sweep.at(s, b);
      ASSERT_TRUE(p.valid());
      const double D = scans[s].ranges[b];
      const double alpha = scans[s].angle_min + b * scans[s].angle_increment;
      EXPECT_FLOAT_EQ(p.range, static_cast<float>(D));
      EXPECT_EQ(p.scan, s);
      EXPECT_EQ(p.beam, b);
      // Eq. 2 generalised to off-centre beams: the tilt acts on the forward component.
      EXPECT_NEAR(p.z, H - D * std::cos(alpha) * s10, 1e-4);
      // Planar offset: the beam (D cos(alpha) cos 10, D sin(alpha)) rotated by theta.
      const double fx = D * std::cos(alpha) * c10, fy = D * std::sin(alpha);
      EXPECT_NEAR(p.x, px + fx * std::cos(theta) - fy * std::sin(theta), 1e-4);
      EXPECT_NEAR(p.y, py + fx * std::sin(theta) + fy * std::cos(theta), 1e-4);
      if (b == 90) {               // centre beam, alpha = 0: the paper's eqs. 1-4 literally
        const double d = D * c10;  // eq. 1
        EXPECT_NEAR(p.z, H - D * s10, 1e-4);                       // eq. 2
        EXPECT_NEAR(p.x, px + d * std::cos(theta + alpha), 1e-4);  // eq. 3 (with d)
        EXPECT_NEAR(p.y, py + d * std::sin(theta + alpha), 1e-4);  // eq. 4 (with d)
        EXPECT_NEAR(std::hypot(p.x - px, p.y - py), d, 1e-4);
      }
    }
  }
}

TEST(SweepAssemblerGeometry, PerBeamMotionCompensationInterpolatesPose) {
  SweepAssemblerConfig config = fixedConfig(3);
  config.compute_normals = false;
  SweepAssembler assembler(config);
  Sweep sweep;
  for (int k = 0; k < 3; ++k) {
    LaserScan scan = flatScan(1.0 + k * 0.1, 4.f, 3);
    scan.angle_min = 0.0;
    scan.angle_increment = 0.1;
    scan.time_increment = 0.01;
    Eigen::Isometry3d a = Eigen::Isometry3d::Identity(), b = a;
    b.translation() = Eigen::Vector3d(0.2, 0, 0);  // moved 0.2 m during the line
    assembler.addScan(scan, a, b, 0.0, &sweep);
  }
  ASSERT_EQ(sweep.scans, 3u);
  EXPECT_NEAR(sweep.at(0, 0).x, 4.0, 1e-5);                        // beam 0 at begin pose
  EXPECT_NEAR(sweep.at(0, 1).x, 0.1 + 4.0 * std::cos(0.1), 1e-5);  // half way
  EXPECT_NEAR(sweep.at(0, 2).x, 0.2 + 4.0 * std::cos(0.2), 1e-5);  // end pose
}

TEST(SweepAssemblerSegmentation, NoddingEndsSweepAtEachReversal) {
  SweepAssemblerConfig config;
  config.compute_normals = false;
  SweepAssembler assembler(config);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> jitter(-0.002, 0.002);  // below the hysteresis
  const double lo = -30 * kDeg, hi = 50 * kDeg, period = 4.0;
  std::vector<Sweep> sweeps;
  std::vector<std::vector<double>> tilts;  // per emitted sweep, the tilts fed in order
  std::vector<double> all_tilts;
  Sweep sweep;
  const int n = static_cast<int>(3.2 * period * 75);
  for (int k = 0; k < n; ++k) {
    const double t = k / 75.0;
    const double tilt = sweeptest::nodTilt(t, lo, hi, period) + jitter(rng);
    all_tilts.push_back(tilt);
    if (assembler.addScan(flatScan(t), sim::tiltToLaser(tilt), tilt, &sweep)) {
      sweeps.push_back(sweep);
    }
  }
  // 3.2 periods starting at the top: reversals at 0.5, 1.0, ..., 3.0 periods -> 6 sweeps.
  ASSERT_EQ(sweeps.size(), 6u);
  EXPECT_EQ(assembler.stats().sweeps_emitted, 6u);
  size_t first = 0;
  for (size_t i = 0; i < sweeps.size(); ++i) {
    const Sweep& s = sweeps[i];
    // Each sweep covers one half period (150 lines) within a couple of lines.
    EXPECT_NEAR(static_cast<double>(s.scans), 150.0, 3.0) << "sweep " << i;
    const size_t idx0 = static_cast<size_t>(std::lround(s.stamp_begin * 75));
    EXPECT_EQ(idx0, first) << "sweeps must tile the scan stream without gaps or overlap";
    first = idx0 + s.scans;
    // The sweep spans the whole nodding range and the line of its end is an extreme.
    const double tb = all_tilts[idx0], te = all_tilts[idx0 + s.scans - 1];
    EXPECT_GT(std::fabs(te - tb), (hi - lo) - 2 * kDeg) << "sweep " << i;
    EXPECT_TRUE(std::fabs(te - hi) < 1.5 * kDeg || std::fabs(te - lo) < 1.5 * kDeg);
  }
  Sweep rest;
  EXPECT_TRUE(assembler.flush(&rest));
  EXPECT_EQ(first + rest.scans, static_cast<size_t>(n));
}

TEST(SweepAssemblerSegmentation, NoddingIgnoresTiltNoiseBelowHysteresis) {
  SweepAssemblerConfig config;
  config.compute_normals = false;
  config.tilt_hysteresis = 0.01;
  SweepAssembler assembler(config);
  Sweep sweep;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> jitter(-0.004, 0.004);
  int emitted = 0;
  for (int k = 0; k < 100; ++k) {  // a slow monotonic descent with noisy encoder readings
    const double tilt = 0.5 - 0.002 * k + jitter(rng);
    emitted += assembler.addScan(flatScan(k / 75.0), sim::tiltToLaser(tilt), tilt, &sweep);
  }
  EXPECT_EQ(emitted, 0);
  EXPECT_EQ(assembler.pendingScans(), 100u);
}

TEST(SweepAssemblerSegmentation, FixedModeEveryNScans) {
  SweepAssembler assembler(fixedConfig(20));
  Sweep sweep;
  int emitted = 0;
  for (int k = 0; k < 100; ++k) {
    const bool done =
        assembler.addScan(flatScan(k / 75.0), Eigen::Isometry3d::Identity(), 0.0, &sweep);
    EXPECT_EQ(done, (k + 1) % 20 == 0) << k;
    if (done) {
      ++emitted;
      EXPECT_EQ(sweep.scans, 20u);
      EXPECT_DOUBLE_EQ(sweep.stamp_begin, (k - 19) / 75.0);
    }
  }
  EXPECT_EQ(emitted, 5);
}

TEST(SweepAssemblerSegmentation, FixedModeEveryDMetres) {
  SweepAssemblerConfig config = fixedConfig(0);
  config.distance_per_sweep = 1.0;
  config.compute_normals = false;
  SweepAssembler assembler(config);
  Sweep sweep;
  std::vector<uint32_t> sizes;
  for (int k = 0; k < 400; ++k) {
    const double t = k / 75.0;
    // 0.75 m/s -> 1 cm per line -> a sweep every 100 lines (1.0 m).
    Eigen::Isometry3d pose =
        sweeptest::basePose(t, 0.75) * sweeptest::mount(0.5) * sim::tiltToLaser(-10 * kDeg);
    if (assembler.addScan(flatScan(t), pose, -10 * kDeg, &sweep)) sizes.push_back(sweep.scans);
  }
  ASSERT_EQ(sizes.size(), 3u);  // 399 cm travelled: at 100, 200, 300 cm (floating error +-1)
  for (uint32_t s : sizes) EXPECT_NEAR(s, 101.0, 1.0);
}

TEST(SweepAssemblerSegmentation, GapEndsSweepAndMaxLengthForcesOne) {
  SweepAssemblerConfig config = fixedConfig(1000);
  config.compute_normals = false;
  config.max_scans_per_sweep = 1000;
  config.max_scan_gap = 0.5;
  SweepAssembler assembler(config);
  Sweep sweep;
  for (int k = 0; k < 10; ++k)
    EXPECT_FALSE(assembler.addScan(flatScan(k / 75.0), Eigen::Isometry3d::Identity(), 0, &sweep));
  EXPECT_TRUE(assembler.addScan(flatScan(5.0), Eigen::Isometry3d::Identity(), 0, &sweep));
  EXPECT_EQ(sweep.scans, 10u);
  EXPECT_EQ(assembler.stats().sweeps_cut_by_gap, 1u);
  EXPECT_EQ(assembler.pendingScans(), 1u);

  SweepAssemblerConfig nod;
  nod.compute_normals = false;
  nod.max_scans_per_sweep = 50;
  SweepAssembler stalled(nod);
  int emitted = 0;
  for (int k = 0; k < 120; ++k)  // the tilt unit is stuck: no reversal ever
    emitted += stalled.addScan(flatScan(k / 75.0), Eigen::Isometry3d::Identity(), 0.1, &sweep);
  EXPECT_EQ(emitted, 2);
  EXPECT_EQ(stalled.stats().sweeps_forced, 2u);
}

TEST(SweepAssemblerBadInput, RejectsMalformedScansWithCounters) {
  SweepAssembler assembler(fixedConfig(3));
  Sweep sweep;
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  LaserScan s = flatScan(1.0);
  s.intensities.pop_back();
  EXPECT_FALSE(assembler.addScan(s, I, 0, &sweep));
  EXPECT_EQ(assembler.stats().scans_size_mismatch, 1u);
  s = flatScan(1.1);
  s.intensities.clear();  // required by default: a driver without remission
  EXPECT_FALSE(assembler.addScan(s, I, 0, &sweep));
  EXPECT_EQ(assembler.stats().scans_size_mismatch, 1u);
  EXPECT_EQ(assembler.stats().scans_no_intensities, 1u);
  s = flatScan(1.2);
  s.ranges.clear();
  s.intensities.clear();
  EXPECT_FALSE(assembler.addScan(s, I, 0, &sweep));
  EXPECT_EQ(assembler.stats().scans_empty, 1u);
  s = flatScan(1.3);
  s.angle_increment = 0.0;
  EXPECT_FALSE(assembler.addScan(s, I, 0, &sweep));
  s.angle_increment = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(assembler.addScan(s, I, 0, &sweep));
  EXPECT_EQ(assembler.stats().scans_bad_increment, 2u);
  s = flatScan(1.4);
  Eigen::Isometry3d bad = I;
  bad.translation().x() = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(assembler.addScan(s, bad, 0, &sweep));
  EXPECT_FALSE(assembler.addScan(s, I, std::numeric_limits<double>::quiet_NaN(), &sweep));
  EXPECT_EQ(assembler.stats().scans_bad_pose, 2u);
  EXPECT_EQ(assembler.stats().scans_accepted, 0u);
  EXPECT_EQ(assembler.pendingScans(), 0u);
  EXPECT_EQ(assembler.stats().scans_received, 7u);
}

TEST(SweepAssemblerBadInput, DropsInvalidAndOutOfRangeBeams) {
  SweepAssemblerConfig config = fixedConfig(3);
  config.min_range = 0.2;
  config.max_range = 10.0;
  SweepAssembler assembler(config);
  Sweep sweep;
  for (int k = 0; k < 3; ++k) {
    LaserScan s = flatScan(k * 0.1, 5.f, 8);
    s.ranges[0] = std::numeric_limits<float>::quiet_NaN();
    s.ranges[1] = std::numeric_limits<float>::infinity();
    s.ranges[2] = 0.f;
    s.ranges[3] = -1.f;
    s.ranges[4] = 0.1f;  // below min_range
    s.ranges[5] = 12.f;  // beyond max_range (far points within it are kept)
    s.ranges[6] = 9.9f;
    assembler.addScan(s, Eigen::Isometry3d::Identity(), 0, &sweep);
  }
  ASSERT_EQ(sweep.scans, 3u);
  EXPECT_EQ(assembler.stats().beams_invalid, 12u);
  EXPECT_EQ(assembler.stats().beams_out_of_range, 6u);
  EXPECT_EQ(assembler.stats().points_valid, 6u);
  for (uint32_t s = 0; s < 3; ++s) {
    for (uint32_t b = 0; b < 6; ++b) {
      EXPECT_FALSE(sweep.at(s, b).valid());
      EXPECT_TRUE(std::isnan(sweep.at(s, b).range));
    }
    EXPECT_TRUE(sweep.at(s, 6).valid());
    EXPECT_FLOAT_EQ(sweep.at(s, 6).range, 9.9f);
    EXPECT_FLOAT_EQ(sweep.at(s, 6).remission, 200.f);
  }
}

TEST(SweepAssemblerBadInput, TimeBackwardsResetsAndDuplicatesAreDropped) {
  SweepAssembler assembler(fixedConfig(5));
  Sweep sweep;
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  for (int k = 0; k < 3; ++k) assembler.addScan(flatScan(10.0 + k * 0.1), I, 0, &sweep);
  EXPECT_FALSE(assembler.addScan(flatScan(10.2), I, 0, &sweep));  // duplicate stamp
  EXPECT_EQ(assembler.stats().scans_duplicate_stamp, 1u);
  EXPECT_EQ(assembler.pendingScans(), 3u);
  // Bag loop: back to t = 1. The three lines of the old timeline must not mix in.
  EXPECT_FALSE(assembler.addScan(flatScan(1.0), I, 0, &sweep));
  EXPECT_EQ(assembler.stats().time_backwards, 1u);
  EXPECT_EQ(assembler.pendingScans(), 1u);
  bool done = false;
  for (int k = 1; k < 5; ++k) done = assembler.addScan(flatScan(1.0 + k * 0.1), I, 0, &sweep);
  ASSERT_TRUE(done);
  EXPECT_EQ(sweep.scans, 5u);
  EXPECT_DOUBLE_EQ(sweep.stamp_begin, 1.0);
}

TEST(SweepAssemblerBadInput, BeamCountChangeEndsSweepAndInvalidConfigThrows) {
  SweepAssembler assembler(fixedConfig(10));
  Sweep sweep;
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  for (int k = 0; k < 4; ++k) assembler.addScan(flatScan(k * 0.1), I, 0, &sweep);
  EXPECT_TRUE(assembler.addScan(flatScan(0.4, 5.f, 361), I, 0, &sweep));
  EXPECT_EQ(sweep.scans, 4u);
  EXPECT_EQ(sweep.beams, 181u);
  EXPECT_EQ(assembler.stats().beam_count_changes, 1u);

  SweepAssemblerConfig bad;
  bad.mode = "wobble";
  std::string why;
  EXPECT_FALSE(bad.validate(&why));
  EXPECT_NE(why.find("mode"), std::string::npos);
  EXPECT_THROW(SweepAssembler{bad}, std::invalid_argument);
  bad = fixedConfig(0);
  EXPECT_FALSE(bad.validate(&why));
  bad = SweepAssemblerConfig();
  bad.normals.min_neighbors = 1;
  EXPECT_FALSE(bad.validate(&why));
  EXPECT_TRUE(SweepAssemblerConfig().validate(&why));
}
