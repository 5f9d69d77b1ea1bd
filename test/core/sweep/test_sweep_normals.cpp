// Normals and incidence angles on synthetic scenes with analytic truth: planes, a curb, the
// nodding and fixed-tilt sampling patterns, and degenerate input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>

#include "sweep_test_world.hpp"
#include "vegetation_nav/core/sim/sim_events.hpp"
#include "vegetation_nav/core/sweep/normals.hpp"
#include "vegetation_nav/core/sweep/sweep_assembler.hpp"

using namespace vegetation_nav;
using vegetation_nav::sweeptest::World;

namespace {
constexpr double kDeg = M_PI / 180.0;

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// An organized sweep of scans x beams points at point(s, b), all measured at `range`.
template <typename PointFn>
Sweep gridSweep(uint32_t scans, uint32_t beams, float range, PointFn point) {
  Sweep sweep;
  sweep.scans = scans;
  sweep.beams = beams;
  sweep.points.resize(static_cast<size_t>(scans) * beams);
  for (uint32_t s = 0; s < scans; ++s)
    for (uint32_t b = 0; b < beams; ++b) {
      const Eigen::Vector3f p = point(s, b);
      SweepPoint& q = sweep.at(s, b);
      q.x = p.x(), q.y = p.y(), q.z = p.z();
      q.range = range;
    }
  return sweep;
}

struct SimRun {
  std::vector<Sweep> sweeps;
  // Truth incidence per emitted sweep point (row-major like the sweep).
  std::vector<std::vector<float>> truth;
  SweepAssemblerStats stats;
};

// Feeds `n` scans of a laser on a base moving at v [m/s]; tilt(t) from `tilt_of`.
template <typename TiltFn>
SimRun simulate(const World& world, const SweepAssemblerConfig& config, int n, double v,
                double height, TiltFn tilt_of, double noise, unsigned seed, double yaw = 0.0) {
  SweepAssembler assembler(config);
  std::mt19937 rng(seed);
  SimRun run;
  std::vector<std::vector<float>> pending;  // truth of the lines not yet in a sweep
  Sweep sweep;
  auto take = [&](const Sweep& s) {
    std::vector<float> t;
    for (uint32_t i = 0; i < s.scans; ++i) t.insert(t.end(), pending[i].begin(), pending[i].end());
    pending.erase(pending.begin(), pending.begin() + s.scans);
    run.sweeps.push_back(s);
    run.truth.push_back(t);
  };
  for (int k = 0; k < n; ++k) {
    const double t = k / 75.0, tilt = tilt_of(t);
    const Eigen::Isometry3d T =
        sweeptest::basePose(t, v, yaw) * sweeptest::mount(height) * sim::tiltToLaser(tilt);
    std::vector<float> truth;
    LaserScan scan = sweeptest::castScan(world, T, t, noise, &rng, &truth);
    pending.push_back(truth);
    if (assembler.addScan(scan, T, tilt, &sweep)) take(sweep);
    EXPECT_EQ(pending.size(), assembler.pendingScans());
  }
  if (assembler.flush(&sweep)) take(sweep);
  run.stats = assembler.stats();
  return run;
}

// Incidence errors [deg] of points with both an estimate and a truth; filter(point) selects.
template <typename Filter>
std::vector<double> errors(const SimRun& run, Filter filter, size_t* missing = nullptr) {
  std::vector<double> e;
  for (size_t k = 0; k < run.sweeps.size(); ++k) {
    const Sweep& s = run.sweeps[k];
    for (size_t i = 0; i < s.points.size(); ++i) {
      const SweepPoint& p = s.points[i];
      if (!p.valid() || !filter(p) || std::isnan(run.truth[k][i])) continue;
      if (std::isnan(p.incidence)) {
        if (missing) ++*missing;
        continue;
      }
      e.push_back(std::fabs(p.incidence - run.truth[k][i]) / kDeg);
    }
  }
  return e;
}

}  // namespace

