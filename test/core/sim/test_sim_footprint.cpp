// The beam footprint on low ground: a footprint across a lawn edge returns one echo between
// the two materials (remission) and between the two surfaces (range); a footprint on one
// surface, on a curb step, or with footprint mixing off returns the centre's hit unchanged.
#include <gtest/gtest.h>

#include <cmath>

#include "vegetation_nav/core/sim/footprint.hpp"

using namespace vegetation_nav;
using namespace vegetation_nav::sim;

namespace {
constexpr double kCanopy = 0.03;  // [m] opaque lawn top over the support at 0

// Asphalt for x < 0, lawn for x >= 0 (the edge runs along y); a 12 cm curb strip at y > 5.
World edgeWorld(bool edge_mixing = true) {
  World w(-10, -10, 400, 400, 0.05, Material::Asphalt);
  w.fillRect(0.0, -10, 10, 10, Material::Grass, kCanopy, kCanopy);
  w.fillRect(-10, 5.0, 10, 10, Material::Curb, 0.12);
  CanopyConfig c;
  c.edge_mixing = edge_mixing;
  w.setCanopy(c);
  w.finalize();
  return w;
}

// A beam from 0.5 m above (x0, y - 3 m) looking along +y, parallel to the lawn edge, hitting
// the ground ~3 m ahead (grazing, ~10 deg): the Hata-Wolf laser's beams along a path's side.
struct Shot {
  RayHit hit;
  FootprintEcho echo;
  double incidence = 0.0;
  bool ok = false;
};
Shot shoot(const World& w, const LaserSensorConfig& s, double x0, double y) {
  Shot r;
  const Eigen::Vector3d o(x0, y - 3.0, 0.5);
  const Eigen::Vector3d d = Eigen::Vector3d(0.0, 3.0, -0.5).normalized();
  if (!w.raycast(o, d, 20.0, &r.hit)) return r;
  r.incidence = std::acos(std::min(1.0, std::abs(r.hit.normal.dot(d))));
  r.echo = footprintEcho(w, s, o, d, r.hit, r.incidence);
  r.ok = true;
  return r;
}

double centrePower(const LaserSensorConfig& s, const Shot& r) {
  return relativePower(
      s, effectiveReflectance(s.of(r.hit.material), r.incidence, r.hit.variation, r.hit.wetness),
      r.hit.range);
}
}  // namespace

TEST(SimFootprint, OneSurfaceReturnsTheCentreHit) {
  const World w = edgeWorld();
  const LaserSensorConfig s;
  for (double x0 : {-2.0, 3.0}) {  // well inside the asphalt, well inside the lawn
    const Shot r = shoot(w, s, x0, 0.013);
    ASSERT_TRUE(r.ok);
    EXPECT_FALSE(r.echo.mixed) << x0;
    EXPECT_EQ(r.echo.range, r.hit.range);
    EXPECT_EQ(r.echo.power, centrePower(s, r));
  }
}

TEST(SimFootprint, LawnEdgeMixesPowerAndRange) {
  const World w = edgeWorld();
  const LaserSensorConfig s;
  // Pure asphalt and pure lawn at the same geometry bound the mixed echo.
  const Shot street = shoot(w, s, -1.0, 0.013), lawn = shoot(w, s, 1.0, 0.013);
  ASSERT_TRUE(street.ok && lawn.ok);
  ASSERT_FALSE(street.echo.mixed || lawn.echo.mixed);
  const double p_street = centrePower(s, street), p_lawn = centrePower(s, lawn);
  ASSERT_GT(p_lawn, 2.0 * p_street);  // the premise: grass is much brighter at 905 nm
  ASSERT_LT(lawn.hit.range, street.hit.range - 0.1);  // the canopy top is met 3 cm earlier
  // Walk the beam across the edge in 1 mm steps: the footprint (~8 mm wide at 3 m) straddles
  // it for a few steps, whose power and range lie between the pure ones.
  int mixed = 0, between = 0;
  for (int i = 0; i <= 30; ++i) {
    const double x0 = -0.015 + 0.001 * i;
    const Shot r = shoot(w, s, x0, 0.013);
    ASSERT_TRUE(r.ok);
    if (std::fabs(x0) > 0.006) {
      EXPECT_FALSE(r.echo.mixed) << x0;
    }
    if (!r.echo.mixed) continue;
    ++mixed;
    EXPECT_GE(r.echo.range, lawn.hit.range - 1e-3) << x0;
    EXPECT_LE(r.echo.range, street.hit.range + 1e-3) << x0;
    EXPECT_GT(r.echo.power, p_street) << x0;
    EXPECT_LT(r.echo.power, p_lawn) << x0;
    between += r.echo.power > 1.2 * p_street && r.echo.power < 0.8 * p_lawn;
  }
  EXPECT_GE(mixed, 4);
  EXPECT_GE(between, 2);

  // Off (the canopy's edge_mixing false; or the sensor's footprint_max_step = 0): the
  // centre alone, whatever the footprint covers.
  const World plain = edgeWorld(false);
  LaserSensorConfig no_step;
  no_step.footprint_max_step = 0.0;
  for (int i = 0; i <= 30; ++i) {
    const Shot a = shoot(plain, s, -0.015 + 0.001 * i, 0.013);
    const Shot b = shoot(w, no_step, -0.015 + 0.001 * i, 0.013);
    ASSERT_TRUE(a.ok && b.ok);
    EXPECT_FALSE(a.echo.mixed || b.echo.mixed);
    EXPECT_EQ(a.echo.range, a.hit.range);
    EXPECT_EQ(b.echo.range, b.hit.range);
  }
}

TEST(SimFootprint, CurbStepIsNotMixedIntoTheFootprint) {
  const World w = edgeWorld();
  LaserSensorConfig s;
  // Beams along +y onto the curb strip's edge at y = 5 (asphalt below, a 12 cm step up).
  int hits = 0;
  for (int i = 0; i < 40; ++i) {
    const double y0 = 4.9 + 0.005 * i;
    const Eigen::Vector3d o(-2.0, y0 - 3.0, 0.5);
    const Eigen::Vector3d d = Eigen::Vector3d(0.0, 3.0, -0.5).normalized();
    RayHit h;
    if (!w.raycast(o, d, 20.0, &h)) continue;
    const double inc = std::acos(std::min(1.0, std::abs(h.normal.dot(d))));
    const FootprintEcho e = footprintEcho(w, s, o, d, h, inc);
    ++hits;
    EXPECT_FALSE(e.mixed) << y0;  // asphalt and curb top are 12 cm apart: > footprint_max_step
    EXPECT_EQ(e.range, h.range);
  }
  EXPECT_GT(hits, 30);
}

TEST(SimFootprint, BadStepIsRejected) {
  LaserSensorConfig s;
  s.footprint_max_step = -0.1;
  std::string why;
  EXPECT_FALSE(s.validate(&why));
  EXPECT_NE(why.find("footprint_max_step"), std::string::npos);
  s.footprint_max_step = 0.1;
  EXPECT_TRUE(s.validate(&why)) << why;
}
