// Remission model properties: monotone where physics says so, classes overlapping when range
// is ignored (and a single mean threshold failing in the near range), separable with range and
// incidence on a world the thresholds were not fitted on; the sensor config files parse.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <vector>

#include "vegetation_nav/core/sim/sensor_model.hpp"
#include "vegetation_nav/core/sim/simulator.hpp"

using namespace vegetation_nav;
using namespace vegetation_nav::sim;

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct Sample {
  float range, incidence, remission;
  bool veg;
  Material m;
};

// Ground returns within 5 m (the paper's classifier range) with their true class.
class Collect : public SimSink {
 public:
  std::vector<Sample> s;
  void onScan(const SimScan& scan) override {
    for (size_t i = 0; i < scan.scan.ranges.size(); ++i) {
      const float r = scan.scan.ranges[i];
      const Material m = scan.truth_material[i];
      if (!std::isfinite(r) || r > 5.0f || !(isVegetation(m) || isStreet(m))) continue;
      // a footprint across a lawn edge is neither class (as in simulateSweeps' truth)
      if (i < scan.truth_mixed_footprint.size() && scan.truth_mixed_footprint[i]) continue;
      s.push_back({r, scan.truth_incidence[i], scan.scan.intensities[i], isVegetation(m), m});
    }
  }
};

std::vector<Sample> simulate(const std::string& scenario, uint64_t seed, double duration) {
  SimConfig c;
  c.scenario = scenario;
  c.seed = seed;
  c.duration = duration;
  Simulator sim(c);
  Collect k;
  std::string err;
  EXPECT_TRUE(sim.run(k, nullptr, &err)) << err;
  return k.s;
}

// Best single threshold "vegetation if remission > t": its accuracy on `s`.
double bestThresholdAccuracy(std::vector<Sample> s) {
  std::sort(s.begin(), s.end(),
            [](const Sample& a, const Sample& b) { return a.remission < b.remission; });
  long veg = 0;
  for (const auto& x : s) veg += x.veg;
  long err = static_cast<long>(s.size()) - veg, best = err;
  for (const auto& x : s) {
    err += x.veg ? 1 : -1;
    best = std::min(best, err);
  }
  return 1.0 - static_cast<double>(best) / s.size();
}
}  // namespace

TEST(SimSensor, DefaultsValidateAndConfigFilesParse) {
  LaserSensorConfig d;
  std::string why;
  EXPECT_TRUE(d.validate(&why)) << why;
  EXPECT_EQ(d.beams, 181);
  EXPECT_NEAR(d.angleIncrement(), 1.0 * kDeg, 1e-12);
  EXPECT_NEAR(d.angleMin(), -90.0 * kDeg, 1e-12);
  EXPECT_NEAR(d.scanTime(), 1.0 / 75.0, 1e-12);
  // the shipped LMS291 file is exactly the built-in default
  LaserSensorConfig f;
  ASSERT_TRUE(f.load("../config/sensors/lms291.yaml", &why)) << why;
  EXPECT_EQ(f.toString(), d.toString());
  // another scanner is only a config file
  LaserSensorConfig u;
  ASSERT_TRUE(u.load("../config/sensors/utm30lx.yaml", &why)) << why;
  EXPECT_EQ(u.beams, 1081);
  EXPECT_NEAR(u.angleIncrement(), 0.25 * kDeg, 1e-9);
  EXPECT_NEAR(u.scan_rate_hz, 40.0, 1e-12);
  EXPECT_NE(u.name, d.name);
  EXPECT_DOUBLE_EQ(u.near_floor, 0.0);  // a file that names it keeps its own response
}