TEST(Normals, ExactOnNoiseFreeOrganizedPlane) {
  const Eigen::Vector3f n_true = Eigen::Vector3f(0.3f, -0.2f, 0.9f).normalized();
  const Eigen::Vector3f u = n_true.unitOrthogonal(), w = n_true.cross(u);
  Sweep sweep = gridSweep(20, 30, 3.f, [&](uint32_t s, uint32_t b) {
    return Eigen::Vector3f(Eigen::Vector3f(1, 2, -1) + 0.04f * b * u + 0.07f * s * w);
  });
  // Sensor on the +normal side.
  std::vector<Eigen::Vector3f> origins(20, Eigen::Vector3f(1, 2, -1) + 5.f * n_true);
  std::vector<Eigen::Vector3f> normals;
  NormalConfig config;
  NormalStats stats;
  estimateNormals(sweep, origins, {}, config, &normals, &stats);
  EXPECT_EQ(stats.estimated, 600u);
  for (const auto& n : normals) {
    ASSERT_FALSE(std::isnan(n.x()));
    EXPECT_GT(n.dot(n_true), 0.99999f);  // oriented towards the sensor
  }
  computeIncidence(origins, normals, &sweep);
  // The point right under the sensor is hit at normal incidence.
  for (const auto& p : sweep.points) {
    const Eigen::Vector3f beam = Eigen::Vector3f(p.x, p.y, p.z) - origins[0];
    const float expect = std::acos(std::fabs(beam.normalized().dot(n_true)));
    EXPECT_NEAR(p.incidence, expect, 1e-3);
    EXPECT_GE(p.incidence, 0.f);
    EXPECT_LE(p.incidence, static_cast<float>(M_PI / 2));
  }
}

TEST(Normals, NoddingOverFlatGroundWithRangeNoise) {
  World world;
  SweepAssemblerConfig config;  // nodding, defaults
  const SimRun run = simulate(
      world, config, 2 * 300, 0.3, 0.6,
      [](double t) { return sweeptest::nodTilt(t, -30 * kDeg, 50 * kDeg, 4.0); }, 0.01, 7);
  ASSERT_GE(run.sweeps.size(), 3u);
  size_t missing = 0;
  const auto e = errors(
      run, [](const SweepPoint& p) { return p.range < 10.f; }, &missing);
  ASSERT_GT(e.size(), 5000u);
  EXPECT_LT(median(e), 3.0) << "flat ground, 1 cm range noise";
  std::cout << "nodding flat median error [deg]: " << median(e) << " of " << e.size() << "\n";
  EXPECT_LT(static_cast<double>(missing), 0.05 * e.size());
}

TEST(Normals, FixedTiltOnMovingRobotUsesAutoStride) {
  World world;
  SweepAssemblerConfig config;
  config.mode = "fixed";
  config.scans_per_sweep = 75;
  const SimRun run = simulate(
      world, config, 300, 0.5, 0.42, [](double) { return -10 * kDeg; }, 0.01, 9);
  ASSERT_EQ(run.sweeps.size(), 4u);
  // Lines ~7 mm apart vs beams ~4 cm apart on the ground: the stride must open the window.
  EXPECT_GE(run.stats.normals.scan_stride_used, 3);
  const auto e = errors(run, [](const SweepPoint&) { return true; });
  ASSERT_GT(e.size(), 10000u);
  EXPECT_LT(median(e), 3.0);
  std::cout << "fixed-tilt flat median error [deg]: " << median(e) << " stride "
            << run.stats.normals.scan_stride_used << "\n";

  // Without the stride, 1 cm noise across 7 mm lines swamps the across-line direction.
  config.normals.scan_stride = 1;
  config.normals.min_out_of_plane = 0.0;  // else most of these fits are refused outright
  const SimRun narrow = simulate(
      world, config, 300, 0.5, 0.42, [](double) { return -10 * kDeg; }, 0.01, 9);
  const auto e1 = errors(narrow, [](const SweepPoint&) { return true; });
  ASSERT_GT(e1.size(), 1000u);
  EXPECT_GT(median(e1), 2 * median(e));
  std::cout << "fixed-tilt stride 1: " << median(e1) << "\n";
}

