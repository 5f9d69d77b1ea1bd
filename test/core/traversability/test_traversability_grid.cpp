#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <stdexcept>

#include "vegetation_nav/core/traversability/traversability_grid.hpp"

using namespace vegetation_nav;

namespace {

constexpr double kRes = 0.05;

/// Points on a 1 cm lattice over [x0, x1) x [y0, y1) at height z(x, y).
template <typename F>
void fill(std::vector<Eigen::Vector3f>* pts, double x0, double x1, double y0, double y1, F z) {
  for (double x = x0 + 0.005; x < x1; x += 0.01)
    for (double y = y0 + 0.005; y < y1; y += 0.01)
      pts->emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z(x, y)));
}

/// Flat ground at z = 0 with a 12 cm curb, a 30 cm box (top and faces) and a 30 cm ditch.
/// Curb: x in [1.00, 1.15); box: [2.00, 2.30) x [0.50, 0.80); ditch: [1.50, 1.80) x [-1.0, -0.5).
std::vector<Eigen::Vector3f> handBuiltCloud() {
  std::vector<Eigen::Vector3f> pts;
  auto ground = [](double x, double y) {
    if (x >= 1.00 && x < 1.15) return 0.12;                          // curb
    if (x >= 1.50 && x < 1.80 && y >= -1.0 && y < -0.5) return -0.30;  // ditch floor
    if (x >= 2.00 && x < 2.30 && y >= 0.50 && y < 0.80) return 0.30;   // box top
    return 0.0;
  };
  fill(&pts, 0.0, 3.0, -1.5, 1.5, ground);
  // The box's front face (seen by a sensor at the origin) at x = 2.00.
  for (double y = 0.505; y < 0.80; y += 0.01)
    for (double z = 0.0; z <= 0.30; z += 0.01)
      pts.emplace_back(2.001f, static_cast<float>(y), static_cast<float>(z));
  return pts;
}

TraversabilityGridConfig smallConfig() {
  TraversabilityGridConfig c;
  c.resolution_m = kRes;
  c.size_cells = 160;  // 8 m
  c.recenter_distance_m = 1.0;
  return c;
}

TraversabilityCell at(const TraversabilityGrid& g, double x, double y) {
  TraversabilityCell c;
  EXPECT_TRUE(g.cellAt(x, y, &c)) << "no cell at " << x << ", " << y;
  return c;
}

}  // namespace

TEST(TraversabilityIndex, PhiMapping) {
  EXPECT_FLOAT_EQ(traversabilityIndex(0.f, 0.10), 1.f);  // 1 = free (paper: high = facility)
  EXPECT_NEAR(traversabilityIndex(0.025f, 0.10), 0.75f, 1e-6);
  EXPECT_NEAR(traversabilityIndex(0.05f, 0.10), 0.5f, 1e-6);
  EXPECT_NEAR(traversabilityIndex(0.0999f, 0.10), 0.001f, 1e-5);
  EXPECT_FLOAT_EQ(traversabilityIndex(0.10f, 0.10), 0.f);
  EXPECT_FLOAT_EQ(traversabilityIndex(0.11f, 0.10), 0.f);  // above phi: 0
  EXPECT_FLOAT_EQ(traversabilityIndex(5.f, 0.10), 0.f);
  EXPECT_NEAR(traversabilityIndex(-0.05f, 0.10), 0.5f, 1e-6);  // below the plane: same magnitude
  EXPECT_NEAR(traversabilityIndex(0.05f, 0.20), 0.75f, 1e-6);
  EXPECT_TRUE(std::isnan(traversabilityIndex(NAN, 0.10)));
}