// The near-range response (issue 12): its floor keeps the received power flat close to the
// scanner, it rises steeply to a peak near 3 m, and vegetation 1-2 m away reads as dark as
// street 4-5 m away (the paper's Fig. 2), where 1/R^2 alone would make it the brightest.
TEST(SimSensor, NearRangeResponseDarkensNearVegetation) {
  const LaserSensorConfig d;
  std::string why;
  EXPECT_GT(d.near_floor, 0.0);
  // below the knee the floor holds the power (N / R^2) within 30 % from 0.5 to 1 m, where
  // without it the power would fall by 2^(k - 2) towards the scanner; it rises beyond
  LaserSensorConfig no_floor = d;
  no_floor.near_floor = 0.0;
  const double p05 = relativePower(d, 0.5, 0.5), p10 = relativePower(d, 0.5, 1.0);
  EXPECT_NEAR(p10 / p05, 1.0, 0.3);
  EXPECT_GT(relativePower(no_floor, 0.5, 1.0) / relativePower(no_floor, 0.5, 0.5), 10.0);
  EXPECT_GT(relativePower(d, 0.5, 3.0), 20.0 * p10);
  EXPECT_GT(relativePower(d, 0.5, 3.0), relativePower(d, 0.5, 5.0));
  EXPECT_NEAR(nearRangeResponse(d, 100.0),
              d.near_floor + (1.0 - d.near_floor) * nearRangeResponse(no_floor, 100.0), 1e-12);
  // near vegetation reads as dark as street 4-5 m away
  const double veg_near = expectedRemission(d, Material::Grass, 1.2, 70 * kDeg);
  const double street_far = expectedRemission(d, Material::Asphalt, 4.5, 84 * kDeg);
  EXPECT_LT(veg_near, 2.0 * street_far);
  // and at the same range it stays well apart from street (the SVM's range feature)
  EXPECT_GT(veg_near, 3.0 * expectedRemission(d, Material::Asphalt, 1.2, 70 * kDeg));
  LaserSensorConfig bad;
  EXPECT_FALSE(bad.parse("near_floor: 1\n", &why));
  EXPECT_NE(why.find("near_floor"), std::string::npos) << why;
  EXPECT_FALSE(bad.parse("near_floor: -0.1\n", &why));
}

TEST(SimSensor, BadConfigsAreRejectedWithAReason) {
  LaserSensorConfig c;
  std::string why;
  EXPECT_FALSE(c.parse("beems: 181\n", &why));
  EXPECT_NE(why.find("unknown key"), std::string::npos) << why;
  EXPECT_FALSE(c.parse("beams: 0\n", &why));
  EXPECT_FALSE(c.parse("range_max: abc\n", &why));
  EXPECT_FALSE(c.parse("grass.reflectance: 1.5\n", &why));
  EXPECT_FALSE(c.parse("range_min: 10\nrange_max: 5\n", &why));
  EXPECT_FALSE(c.load("/nonexistent.yaml", &why));
  // a failed parse leaves the config untouched
  EXPECT_EQ(c.toString(), LaserSensorConfig().toString());
  EXPECT_TRUE(c.parse("grass.reflectance: 0.45\n", &why)) << why;
  EXPECT_DOUBLE_EQ(c.of(Material::Grass).reflectance, 0.45);
}

TEST(SimSensor, RemissionIsMonotoneWherePhysicsSaysSo) {
  const LaserSensorConfig s;
  // detector: monotone, saturating below remission_max
  double prev = -1;
  for (double p = 0; p < 5; p += 0.01) {
    const double r = remissionFromPower(s, p);
    EXPECT_GT(r, prev);
    EXPECT_LT(r, s.remission_max);
    prev = r;
  }
  // Lambertian (dry asphalt, no specular / retro): falls with incidence at any range
  for (double R : {1.0, 3.0, 8.0}) {
    prev = 1e18;
    for (double a = 0; a < 88 * kDeg; a += 2 * kDeg) {
      const double r = expectedRemission(s, Material::Asphalt, R, a, 0.5, 0.0);
      EXPECT_LT(r, prev) << "R " << R << " alpha " << a / kDeg;
      prev = r;
    }
  }
  // grass (volume scattering) keeps more of its signal at grazing incidence than asphalt
  auto keep = [&](Material m) {
    return effectiveReflectance(s.of(m), 75 * kDeg, 0.5, 0) /
           effectiveReflectance(s.of(m), 0.0, 0.5, 0);
  };
  EXPECT_GT(keep(Material::Grass), 1.5 * keep(Material::Asphalt));
  // range: rises through the near range, falls (like 1/R^2) beyond the peak
  prev = 0;
  for (double R = 0.3; R < 2.5; R += 0.1) {
    const double r = expectedRemission(s, Material::Grass, R, 60 * kDeg);
    EXPECT_GT(r, prev) << R;
    prev = r;
  }
  prev = 1e18;
  for (double R = 4.5; R < 40; R += 0.5) {
    const double r = expectedRemission(s, Material::Grass, R, 60 * kDeg);
    EXPECT_LT(r, prev) << R;
    prev = r;
  }
  const double p10 = relativePower(s, 0.5, 10.0), p20 = relativePower(s, 0.5, 20.0);
  EXPECT_NEAR(p10 / p20, 4.0, 0.05);
  // wet asphalt is darker off the specular lobe, brighter inside it
  EXPECT_LT(expectedRemission(s, Material::Asphalt, 3, 70 * kDeg, 0.5, 1.0),
            expectedRemission(s, Material::Asphalt, 3, 70 * kDeg, 0.5, 0.0));
  EXPECT_GT(expectedRemission(s, Material::Asphalt, 3, 0.0, 0.5, 1.0),
            expectedRemission(s, Material::Asphalt, 3, 0.0, 0.5, 0.0));
  // glass-bead paint is retro-reflective: brighter than grass at the same geometry
  EXPECT_GT(expectedRemission(s, Material::Paint, 3, 80 * kDeg),
            expectedRemission(s, Material::Grass, 3, 80 * kDeg));
}