TEST(Normals, CurbFaceAndTopSeparated) {
  World world;
  world.curb_x = 2.5;
  world.curb_height = 0.14;
  SweepAssemblerConfig config;
  const SimRun run = simulate(
      world, config, 300, 0.0, 0.6,
      [](double t) { return sweeptest::nodTilt(t, -30 * kDeg, 50 * kDeg, 4.0); }, 0.005, 11);
  ASSERT_GE(run.sweeps.size(), 1u);
  // Points away from the curb edges (5 cm) on the face, the top and the ground below.
  const auto face = errors(run, [&](const SweepPoint& p) {
    return std::fabs(p.x - world.curb_x) < 0.01 && p.z > 0.04 && p.z < world.curb_height - 0.04;
  });
  const auto flat = errors(run, [&](const SweepPoint& p) {
    return std::fabs(p.x - world.curb_x) > 0.1 && p.range < 6.f;
  });
  ASSERT_GT(face.size(), 20u);
  ASSERT_GT(flat.size(), 1000u);
  EXPECT_LT(median(flat), 3.0);
  EXPECT_LT(median(face), 10.0) << "the face is only a few lines tall";
  std::cout << "curb: face median [deg] " << median(face) << " (" << face.size() << "), ground "
            << median(flat) << "\n";
}

TEST(Normals, StepWindowsGetNoIncidenceRatherThanAWrongOne) {
  // The campus platform (fixed -20 deg, 0.75 m) driving along a 12 cm curb 4.5 m to its side,
  // whose face it sees at ~5 m. The neighbourhood windows there hold the face and the street
  // before it; their compromise plane makes the face look like ground seen at grazing
  // incidence (its bright head-on remission then looks like grass). max_residual refuses them.
  World world;
  world.curb_x = 4.5;
  world.curb_height = 0.12;
  SweepAssemblerConfig config;
  config.mode = "fixed";
  config.scans_per_sweep = 75;
  auto run = [&](double max_residual, size_t* missing, size_t* ground_missing, size_t* ground,
                 double max_crease_deg = 0.0) {
    config.normals.max_residual = max_residual;
    config.normals.max_crease_deg = max_crease_deg;
    const SimRun r = simulate(
        world, config, 150, 0.55, 0.75, [](double) { return -20 * kDeg; }, 0.01, 21, M_PI / 2);
    const auto face = errors(
        r,
        [&](const SweepPoint& p) {
          return std::fabs(p.x - world.curb_x) < 0.01 && p.z > 0.02 && p.z < 0.1;
        },
        missing);
    *ground_missing = 0;
    *ground = errors(
                  r, [&](const SweepPoint& p) { return p.x < world.curb_x - 0.5; }, ground_missing)
                  .size();
    return face;
  };
  size_t missing_off = 0, missing_on = 0, gm_off = 0, gm_on = 0, g_off = 0, g_on = 0;
  const auto off = run(0.0, &missing_off, &gm_off, &g_off);
  const auto on = run(NormalConfig().max_residual, &missing_on, &gm_on, &g_on);
  auto wrong = [](const std::vector<double>& e) {
    return static_cast<size_t>(std::count_if(e.begin(), e.end(), [](double d) { return d > 30; }));
  };
  std::cout << "curb face ahead: without max_residual " << wrong(off) << " of " << off.size()
            << " wrong by > 30 deg (median " << median(off) << "), with: " << wrong(on) << " of "
            << on.size() << " (" << missing_on << " refused); ground refused " << gm_off << " / "
            << gm_on << " of " << g_off + gm_off << "\n";
  ASSERT_GT(off.size(), 20u);
  EXPECT_GT(wrong(off), off.size() / 4);  // the failure this guards against
  EXPECT_LT(wrong(on), wrong(off) / 5);
  EXPECT_GT(missing_on, missing_off);
  // flat ground away from the curb keeps its incidence
  EXPECT_LT(static_cast<double>(gm_on), 0.05 * (g_on + gm_on));
  // The crease test alone (no residual limit) refuses most of these windows too.
  size_t missing_crease = 0, gm_crease = 0, g_crease = 0;
  const auto crease = run(0.0, &missing_crease, &gm_crease, &g_crease, 40.0);
  std::cout << "crease test alone: " << wrong(crease) << " of " << crease.size() << " wrong ("
            << missing_crease << " refused); ground refused " << gm_crease << "\n";
  EXPECT_LT(wrong(crease), wrong(off) / 2);
  EXPECT_LT(static_cast<double>(gm_crease), 0.05 * (g_crease + gm_crease));
}