TEST(TraversabilityGrid, BothMethodsOnCurbBoxAndDitch) {
  TraversabilityGrid g(smallConfig());
  ASSERT_TRUE(g.update(handBuiltCloud(), Eigen::Isometry3d::Identity()));
  // Flat ground far from everything: free by both methods.
  TraversabilityCell c = at(g, 0.52, 0.02);
  EXPECT_LT(c.abs_height, 0.005);
  EXPECT_LT(c.rel_height, 0.005);
  EXPECT_GT(c.index_abs, 0.95f);
  EXPECT_GT(c.index_rel, 0.95f);
  EXPECT_FALSE(c.negative_obstacle);
  EXPECT_EQ(c.neighbours, 8);

  // Curb (3 cells wide): method 1 blocks all of it (12 cm above the robot's plane)...
  for (double x : {1.02, 1.07, 1.12}) {
    c = at(g, x, 0.02);
    EXPECT_NEAR(c.abs_height, 0.12, 1e-4) << x;
    EXPECT_FLOAT_EQ(c.index_abs, 0.f) << x;
    EXPECT_FALSE(c.negative_obstacle) << x;
  }
  // ...method 2 only its edges and the ground cells beside them (the step), not its flat top.
  EXPECT_NEAR(at(g, 1.02, 0.02).rel_height, 0.12, 1e-4);
  EXPECT_NEAR(at(g, 0.97, 0.02).rel_height, 0.12, 1e-4);  // street cell next to the curb
  EXPECT_FLOAT_EQ(at(g, 0.97, 0.02).index_rel, 0.f);
  EXPECT_GT(at(g, 0.97, 0.02).index_abs, 0.95f);        // ...which method 1 calls free
  EXPECT_LT(at(g, 1.07, 0.02).rel_height, 1e-4);        // middle of the curb
  EXPECT_GT(at(g, 1.07, 0.02).index_rel, 0.99f);
  EXPECT_NEAR(at(g, 1.17, 0.02).rel_height, 0.12, 1e-4);  // the far side

  // Box: its top and front-face cells are 30 cm up (method 1); method 2 sees its rim.
  c = at(g, 2.02, 0.62);
  EXPECT_NEAR(c.abs_height, 0.30, 0.011);
  EXPECT_FLOAT_EQ(c.index_abs, 0.f);
  EXPECT_NEAR(at(g, 1.97, 0.62).rel_height, 0.30, 0.011);
  EXPECT_LT(at(g, 2.17, 0.67).rel_height, 1e-3);  // inside the top

  // Ditch: 30 cm below the robot's plane: index 0 and flagged as a negative obstacle.
  c = at(g, 1.62, -0.78);
  EXPECT_NEAR(c.abs_height, 0.30, 1e-4);
  EXPECT_NEAR(c.min_dz, -0.30, 1e-4);
  EXPECT_FLOAT_EQ(c.index_abs, 0.f);
  EXPECT_TRUE(c.negative_obstacle);
  EXPECT_LT(c.rel_height, 1e-4);  // a flat floor: method 2 alone would miss it
  EXPECT_TRUE(at(g, 1.52, -0.78).negative_obstacle);
  EXPECT_FALSE(at(g, 1.47, -0.78).negative_obstacle);  // the rim stays ground
  EXPECT_NEAR(at(g, 1.47, -0.78).rel_height, 0.30, 1e-4);

  // Nothing else is flagged negative; everything observed is in the export.
  int negative = 0;
  g.forEachCell([&](const TraversabilityCell& k) { negative += k.negative_obstacle; });
  EXPECT_EQ(negative, 6 * 10);  // the ditch: 6 x 10 cells
  std::vector<float> layer;
  g.exportLayer(TraversabilityLayer::NegativeObstacle, &layer);
  ASSERT_EQ(layer.size(), 160u * 160u);
  int exported = 0;
  for (float v : layer) exported += v == 1.f;
  EXPECT_EQ(exported, negative);
}