TEST(SimSensor, ClassesOverlapWithoutRangeAndSeparateWithIt) {
  const std::vector<Sample> train = simulate("training", 11, 150.0);
  const std::vector<Sample> test = simulate("training", 12, 150.0);
  ASSERT_GT(train.size(), 20000u);
  ASSERT_GT(test.size(), 20000u);
  // 1) ignoring range: the paper's mean threshold (midpoint of the class means) fails in the
  //    near range: much near-range vegetation reads darker than far street
  double mv = 0, ms = 0, nv = 0, ns = 0;
  for (const auto& x : train) {
    (x.veg ? mv : ms) += x.remission;
    (x.veg ? nv : ns) += 1;
  }
  const double thr = 0.5 * (mv / nv + ms / ns);
  long near_veg = 0, near_veg_ok = 0, near_ok = 0, far_n = 0, far_ok = 0;
  std::vector<Sample> near;
  for (const auto& x : test) {
    const bool ok = (x.remission > thr) == x.veg;
    if (x.range >= 3.0) {
      ++far_n;
      far_ok += ok;
      continue;
    }
    near.push_back(x);
    near_ok += ok;
    if (x.veg) {
      ++near_veg;
      near_veg_ok += x.remission > thr;
    }
  }
  ASSERT_GT(near_veg, 1000);
  ASSERT_GT(far_n, 1000);
  EXPECT_LT(static_cast<double>(near_veg_ok) / near_veg, 0.85);
  // "especially in the near range": the rule does better beyond 3 m than within
  const double near_acc = static_cast<double>(near_ok) / near.size();
  const double far_acc = static_cast<double>(far_ok) / far_n;
  std::printf("mean-threshold accuracy near %.4f far %.4f\n", near_acc, far_acc);
  EXPECT_GT(far_acc, near_acc + 0.05);
  // even the best possible single threshold cannot separate the near range
  EXPECT_LT(bestThresholdAccuracy(near), 0.95);

  // 2) with range and incidence: a per-(range, incidence)-bin threshold fitted on one seed
  //    separates another seed. Retro-reflective paint sits ABOVE grass (a band the SVM can
  //    model but a single upper threshold cannot), so it is left out of this simple check, and
  //    so are curbs, the street/grass border, which evaluate_remission leaves out by default
  //    as the paper does (their faces, seen at 20-40 deg, are as bright as grass).
  auto key = [](const Sample& x) {
    return static_cast<int>(x.range / 0.25) * 100 + static_cast<int>(x.incidence / (5 * kDeg));
  };
  std::map<int, std::vector<Sample>> bins;
  auto checked = [](const Sample& x) { return x.m != Material::Paint && x.m != Material::Curb; };
  for (const auto& x : train)
    if (checked(x)) bins[key(x)].push_back(x);
  std::map<int, double> t;
  for (auto& b : bins) {
    auto& v = b.second;
    std::sort(v.begin(), v.end(),
              [](const Sample& a, const Sample& c) { return a.remission < c.remission; });
    long veg = 0;
    for (const auto& x : v) veg += x.veg;
    long err = static_cast<long>(v.size()) - veg, best = err;
    double bt = -1;
    for (const auto& x : v) {
      err += x.veg ? 1 : -1;
      if (err < best) {
        best = err;
        bt = x.remission;
      }
    }
    // The best split above the brightest sample means "all street": brighter test points are
    // street too, not vegetation (a sparse all-street bin would otherwise call them vegetation).
    if (bt >= v.back().remission) bt = std::numeric_limits<double>::infinity();
    t[b.first] = bt;
  }
  long ok = 0, n = 0;
  for (const auto& x : test) {
    if (!checked(x)) continue;
    auto it = t.find(key(x));
    if (it == t.end()) continue;
    ++n;
    ok += (x.remission > it->second) == x.veg;
  }
  ASSERT_GT(n, 20000);
  EXPECT_GT(static_cast<double>(ok) / n, 0.99);
}