TEST(Normals, StandingFixedTiltScannerGivesNoNormalNotGarbage) {
  World world;
  SweepAssemblerConfig config;
  config.mode = "fixed";
  config.scans_per_sweep = 50;
  // Robot standing still: every line repeats the same ground points (plus noise), so the
  // surface is observed along one curve only and its normal is undefined.
  const SimRun run = simulate(
      world, config, 50, 0.0, 0.42, [](double) { return -10 * kDeg; }, 0.01, 13);
  ASSERT_EQ(run.sweeps.size(), 1u);
  size_t missing = 0;
  const auto e = errors(
      run, [](const SweepPoint&) { return true; }, &missing);
  EXPECT_GT(run.stats.normals.degenerate + run.stats.normals.in_scan_plane, 0u);
  // Mostly refused; what gets through must not be systematically wrong.
  EXPECT_GT(missing, e.size());
}

TEST(Normals, ResidualLimitFallsWithRange) {
  // A flat patch whose points alternate +-1.1 cm in height (RMS 1.1 cm): rough enough to be a
  // step far away (max_residual_far 0.8 cm at >= 4 m), grass blades near the laser (1.5 cm).
  auto patch = [](float range) {
    return gridSweep(9, 9, range, [](uint32_t s, uint32_t b) {
      return Eigen::Vector3f(0.04f * b, 0.07f * s, (s + b) % 2 ? 0.011f : -0.011f);
    });
  };
  const std::vector<Eigen::Vector3f> origins(9, Eigen::Vector3f(0.16f, 0.28f, 2.f));
  auto estimated = [&](const NormalConfig& c, float range) {
    std::vector<Eigen::Vector3f> normals;
    NormalStats stats;
    estimateNormals(patch(range), origins, {}, c, &normals, &stats);
    return stats.estimated;
  };
  NormalConfig c;  // the settings for the turbid grass canopy (docs/sweep_assembler.md)
  c.max_residual = 0.015;
  c.max_residual_far = 0.008;
  EXPECT_EQ(estimated(c, 1.0f), 81u);
  EXPECT_EQ(estimated(c, 5.0f), 0u);
  NormalConfig flat = c;
  flat.max_residual_far = 0.0;  // one limit at every range
  EXPECT_EQ(estimated(flat, 5.0f), 81u);
}

namespace {
// Street (z = 0) up to x = 0.12 m, then the foot of a near-vertical face rising 1.2 cm per
// beam: the beams at and before the foot see a window whose compromise plane passes the
// residual test. `across` puts the face between scan lines instead of along them.
Sweep stepFootSweep(bool across) {
  return gridSweep(9, 9, 2.5f, [across](uint32_t s, uint32_t b) {
    const uint32_t along = across ? s : b, other = across ? b : s;
    const float k = along > 4 ? static_cast<float>(along - 4) : 0.f;
    const float a = 0.03f * std::min<uint32_t>(along, 4) + 0.002f * k, z = 0.012f * k;
    const float o = 0.05f * other;
    return across ? Eigen::Vector3f(o, a, z) : Eigen::Vector3f(a, o, z);
  });
}
}  // namespace