TEST(TraversabilityGrid, RobotPlaneIsAnInputPerUpdate) {
  // The robot stands on a 10 % ramp and sees more of it: nothing is an obstacle relative to
  // its own plane, while the identity plane would call the far ramp > phi.
  const double slope = 0.1;
  std::vector<Eigen::Vector3f> pts;
  fill(&pts, 0.0, 3.0, -0.5, 0.5, [&](double x, double) { return slope * x; });
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(-std::atan(slope), Eigen::Vector3d::UnitY()).toRotationMatrix();
  TraversabilityGrid on_ramp(smallConfig()), flat(smallConfig());
  ASSERT_TRUE(on_ramp.update(pts, pose));
  ASSERT_TRUE(flat.update(pts, Eigen::Isometry3d::Identity()));
  EXPECT_LT(at(on_ramp, 2.52, 0.02).abs_height, 0.002);
  EXPECT_GT(at(on_ramp, 2.52, 0.02).index_abs, 0.98f);
  EXPECT_NEAR(at(flat, 2.52, 0.02).abs_height, 0.2525, 0.003);
  EXPECT_FLOAT_EQ(at(flat, 2.52, 0.02).index_abs, 0.f);
}

TEST(TraversabilityGrid, FiltersAndCountsBadInput) {
  TraversabilityGridConfig cfg = smallConfig();
  cfg.max_height_m = 1.0;
  cfg.max_range_m = 2.0;
  TraversabilityGrid g(cfg);
  std::vector<Eigen::Vector3f> pts = {{0.5f, 0.f, 0.f},
                                      {NAN, 0.f, 0.f},
                                      {0.5f, INFINITY, 0.f},
                                      {0.6f, 0.f, 2.5f},   // tree crown: above max_height
                                      {2.5f, 0.f, 0.f},    // beyond max_range
                                      {0.7f, 0.f, 0.05f}};
  ASSERT_TRUE(g.update(pts, Eigen::Isometry3d::Identity()));
  EXPECT_EQ(g.stats().points_received, 6u);
  EXPECT_EQ(g.stats().points_inserted, 2u);
  EXPECT_EQ(g.stats().points_invalid, 2u);
  EXPECT_EQ(g.stats().points_too_high, 1u);
  EXPECT_EQ(g.stats().points_beyond_range, 1u);
  EXPECT_EQ(g.observedCells(), 2u);
  Eigen::Isometry3d bad = Eigen::Isometry3d::Identity();
  bad.translation().x() = NAN;
  EXPECT_FALSE(g.update(pts, bad));
  EXPECT_EQ(g.stats().updates_bad_pose, 1u);
  EXPECT_EQ(g.stats().points_received, 6u);  // nothing inserted
  EXPECT_EQ(g.observedCells(), 2u);          // nothing lost either

  TraversabilityGridConfig c = smallConfig();
  std::string why;
  EXPECT_TRUE(c.validate(&why)) << why;
  c.phi_m = 0;
  EXPECT_FALSE(c.validate(&why));
  c = smallConfig();
  c.resolution_m = NAN;
  EXPECT_FALSE(c.validate(&why));
  c = smallConfig();
  c.size_cells = 100000;
  EXPECT_FALSE(c.validate(&why));
  c = smallConfig();
  c.recenter_distance_m = 4.0;  // would let the robot leave the 8 m window's interior
  EXPECT_FALSE(c.validate(&why));
  EXPECT_NE(why.find("recenter_distance_m"), std::string::npos);
  EXPECT_THROW(TraversabilityGrid{c}, std::invalid_argument);
}

