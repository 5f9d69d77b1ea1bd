// The shared evaluation core: confusion ratios and Table I, the per-material breakdown, errors
// by border distance, the exact border distance transform and truth-row alignment by stamp.
#include <gtest/gtest.h>

#include <cmath>

#include "vegetation_nav/core/evaluation/border_distance.hpp"
#include "vegetation_nav/core/evaluation/confusion.hpp"
#include "vegetation_nav/core/evaluation/truth_rows.hpp"

using namespace vegetation_nav;

TEST(BinaryConfusion, RatiosAndTable) {
  BinaryConfusion c;
  c.add(true, true, 90);
  c.add(false, true, 10);
  c.add(true, false, 30);
  c.add(false, false, 70);
  EXPECT_DOUBLE_EQ(c.precision(), 0.9);
  EXPECT_DOUBLE_EQ(c.recall(), 0.75);
  EXPECT_DOUBLE_EQ(c.accuracy(), 0.8);
  EXPECT_DOUBLE_EQ(c.streetRecall(), 0.875);
  const std::string r = c.report("map_");
  EXPECT_NE(r.find("map_precision: 0.900000\n"), std::string::npos) << r;
  EXPECT_NE(r.find("map_table_street_as_veg: 10\n"), std::string::npos) << r;
  BinaryConfusion empty;
  EXPECT_EQ(empty.precision(), 0.0);
  c += c;
  EXPECT_EQ(c.total(), 400u);
}

TEST(MaterialConfusion, BreakdownAndBinary) {
  MaterialConfusion m;
  m.add(Material::Grass, true, 5);
  m.add(Material::Asphalt, true, 2);
  m.add(Material::Asphalt, false, 8);
  m.add(Material::Wall, true, 3);                   // not scored in binary()
  m.add(static_cast<Material>(200), true, 1);       // corrupt id -> None, no overflow
  const BinaryConfusion b = m.binary();
  EXPECT_EQ(b.tp, 5u);
  EXPECT_EQ(b.fp, 2u);
  EXPECT_EQ(b.tn, 8u);
  EXPECT_EQ(b.fn, 0u);
  const std::string r = m.report("p_");
  EXPECT_NE(r.find("p_asphalt_as_vegetation: 2\n"), std::string::npos) << r;
  EXPECT_NE(r.find("p_wall_as_vegetation: 3\n"), std::string::npos) << r;
  EXPECT_EQ(m.as_vegetation[0], 1u);
}

TEST(ErrorsByBorderDistance, CumulativeBins) {
  ErrorsByBorderDistance e(0.1, 0.5);
  e.add(0.05, false, true);  // fp near the border
  e.add(0.25, true, false);  // fn
  e.add(3.0, false, true);   // fp far away
  e.add(std::nan(""), false, true);  // unknown distance: ignored
  EXPECT_EQ(e.falsePositivesWithin(0.1), 1u);
  EXPECT_EQ(e.falseNegativesWithin(0.2), 0u);
  EXPECT_EQ(e.falseNegativesWithin(0.3), 1u);
  const std::string r = e.report("");
  EXPECT_NE(r.find("fp_total: 2\n"), std::string::npos) << r;
}

TEST(BorderDistanceMap, ExactDistanceToTheOtherClass) {
  // 4 m x 2 m at 0.05 m: grass for x < 1 m, asphalt beyond.
  sim::World w(0.0, 0.0, 80, 40, 0.05, Material::Asphalt);
  w.fillRect(0.0, 0.0, 0.999, 2.0, Material::Grass, 0.0);
  w.finalize();
  const BorderDistanceMap d(w);
  // Cell centres: grass cell 19 (x = 0.975) borders asphalt cell 20 (x = 1.025).
  EXPECT_NEAR(d.at(0.975, 1.0), 0.05, 1e-6);
  EXPECT_NEAR(d.at(1.025, 1.0), 0.05, 1e-6);
  EXPECT_NEAR(d.at(2.025, 1.0), 1.05, 1e-6);
  EXPECT_NEAR(d.at(0.025, 0.025), 1.0, 1e-6);  // cell 0 -> cell 20
  EXPECT_TRUE(std::isnan(d.at(-1.0, 1.0)));
  sim::World one(0.0, 0.0, 10, 10, 0.1, Material::Asphalt);
  one.finalize();
  EXPECT_TRUE(std::isinf(BorderDistanceMap(one).at(0.5, 0.5)));
}

