// The lookup table's refined cells (RemissionClassifierConfig::lut_refine): on a table too
// coarse for its model, refinement must hold the label where plain interpolation fails, never
// change what is covered, and agree across the three lookup paths.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

#include "vegetation_nav/core/remission/remission_classifier.hpp"

using namespace vegetation_nav;

namespace {

/// A wavy boundary in (range, remission), tilted by incidence.
double boundary(double r, double i) { return 1800.0 + 900.0 * std::sin(2.5 * r) - 500.0 * i; }

std::shared_ptr<const SvmClassifier> sharpModel() {
  static std::shared_ptr<const SvmClassifier> model;
  if (model) return model;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> ur(0.3, 5.0), ui(0.0, 1.4), um(100.0, 4000.0);
  std::vector<std::vector<double>> X;
  std::vector<int> y;
  while (X.size() < 1500) {
    const double r = ur(rng), i = ui(rng), m = um(rng);
    X.push_back({r, i, m});
    y.push_back(m > boundary(r, i) ? 1 : 0);
  }
  SvmTrainConfig c;
  c.log2_l_min = -4;
  c.log2_l_max = -3;
  c.log2_c_min = 6;
  c.log2_c_max = 8;
  c.log2_step = 2;
  std::string err;
  model = SvmClassifier::train(X, y, c, nullptr, &err);
  EXPECT_TRUE(model) << err;
  return model;
}

/// A table far too coarse for the model, so that plain interpolation visibly fails.
RemissionClassifierConfig coarse(bool refine) {
  RemissionClassifierConfig c;
  c.lut_range_nodes = 8;
  c.lut_incidence_nodes = 5;
  c.lut_remission_nodes = 12;
  c.lut_refine = refine;
  return c;
}

struct Agreement {
  std::size_t n = 0, flips = 0;
  double max_err = 0.0;
};

Agreement compare(const RemissionClassifier& clf, std::uint64_t seed, std::size_t n) {
  const RemissionFeatureBox& b = clf.box();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Agreement a;
  for (std::size_t k = 0; k < n; ++k) {
    float x[3];
    for (int j = 0; j < 3; ++j) x[j] = static_cast<float>(b.min[j] + u(rng) * (b.max[j] - b.min[j]));
    RemissionOutcome o1, o2;
    const double pl = clf.probabilityLut(x[0], x[1], x[2], &o1);
    const double pe = clf.probabilityExact(x[0], x[1], x[2], &o2);
    EXPECT_EQ(o1, o2);
    if (o1 != RemissionOutcome::Classified) continue;
    ++a.n;
    a.flips += (pl >= 0.5) != (pe >= 0.5);
    a.max_err = std::max(a.max_err, std::fabs(pl - pe));
  }
  return a;
}

}  // namespace

TEST(RemissionLut, RefineConfigValidates) {
  RemissionClassifierConfig c;
  c.lut_refine_max_factor = 6;  // not a power of 2
  EXPECT_FALSE(c.validate(nullptr));
  c = RemissionClassifierConfig();
  c.lut_refine_boundary_error = 0.0;
  EXPECT_FALSE(c.validate(nullptr));
  c = RemissionClassifierConfig();
  c.lut_refine_max_mb = 40.0;  // the cell codes address 32 MB
  EXPECT_FALSE(c.validate(nullptr));
  c = RemissionClassifierConfig();
  c.lut_refine_band = NAN;
  EXPECT_FALSE(c.validate(nullptr));
}

TEST(RemissionLut, RefinedCellsHoldTheLabelWherePlainInterpolationFails) {
  auto svm = sharpModel();
  ASSERT_TRUE(svm);
  std::string err;
  RemissionClassifier plain(coarse(false)), refined(coarse(true));
  ASSERT_TRUE(plain.setModel(svm, &err)) << err;
  ASSERT_TRUE(refined.setModel(svm, &err)) << err;
  EXPECT_EQ(plain.lutRefinedCells(), 0u);
  EXPECT_GT(refined.lutRefinedCells(), 0u);
  EXPECT_GT(refined.lutRefineBytes(), 0u);
  const Agreement p = compare(plain, 7, 40000), r = compare(refined, 7, 40000);
  ASSERT_GT(p.n, 30000u);
  // The plain table fails visibly (else this test would prove nothing) ...
  EXPECT_GT(p.flips, 40u);
  EXPECT_GT(p.max_err, 0.2);
  // ... the refined one holds the label and the probability.
  EXPECT_LE(static_cast<double>(r.flips) / r.n, 0.0005) << r.flips << " of " << r.n;
  EXPECT_LT(r.flips * 10, p.flips);
  EXPECT_LT(r.max_err, 0.05);
  // The same in the logit table.
  RemissionClassifierConfig lc = coarse(true);
  lc.lut_interpolate_logit = true;
  RemissionClassifier logit(lc);
  ASSERT_TRUE(logit.setModel(svm, &err)) << err;
  const Agreement l = compare(logit, 8, 20000);
  EXPECT_LE(static_cast<double>(l.flips) / l.n, 0.0005) << l.flips << " of " << l.n;
  EXPECT_LT(l.max_err, 0.05);
}

