// The grass canopy as a turbid medium: first-return depths follow the Beer-Lambert gap law of
// the configured leaf area profile, grow with incidence, fall through gaps onto the support,
// are deterministic per world seed, and the config file / parser reject bad input.
#include <gtest/gtest.h>

#include <cmath>

#include "vegetation_nav/core/sim/world.hpp"

using namespace vegetation_nav;
using namespace vegetation_nav::sim;

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kCanopy = 0.05;  // [m]

CanopyConfig turbid() {
  CanopyConfig c;
  c.volume = true;
  return c;
}

World lawn(uint64_t seed, const CanopyConfig& c = turbid()) {
  World w(-10, -10, 400, 400, 0.05, Material::Grass);
  w.fillRect(-10, -10, 10, 10, Material::Grass, kCanopy, kCanopy);  // support at 0
  w.seed = seed;
  w.setCanopy(c);
  w.finalize();
  return w;
}

struct DepthStats {
  double mean_vertical = 0.0;  // [m] below the canopy top
  double mean_excess = 0.0;    // [m] along the beam past the top
  double floor_share = 0.0;    // returns from the support (gaps)
  int n = 0;
};

// Beams from 0.5 m at `incidence` [rad] from the vertical, origins spread over the lawn.
DepthStats cast(const World& w, double incidence) {
  DepthStats s;
  const Eigen::Vector3d d(std::sin(incidence), 0.0, -std::cos(incidence));
  const double h = 0.5;
  for (int i = 0; i < 4000; ++i) {
    const Eigen::Vector3d o(-8.0 + 0.0037 * i, -6.0 + 0.0031 * i, h);
    RayHit hit;
    if (!w.raycast(o, d, 20.0, &hit)) continue;
    const double z = o.z() + d.z() * hit.range;
    s.mean_vertical += kCanopy - z;
    s.mean_excess += hit.range - (h - kCanopy) / std::cos(incidence);
    if (z < 1e-6) s.floor_share += 1;
    ++s.n;
  }
  s.mean_vertical /= s.n;
  s.mean_excess /= s.n;
  s.floor_share /= s.n;
  return s;
}

// E[depth] for tau* ~ Exp(1): zeta = c * min(1, (tau* mu / (G LAI)))^(1/(p+1)), by quadrature.
double expectedVertical(const CanopyConfig& c, double mu) {
  const double k = mu / (c.leaf_projection * c.grass_leaf_area_index);
  const double pe = c.profile_exponent + 1.0;
  double e = 0.0;
  const double dt = 1e-4;
  for (double t = dt / 2; t < 30.0; t += dt)
    e += std::exp(-t) * kCanopy * std::pow(std::min(1.0, t * k), 1.0 / pe) * dt;
  return e;
}
}  // namespace

TEST(SimCanopy, FirstReturnDepthFollowsTheGapLaw) {
  const CanopyConfig c = turbid();
  const World w = lawn(7, c);
  const DepthStats s60 = cast(w, 60 * kPi / 180);
  const DepthStats s80 = cast(w, 80 * kPi / 180);
  ASSERT_GT(s60.n, 3900);
  ASSERT_GT(s80.n, 3900);
  EXPECT_NEAR(s60.mean_vertical, expectedVertical(c, std::cos(60 * kPi / 180)),
              0.05 * expectedVertical(c, std::cos(60 * kPi / 180)));
  EXPECT_NEAR(s80.mean_vertical, expectedVertical(c, std::cos(80 * kPi / 180)),
              0.05 * expectedVertical(c, std::cos(80 * kPi / 180)));
  // gap fraction exp(-G LAI / mu): 1.1 % at 60 deg, nothing at 80 deg
  EXPECT_NEAR(s60.floor_share,
              std::exp(-c.leaf_projection * c.grass_leaf_area_index / std::cos(60 * kPi / 180)),
              0.01);
  EXPECT_LT(s80.floor_share, 0.005);
  // the excess along the beam grows with incidence (so with range on flat ground)
  EXPECT_GT(s80.mean_excess, 1.2 * s60.mean_excess);
  EXPECT_GT(s60.mean_excess, 0.01);
}

TEST(SimCanopy, ReportsDepthAndKeepsTheEnvelopeNormal) {
  const World w = lawn(3);
  RayHit hit;
  const Eigen::Vector3d o(0.1, 0.2, 0.5), d = Eigen::Vector3d(1.0, 0.0, -0.4).normalized();
  ASSERT_TRUE(w.raycast(o, d, 20.0, &hit));
  EXPECT_EQ(hit.material, Material::Grass);
  const double envelope = (0.5 - kCanopy) / -d.z();
  EXPECT_NEAR(hit.range - envelope, hit.canopy_depth, 1e-5);  // the march starts 1e-6 early
  EXPECT_GT(hit.canopy_depth, 0.0);
  EXPECT_NEAR(hit.normal.z(), 1.0, 1e-9);
}