TEST(Normals, CreaseTestRefusesTheFootOfAStep) {
  const std::vector<Eigen::Vector3f> origins(9, Eigen::Vector3f(-1.5f, 0.2f, 2.f));
  NormalConfig c;  // turbid-canopy residual limits: the foot's RMS passes them
  c.max_residual = 0.015;
  c.max_residual_far = 0.008;
  c.max_crease_deg = 0;  // off (the default); on at 40 deg below
  c.scan_stride = 1;     // the automatic stride would widen the window across lines
  for (const bool across : {false, true}) {
    SCOPED_TRACE(across ? "step across lines" : "step along the line");
    const Sweep sweep = stepFootSweep(across);
    const size_t foot = 4 * 9 + 4;  // the last street point (centre of the grid)
    std::vector<Eigen::Vector3f> normals;
    NormalStats off_stats, on_stats;
    estimateNormals(sweep, origins, {}, c, &normals, &off_stats);
    ASSERT_FALSE(std::isnan(normals[foot].x()));  // without the test: a normal, and wrong
    EXPECT_LT(std::fabs(normals[foot].z()), std::cos(10 * kDeg));
    NormalConfig crease = c;
    crease.max_crease_deg = 40;
    estimateNormals(sweep, origins, {}, crease, &normals, &on_stats);
    EXPECT_TRUE(std::isnan(normals[foot].x()));
    EXPECT_GT(on_stats.creased, 0u);
    EXPECT_EQ(on_stats.estimated + on_stats.creased, off_stats.estimated);
    // Far from the step (two beams or lines away from any face point) nothing is refused.
    for (uint32_t s = 0; s < 9; ++s)
      for (uint32_t b = 0; b < 9; ++b) {
        const uint32_t along = across ? s : b;
        if (along <= 1) {
          EXPECT_FALSE(std::isnan(normals[s * 9 + b].x())) << s << " " << b;
        }
      }
  }
}

TEST(Normals, CreaseTestKeepsRoughFlatGround) {
  // Grass-like scatter: heights +-1 cm at random on a flat patch seen from 2.5 m.
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> h(-0.01f, 0.01f);
  const Sweep sweep = gridSweep(40, 40, 2.5f, [&](uint32_t s, uint32_t b) {
    return Eigen::Vector3f(0.03f * b, 0.05f * s, h(rng));
  });
  const std::vector<Eigen::Vector3f> origins(40, Eigen::Vector3f(-1.5f, 1.0f, 2.f));
  NormalConfig c;
  c.max_residual = 0.015;
  c.max_residual_far = 0.008;
  c.max_crease_deg = 0;
  NormalStats off_stats, on_stats;
  std::vector<Eigen::Vector3f> normals;
  estimateNormals(sweep, origins, {}, c, &normals, &off_stats);
  c.max_crease_deg = 40;
  estimateNormals(sweep, origins, {}, c, &normals, &on_stats);
  ASSERT_GT(off_stats.estimated, 1500u);
  EXPECT_LT(static_cast<double>(on_stats.creased), 0.02 * off_stats.estimated);
}

TEST(Normals, InvalidConfigIsRefused) {
  NormalConfig c;
  std::string why;
  EXPECT_TRUE(c.validate(&why));
  c.half_window_beams = 0;
  c.half_window_scans = 0;
  EXPECT_FALSE(c.validate(&why));
  c = NormalConfig();
  c.gate_factor = -1;
  EXPECT_FALSE(c.validate(&why));
  c = NormalConfig();
  c.min_planarity = std::nan("");
  EXPECT_FALSE(c.validate(&why));
  c = NormalConfig();
  c.max_residual = -0.01;
  EXPECT_FALSE(c.validate(&why));
  c = NormalConfig();
  c.max_residual_far = std::nan("");
  EXPECT_FALSE(c.validate(&why));
  for (const double bad : {-1.0, 91.0, std::nan("")}) {
    c = NormalConfig();
    c.max_crease_deg = bad;
    EXPECT_FALSE(c.validate(&why)) << bad;
  }
}