TEST(RemissionLut, AllLookupPathsGiveTheSameValueInRefinedCells) {
  auto svm = sharpModel();
  ASSERT_TRUE(svm);
  std::string err;
  RemissionClassifier clf(coarse(true));
  ASSERT_TRUE(clf.setModel(svm, &err)) << err;
  const RemissionFeatureBox& b = clf.box();
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Sweep sw;
  sw.scans = 1;
  std::vector<float> rim;
  for (int tries = 0; tries < 200000 && sw.points.size() < 500; ++tries) {
    float x[3];
    for (int j = 0; j < 3; ++j) x[j] = static_cast<float>(b.min[j] + u(rng) * (b.max[j] - b.min[j]));
    if (clf.lutCellKind(x[0], x[1], x[2]) != 1) continue;  // refined cells only
    SweepPoint p;
    p.x = p.y = p.z = 0.0f;
    p.range = x[0];
    p.incidence = x[1];
    p.remission = x[2];
    sw.points.push_back(p);
    rim.insert(rim.end(), x, x + 3);
  }
  ASSERT_EQ(sw.points.size(), 500u);  // refined cells are common on this model
  sw.beams = static_cast<uint32_t>(sw.points.size());
  std::vector<float> batch(sw.points.size()), swept;
  clf.probabilityLut(rim.data(), sw.points.size(), batch.data());
  RemissionStats st;
  clf.classify(sw, &swept, &st);
  EXPECT_EQ(st.classified, sw.points.size());
  for (std::size_t k = 0; k < sw.points.size(); ++k) {
    const SweepPoint& p = sw.points[k];
    EXPECT_EQ(batch[k], swept[k]);
    EXPECT_EQ(static_cast<float>(clf.probabilityLut(p.range, p.incidence, p.remission)), batch[k]);
  }
}

TEST(RemissionLut, BoundaryCellsBeyondTheBudgetAreEvaluatedExactly) {
  auto svm = sharpModel();
  ASSERT_TRUE(svm);
  std::string err;
  RemissionClassifierConfig c = coarse(true);
  c.lut_refine_max_mb = 0.0;  // no sub-tables at all
  RemissionClassifier clf(c);
  ASSERT_TRUE(clf.setModel(svm, &err)) << err;
  EXPECT_EQ(clf.lutRefinedCells(), 0u);
  EXPECT_GT(clf.lutExactCells(), 0u);
  const RemissionFeatureBox& b = clf.box();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::size_t exact = 0;
  for (int k = 0; k < 20000; ++k) {
    float x[3];
    for (int j = 0; j < 3; ++j) x[j] = static_cast<float>(b.min[j] + u(rng) * (b.max[j] - b.min[j]));
    if (clf.lutCellKind(x[0], x[1], x[2]) != 2) continue;
    ++exact;
    EXPECT_EQ(clf.probabilityLut(x[0], x[1], x[2]),
              static_cast<float>(clf.probabilityExact(x[0], x[1], x[2])));
  }
  EXPECT_GT(exact, 100u);
  const Agreement a = compare(clf, 9, 20000);
  EXPECT_LE(static_cast<double>(a.flips) / a.n, 0.0005) << a.flips << " of " << a.n;
}

TEST(RemissionLut, RefinementNeverChangesWhatIsCovered) {
  auto svm = sharpModel();
  ASSERT_TRUE(svm);
  // A mask with holes: every third bin empty.
  RemissionCoverage cov;
  for (int j = 0; j < 3; ++j) {
    cov.bins[j] = 6;
    cov.min[j] = svm->scaling().min[static_cast<std::size_t>(j)];
    cov.max[j] = svm->scaling().max[static_cast<std::size_t>(j)];
  }
  cov.occupied.resize(6 * 6 * 6);
  for (std::size_t k = 0; k < cov.occupied.size(); ++k) cov.occupied[k] = k % 3 != 0;
  std::string err;
  RemissionClassifier plain(coarse(false)), refined(coarse(true));
  ASSERT_TRUE(plain.setModel(svm, &err, &cov)) << err;
  ASSERT_TRUE(refined.setModel(svm, &err, &cov)) << err;
  EXPECT_GT(refined.lutRefinedCells(), 0u);
  const RemissionFeatureBox& b = refined.box();
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::size_t uncovered = 0;
  for (int k = 0; k < 20000; ++k) {
    float x[3];
    for (int j = 0; j < 3; ++j) x[j] = static_cast<float>(b.min[j] + u(rng) * (b.max[j] - b.min[j]));
    RemissionOutcome op, orf;
    plain.probabilityLut(x[0], x[1], x[2], &op);
    refined.probabilityLut(x[0], x[1], x[2], &orf);
    EXPECT_EQ(op, orf);
    uncovered += orf == RemissionOutcome::Uncovered;
  }
  EXPECT_GT(uncovered, 1000u);
}