TEST(SimCanopy, OpaqueEnvelopeWhenVolumeIsOff) {
  CanopyConfig c;
  EXPECT_TRUE(c.volume);  // the default since issue 12 (the map's transition guard)
  c.volume = false;       // config/sim_canopy_opaque.yaml
  const World w = lawn(3, c);
  for (double inc_deg : {30.0, 60.0, 85.0}) {
    const double inc = inc_deg * kPi / 180;
    const Eigen::Vector3d o(0.3, 0.1, 0.5), d(std::sin(inc), 0.0, -std::cos(inc));
    RayHit hit;
    ASSERT_TRUE(w.raycast(o, d, 50.0, &hit));
    EXPECT_NEAR(hit.range, (0.5 - kCanopy) / std::cos(inc), 1e-6) << inc_deg;
    EXPECT_EQ(hit.canopy_depth, 0.0);
  }
}

TEST(SimCanopy, BladesAreStaticPerSeed) {
  const World a = lawn(11), b = lawn(11), other = lawn(12);
  const Eigen::Vector3d d = Eigen::Vector3d(1.0, 0.3, -0.35).normalized();
  int differ = 0;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d o(-5.0 + 0.021 * i, 0.013 * i, 0.5);
    RayHit h1, h2, h3, h4;
    ASSERT_TRUE(a.raycast(o, d, 20.0, &h1));
    ASSERT_TRUE(a.raycast(o, d, 20.0, &h2));
    ASSERT_TRUE(b.raycast(o, d, 20.0, &h3));
    ASSERT_TRUE(other.raycast(o, d, 20.0, &h4));
    EXPECT_EQ(h1.range, h2.range);
    EXPECT_EQ(h1.range, h3.range);
    differ += h1.range != h4.range;
  }
  EXPECT_GT(differ, 190);
}

TEST(SimCanopy, DenserCanopyReturnsNearerTheTop) {
  CanopyConfig sparse = turbid(), dense = turbid();
  sparse.grass_leaf_area_index = 1.5;
  dense.grass_leaf_area_index = 6.0;
  const double inc = 70 * kPi / 180;
  EXPECT_GT(cast(lawn(5, sparse), inc).mean_vertical, 1.5 * cast(lawn(5, dense), inc).mean_vertical);
}

TEST(SimCanopy, ConfigFileEqualsDefaultsAndBadInputIsRejected) {
  std::string why;
  CanopyConfig f;
  ASSERT_TRUE(f.load("../config/sim_canopy.yaml", &why)) << why;
  EXPECT_EQ(f.toString(), CanopyConfig().toString());
  // the turbid file is the defaults without lawn-edge footprints (the default until they
  // became one), the opaque one differs from the turbid one in `volume` only, the unmown one from
  // it in `unmown_share` only
  CanopyConfig t, u, o;
  ASSERT_TRUE(t.load("../config/sim_canopy_turbid.yaml", &why)) << why;
  ASSERT_TRUE(u.load("../config/sim_canopy_unmown.yaml", &why)) << why;
  ASSERT_TRUE(o.load("../config/sim_canopy_opaque.yaml", &why)) << why;
  EXPECT_TRUE(t.volume);
  EXPECT_FALSE(t.edge_mixing);
  t.edge_mixing = true;
  EXPECT_EQ(t.toString(), CanopyConfig().toString());
  t.edge_mixing = false;
  EXPECT_GT(u.unmown_share, 0.0);
  u.unmown_share = t.unmown_share;
  EXPECT_EQ(u.toString(), t.toString());
  EXPECT_FALSE(o.volume);
  o.volume = true;
  EXPECT_EQ(o.toString(), t.toString());
  // the edges file: the defaults (footprint mixing at lawn edges)
  CanopyConfig ed;
  ASSERT_TRUE(ed.load("../config/sim_canopy_edges.yaml", &why)) << why;
  EXPECT_TRUE(ed.edge_mixing);
  EXPECT_TRUE(CanopyConfig().edge_mixing);
  EXPECT_EQ(ed.toString(), CanopyConfig().toString());
  CanopyConfig r;
  ASSERT_TRUE(r.parse(r.toString(), &why)) << why;
  EXPECT_EQ(r.toString(), CanopyConfig().toString());
  ASSERT_TRUE(r.parse("volume: true\ngrass_leaf_area_index: 3\n", &why)) << why;
  EXPECT_TRUE(r.volume);
  EXPECT_DOUBLE_EQ(r.grass_leaf_area_index, 3.0);
  EXPECT_DOUBLE_EQ(r.leafAreaIndex(Material::Grass), 3.0);
  EXPECT_DOUBLE_EQ(r.leafAreaIndex(Material::Asphalt), 0.0);
  const CanopyConfig before = r;
  for (const char* bad : {"grass_lai: 3\n", "volume: maybe\n", "edge_mixing: 2\n",
                          "leaf_projection: 0\n",
                          "grass_leaf_area_index: -1\n", "profile_exponent: nan\n",
                          "dry_grass_leaf_area_index: x\n", "unmown_share: 1.5\n",
                          "unmown_height_min_m: 0.2\n", "unmown_height_max_m: 0.3\n",
                          "unmown_height_min_m: 0\n"}) {
    why.clear();
    EXPECT_FALSE(r.parse(bad, &why)) << bad;
    EXPECT_FALSE(why.empty()) << bad;
    EXPECT_EQ(r.toString(), before.toString()) << "a rejected file must not change the config";
  }
  EXPECT_FALSE(r.load("/nonexistent/canopy.yaml", &why));
}