namespace {
Sweep twoRowSweep(double t0, double t1) {
  Sweep s;
  s.scans = 2;
  s.beams = 3;
  s.points.resize(6);
  s.rows.resize(2);
  s.rows[0].stamp = t0;
  s.rows[1].stamp = t1;
  for (uint32_t r = 0; r < 2; ++r)
    for (uint32_t b = 0; b < 3; ++b) {
      SweepPoint& p = s.at(r, b);
      p.x = p.y = p.z = 0.f;
      p.range = 1.f + r + 0.1f * b;
    }
  s.at(1, 2).x = std::nanf("");  // an invalid point's range is not compared
  return s;
}
}  // namespace

TEST(TruthRows, MatchesRowsByStampAndVerifiesRanges) {
  TruthRows t;
  t.add(0.5, {Material::Grass, Material::Grass, Material::Grass}, {9.f, 9.f, 9.f});  // older
  t.add(1.0, {Material::Grass, Material::Asphalt, Material::Grass}, {1.f, 1.1f, 1.2f});
  t.add(1.1, {Material::Asphalt, Material::Asphalt, Material::Curb}, {2.f, 2.1f, 77.f});
  t.add(1.2, {Material::Asphalt, Material::Asphalt, Material::Asphalt}, {3.f, 3.f, 3.f});
  std::vector<Material> truth;
  ASSERT_TRUE(t.match(twoRowSweep(1.0, 1.1), &truth));
  EXPECT_EQ(truth[1], Material::Asphalt);
  EXPECT_EQ(truth[5], Material::Curb);
  EXPECT_EQ(t.rowsMatched(), 2u);
  EXPECT_EQ(t.pending(), 1u);  // lines up to the sweep's end are consumed
  // A row whose ranges differ is another line: refused, not mislabelled.
  t.add(2.0, {Material::Grass, Material::Grass, Material::Grass}, {1.f, 5.f, 1.2f});
  EXPECT_FALSE(t.match(twoRowSweep(2.0, 2.1), &truth));
  EXPECT_EQ(t.rowsMismatched(), 1u);
  EXPECT_EQ(t.rowsWithoutTruth(), 1u);
  EXPECT_EQ(truth[0], Material::None);
}

TEST(TruthRows, NoiseFreeTruthMatchesWithinAgreementShare) {
  // 10 beams; truth ranges differ at one beam (a mixed pixel): 90 % agreement is enough.
  Sweep s;
  s.scans = 1;
  s.beams = 10;
  s.points.resize(10);
  s.rows.resize(1);
  s.rows[0].stamp = 3.0;
  std::vector<float> truth_range(10);
  for (uint32_t b = 0; b < 10; ++b) {
    SweepPoint& p = s.at(0, b);
    p.x = p.y = p.z = 0.f;
    p.range = 2.f + 0.1f * b;
    truth_range[b] = p.range + 0.02f;
  }
  truth_range[4] = 9.f;
  std::vector<Material> truth;
  TruthRows strict;
  strict.add(3.0, std::vector<Material>(10, Material::Grass), truth_range);
  EXPECT_FALSE(strict.match(s, &truth));  // 1 mm, every beam
  TruthRows lenient(100, 0.5f, 0.9);
  lenient.add(3.0, std::vector<Material>(10, Material::Grass), truth_range);
  EXPECT_TRUE(lenient.match(s, &truth));
  TruthRows too_few(100, 0.5f, 0.95);
  too_few.add(3.0, std::vector<Material>(10, Material::Grass), truth_range);
  EXPECT_FALSE(too_few.match(s, &truth));
}