// A long drive: memory is fixed, the window follows, and every cell that entered the interior
// is reported once, with the same method-2 value a grid holding everything would give.
TEST(TraversabilityGrid, ScrollingWindowStaysBoundedOverALongDrive) {
  TraversabilityGridConfig cfg;
  cfg.resolution_m = 0.1;
  cfg.size_cells = 64;  // 6.4 m
  cfg.recenter_distance_m = 0.5;
  cfg.line_ground_reference = false;
  TraversabilityGrid g(cfg);
  const std::size_t bytes = g.memoryBytes();
  EXPECT_EQ(bytes, 64u * 64u * 20u);
  std::map<std::pair<int64_t, int64_t>, int> reported;
  std::map<std::pair<int64_t, int64_t>, float> rel_at_eviction;
  g.setEvictionCallback([&](const TraversabilityCell& c) {
    ++reported[{c.gx, c.gy}];
    rel_at_eviction[{c.gx, c.gy}] = c.rel_height;
  });
  // Deterministic rough ground: a height per global cell, so any grid can be checked exactly.
  auto height = [](int64_t gx, int64_t gy) {
    uint64_t h = static_cast<uint64_t>(gx) * 0x9E3779B97F4A7C15ull ^
                 static_cast<uint64_t>(gy) * 0xC2B2AE3D27D4EB4Full;
    h ^= h >> 31;
    return static_cast<float>(h % 1000) * 1e-4f;  // 0 .. 10 cm
  };
  std::set<std::pair<int64_t, int64_t>> seen;
  // 10 km: a 2.5 km straight leg east, then a wide square loop, points 1-3 m ahead.
  const double step = 0.25;
  double x = 0, y = 0, yaw = 0;
  std::vector<Eigen::Vector3f> pts;
  std::size_t max_observed = 0;
  for (int i = 0; i < 40000; ++i) {
    if (i > 10000 && i % 2000 == 0) yaw += M_PI / 2;  // square loops after the straight leg
    x += step * std::cos(yaw);
    y += step * std::sin(yaw);
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translation() = Eigen::Vector3d(x, y, 0);
    pose.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    pts.clear();
    for (double f = 1.0; f < 3.0; f += 0.1)
      for (double l = -1.0; l <= 1.0; l += 0.1) {
        const double px = x + f * std::cos(yaw) - l * std::sin(yaw);
        const double py = y + f * std::sin(yaw) + l * std::cos(yaw);
        const int64_t gx = g.globalIndex(px), gy = g.globalIndex(py);
        pts.emplace_back(static_cast<float>((gx + 0.5) * 0.1), static_cast<float>((gy + 0.5) * 0.1),
                         height(gx, gy));
        if (i < 10000) seen.insert({gx, gy});
      }
    ASSERT_TRUE(g.update(pts, pose));
    max_observed = std::max(max_observed, g.observedCells());
    ASSERT_EQ(g.memoryBytes(), bytes);
  }
  g.flush();
  EXPECT_LE(max_observed, 64u * 64u);
  EXPECT_GT(g.stats().scrolls, 15000u);
  EXPECT_EQ(g.stats().jumps, 0u);
  EXPECT_GT(g.stats().cells_evicted, 100000u);
  // The straight leg never revisits a cell: each is reported exactly once, with its complete
  // neighbourhood (the reference: every neighbour's height is known).
  std::size_t checked = 0;
  for (const auto& k : seen) {
    const int64_t gx = k.first, gy = k.second;
    bool full = true;
    float rel = 0.f;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if (!seen.count({gx + dx, gy + dy})) full = false;
        else rel = std::max(rel, std::fabs(height(gx, gy) - height(gx + dx, gy + dy)));
      }
    if (!full || gx > 24000) continue;  // lateral edge of the swath, the corner to the loops
    ASSERT_EQ(reported[k], 1) << gx << "," << gy;
    ASSERT_NEAR(rel_at_eviction[k], rel, 1e-6) << gx << "," << gy;
    ++checked;
  }
  EXPECT_GT(checked, 100000u);
}

TEST(TraversabilityGrid, PoseJumpClearsAndReports) {
  TraversabilityGrid g(smallConfig());
  int reported = 0;
  g.setEvictionCallback([&](const TraversabilityCell&) { ++reported; });
  ASSERT_TRUE(g.update(handBuiltCloud(), Eigen::Isometry3d::Identity()));
  const std::size_t n = g.observedCells();
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() = Eigen::Vector3d(1000, 0, 0);
  ASSERT_TRUE(g.update(std::vector<Eigen::Vector3f>(), far));
  EXPECT_EQ(g.stats().jumps, 1u);
  EXPECT_EQ(g.observedCells(), 0u);
  EXPECT_EQ(static_cast<std::size_t>(reported), n);  // all of them were interior cells
  EXPECT_NEAR(g.originX(), 1000 - 80 * kRes, kRes + 1e-9);
}