TEST(SimCanopy, UnmownPatchesRaiseTheCanopyOfTheirShareOnly) {
  // A lawn with a paved strip: the share counts grass cells only, supports stay, pavement and
  // the mown cells keep their heights, heights lie in the range and vary between patches.
  auto build = [](const CanopyConfig& c, size_t* raised) {
    World w(-20, -20, 800, 800, 0.05, Material::Grass);
    w.seed = 9;
    w.fillRect(-20, -20, 20, 20, Material::Grass, kCanopy, kCanopy);
    w.fillRect(-20, -1, 20, 1, Material::Asphalt, 0.0);
    *raised = w.applyUnmownPatches(c);
    w.setCanopy(c);
    w.finalize();
    return w;
  };
  CanopyConfig c;
  c.volume = false;  // the opaque top: a beam ends on the raised canopy's top (checked below)
  size_t raised0 = 0, raised = 0;
  const World mown = build(c, &raised0);
  EXPECT_EQ(raised0, 0u);  // the default: the scenario's heights
  c.unmown_share = 0.2;
  const World w = build(c, &raised);
  size_t grass = 0, tall = 0;
  double hmin = 1, hmax = 0;
  for (int iy = 0; iy < 800; ++iy)
    for (int ix = 0; ix < 800; ++ix) {
      const float support = w.cellHeight(ix, iy) - w.cellCanopy(ix, iy);
      ASSERT_NEAR(support, mown.cellHeight(ix, iy) - mown.cellCanopy(ix, iy), 1e-4);
      if (w.cellMaterial(ix, iy) != Material::Grass) {
        ASSERT_EQ(w.cellHeight(ix, iy), mown.cellHeight(ix, iy));
        continue;
      }
      ++grass;
      const double h = w.cellCanopy(ix, iy);
      if (h > kCanopy + 1e-3) {
        ++tall;
        hmin = std::min(hmin, h);
        hmax = std::max(hmax, h);
      } else {
        ASSERT_NEAR(h, kCanopy, 1e-3);
      }
    }
  EXPECT_EQ(tall, raised);
  EXPECT_NEAR(static_cast<double>(tall) / grass, 0.2, 0.005);
  EXPECT_GE(hmin, c.unmown_height_min_m - 1e-3);
  EXPECT_LE(hmax, c.unmown_height_max_m + 1e-3);
  EXPECT_GT(hmax - hmin, 0.02) << "patches differ in height";
  // a beam straight down onto an unmown cell returns from its raised canopy (opaque top)
  for (int iy = 0; iy < 800; iy += 7)
    for (int ix = 0; ix < 800; ix += 7) {
      if (w.cellCanopy(ix, iy) < 0.079) continue;
      const double x = -20 + (ix + 0.5) * 0.05, y = -20 + (iy + 0.5) * 0.05;
      RayHit hit;
      ASSERT_TRUE(w.raycast(Eigen::Vector3d(x, y, 1.0), Eigen::Vector3d(0, 0, -1), 5.0, &hit));
      EXPECT_NEAR(hit.range, 1.0 - w.cellHeight(ix, iy), 1e-3);
      return;
    }
  ADD_FAILURE() << "no unmown cell found";
}