namespace {

/// An organized sweep of one tilted scanner: `lines` scan lines across the robot's path at
/// `ahead` m, each with a per-line pitch offset and roll slope (what the odometry misses).
/// Ground at 0, a 3 cm lawn beyond |lateral| > 1.2 m.
Sweep tiltedSweep(int lines, double ahead, const std::vector<double>& offset,
                  const std::vector<double>& slope, double corridor_z = NAN) {
  Sweep sw;
  sw.scans = static_cast<uint32_t>(lines);
  sw.beams = 181;
  for (int r = 0; r < lines; ++r)
    for (int b = 0; b < 181; ++b) {
      SweepPoint p;
      const double lat = -3.0 + 6.0 * b / 180.0;
      double z = std::fabs(lat) > 1.2 ? 0.03 : 0.0;
      if (std::isfinite(corridor_z) && std::fabs(lat) < 1.0) z = corridor_z;  // a wall ahead
      z += offset[r] + slope[r] * lat;
      p.x = static_cast<float>(ahead + 0.05 * r + 0.025);  // cell centres
      p.y = static_cast<float>(lat);
      p.z = static_cast<float>(z);
      p.range = static_cast<float>(std::hypot(ahead, lat));
      p.scan = static_cast<uint32_t>(r);
      p.beam = static_cast<uint32_t>(b);
      sw.points.push_back(p);
    }
  return sw;
}

}  // namespace

TEST(TraversabilityGrid, LineGroundReferenceRemovesUnmodelledPitchAndRoll) {
  const int lines = 8;
  // Up to ~1 deg of pitch at 3 m and ~0.35 deg of roll, different on every line.
  const std::vector<double> off = {0.03, 0.045, 0.01, 0.055, 0.02, 0.04, 0.035, 0.025};
  const std::vector<double> slope = {0.004, -0.003, 0.006, -0.005, 0.0, 0.002, -0.006, 0.003};
  const Sweep sw = tiltedSweep(lines, 3.0, off, slope);
  TraversabilityGridConfig cfg = smallConfig();
  cfg.line_ground_reference = true;
  TraversabilityGrid ref(cfg);
  cfg.line_ground_reference = false;
  TraversabilityGrid raw(cfg);
  ASSERT_TRUE(ref.update(sw, Eigen::Isometry3d::Identity()));
  ASSERT_TRUE(raw.update(sw, Eigen::Isometry3d::Identity()));
  EXPECT_EQ(ref.stats().lines_referenced, static_cast<uint64_t>(lines));
  double worst_ground_ref = 0, worst_ground_raw = 0, worst_lawn_ref = 0;
  for (int r = 0; r < lines; ++r) {
    const double x = 3.0 + 0.05 * r + 0.025;
    for (double lat : {-0.6, 0.0, 0.7}) {
      worst_ground_ref = std::max(worst_ground_ref, double(at(ref, x, lat).abs_height));
      worst_ground_raw = std::max(worst_ground_raw, double(at(raw, x, lat).abs_height));
    }
    for (double lat : {-2.5, 2.4})
      worst_lawn_ref = std::max(worst_lawn_ref, std::fabs(at(ref, x, lat).abs_height - 0.03));
  }
  EXPECT_LT(worst_ground_ref, 1e-3);   // the path is at the robot's level again
  EXPECT_GT(worst_ground_raw, 0.02);   // as large as the lawn without the reference
  EXPECT_LT(worst_lawn_ref, 1e-3);     // 3 cm of lawn stays 3 cm, even 2.5 m to the side

  // A wall filling the corridor is no ground: the implausible fit is refused, the wall stays.
  TraversabilityGridConfig wc = smallConfig();
  TraversabilityGrid wall(wc);
  ASSERT_TRUE(wall.update(tiltedSweep(2, 2.0, {0.0, 0.0}, {0.0, 0.0}, 0.5),
                          Eigen::Isometry3d::Identity()));
  EXPECT_EQ(wall.stats().lines_implausible, 2u);
  EXPECT_NEAR(at(wall, 2.025, 0.0).abs_height, 0.5, 1e-4);
  EXPECT_FLOAT_EQ(at(wall, 2.025, 0.0).index_abs, 0.f);
}

// A mixed pixel at a curb's rim: one beam's range lies between the path and the curb, so its
// point hangs in the air on the ray, 0.9 m in front of the curb. The veil filter drops it (and
// nothing else: the path's points far to the side, at grazing angles, stay).
TEST(TraversabilityGrid, VeilFilterDropsMixedPixelsOnly) {
  Sweep sw;
  sw.scans = 1;
  sw.beams = 81;
  SweepRow row;
  row.origin[2] = 0.5f;  // the laser 0.5 m above the path, at x = y = 0
  sw.rows.push_back(row);
  const int mixed = 50;
  for (uint32_t b = 0; b < sw.beams; ++b) {
    SweepPoint p;
    p.x = 3.025f;
    p.y = -3.975f + 0.1f * b;  // 10 cm apart (every neighbour pair is tested), cell centres
    p.z = 0.0f;
    if (b == mixed) {  // 70 % of the way along its ray to the path
      p.x = 0.7f * p.x;
      p.y = 0.7f * p.y;
      p.z = 0.5f - 0.7f * 0.5f;
    }
    p.range = std::sqrt(p.x * p.x + p.y * p.y + (p.z - 0.5f) * (p.z - 0.5f));
    p.beam = b;
    sw.points.push_back(p);
  }
  const SweepPoint veil = sw.points[mixed];
  TraversabilityGridConfig cfg = smallConfig();
  cfg.line_ground_reference = false;
  cfg.max_range_m = 0.0;
  TraversabilityGrid filtered(cfg);
  cfg.veil_angle_deg = 0.0;
  TraversabilityGrid raw(cfg);
  ASSERT_TRUE(filtered.update(sw, Eigen::Isometry3d::Identity()));
  ASSERT_TRUE(raw.update(sw, Eigen::Isometry3d::Identity()));
  EXPECT_EQ(filtered.stats().points_veiled, 1u);
  EXPECT_EQ(filtered.stats().points_inserted + 1, raw.stats().points_inserted);
  EXPECT_EQ(raw.stats().points_veiled, 0u);
  TraversabilityCell c;
  EXPECT_FALSE(filtered.cellAt(veil.x, veil.y, &c));              // the veil is gone
  EXPECT_NEAR(at(raw, veil.x, veil.y).abs_height, 0.15, 1e-4);    // without it: a 15 cm "obstacle"
  EXPECT_NEAR(at(filtered, 3.025, 3.925).abs_height, 0.0, 1e-6);  // grazing path points kept
  EXPECT_TRUE(filtered.cellAt(3.025, -3.975 + 0.1 * (mixed - 1), &c));  // the veil's neighbours
  EXPECT_TRUE(filtered.cellAt(3.025, -3.975 + 0.1 * (mixed + 1), &c));  // stay

  // The test needs only ranges and points (a cloud from a message has no viewpoints): the
  // same veil is found without them; points without a range are not tested.
  Sweep bare = sw;
  bare.rows.clear();
  TraversabilityGrid g(smallConfig());
  ASSERT_TRUE(g.update(bare, Eigen::Isometry3d::Identity()));
  EXPECT_EQ(g.stats().points_veiled, 1u);
  for (SweepPoint& p : bare.points) p.range = 0.f;
  TraversabilityGrid no_range(smallConfig());
  ASSERT_TRUE(no_range.update(bare, Eigen::Isometry3d::Identity()));
  EXPECT_EQ(no_range.stats().points_veiled, 0u);

  TraversabilityGridConfig bad = smallConfig();
  std::string why;
  bad.veil_angle_deg = 50.0;
  EXPECT_FALSE(bad.validate(&why));
  EXPECT_NE(why.find("veil_angle_deg"), std::string::npos);
  bad = smallConfig();
  bad.veil_min_gap_m = -0.1;
  EXPECT_FALSE(bad.validate(&why));
}
