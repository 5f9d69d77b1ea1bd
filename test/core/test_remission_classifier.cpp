#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>

#include "vegetation_nav/core/remission_classifier.hpp"

using namespace vegetation_nav;

namespace {

/// Vegetation is brighter than street by a margin that depends on range and incidence, with
/// a near-range dip (so a single threshold fails, as in the paper's Fig. 3).
double boundary(double r, double i) { return 1500.0 + 800.0 * std::sin(r) - 600.0 * i; }

void makeSet(std::size_t n, std::uint64_t seed, std::vector<std::vector<double>>* X,
             std::vector<int>* y) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ur(0.3, 6.0), ui(0.0, 1.4), um(200.0, 4000.0);
  while (X->size() < n) {
    const double r = ur(rng), i = ui(rng), m = um(rng);
    const double b = boundary(r, i);
    if (std::fabs(m - b) < 60.0) continue;  // a margin, like separable classes
    X->push_back({r, i, m});
    y->push_back(m > b ? 1 : 0);
  }
}

std::shared_ptr<const SvmClassifier> trainModel() {
  static std::shared_ptr<const SvmClassifier> model;
  if (model) return model;
  std::vector<std::vector<double>> X;
  std::vector<int> y;
  makeSet(1500, 1, &X, &y);
  SvmTrainConfig c;
  c.log2_l_min = -4;
  c.log2_l_max = 0;
  c.log2_c_min = 2;
  c.log2_c_max = 10;
  c.log2_step = 2;
  std::string err;
  model = SvmClassifier::train(X, y, c, nullptr, &err);
  EXPECT_TRUE(model) << err;
  return model;
}

}  // namespace

TEST(RemissionConfig, Validates) {
  RemissionClassifierConfig c;
  EXPECT_TRUE(c.validate(nullptr));
  c.prior = 1.0;
  EXPECT_FALSE(c.validate(nullptr));
  c = RemissionClassifierConfig();
  c.lut_range_nodes = 1;
  EXPECT_FALSE(c.validate(nullptr));
  c = RemissionClassifierConfig();
  c.max_range = NAN;
  EXPECT_FALSE(c.validate(nullptr));
  EXPECT_THROW(RemissionClassifier{c}, std::invalid_argument);
}

TEST(RemissionClassifier, LutMatchesExactOnRandomPoints) {
  auto svm = trainModel();
  ASSERT_TRUE(svm);
  RemissionClassifier clf{RemissionClassifierConfig()};
  std::string err;
  ASSERT_TRUE(clf.setModel(svm, &err)) << err;
  EXPECT_GT(clf.lutBytes(), 0u);
  std::mt19937_64 rng(99);
  const RemissionFeatureBox& b = clf.box();
  EXPECT_LE(b.max[0], 5.0);
  std::uniform_real_distribution<double> ur(b.min[0], b.max[0]), ui(b.min[1], b.max[1]),
      um(b.min[2], b.max[2]);
  double max_err = 0.0, sum_err = 0.0;
  std::size_t agree = 0, n = 20000, correct = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double r = ur(rng), i = ui(rng), m = um(rng);
    RemissionOutcome o1, o2;
    const double pe = clf.probabilityExact(r, i, m, &o1);
    const double pl = clf.probabilityLut(r, i, m, &o2);
    ASSERT_EQ(o1, RemissionOutcome::Classified);
    ASSERT_EQ(o2, RemissionOutcome::Classified);
    max_err = std::max(max_err, std::fabs(pe - pl));
    sum_err += std::fabs(pe - pl);
    if ((pe >= 0.5) == (pl >= 0.5)) ++agree;
    if ((pe >= 0.5) == (m > boundary(r, i))) ++correct;
  }
  EXPECT_LT(sum_err / n, 0.01);
  EXPECT_GT(static_cast<double>(agree) / n, 0.99);
  EXPECT_GT(static_cast<double>(correct) / n, 0.9);  // the SVM learnt the boundary
  // The probability table is a different approximation of the same function.
  RemissionClassifierConfig pc;
  pc.lut_interpolate_logit = false;
  RemissionClassifier prob_clf(pc);
  ASSERT_TRUE(prob_clf.setModel(svm, &err));
  std::size_t agree_p = 0;
  for (std::size_t k = 0; k < 2000; ++k) {
    const double r = ur(rng), i = ui(rng), m = um(rng);
    if ((prob_clf.probabilityLut(r, i, m) >= 0.5) == (prob_clf.probabilityExact(r, i, m) >= 0.5))
      ++agree_p;
  }
  EXPECT_GT(agree_p, 1900u);
}

TEST(RemissionClassifier, GatesGivePriorAndAreCounted) {
  auto svm = trainModel();
  ASSERT_TRUE(svm);
  RemissionClassifierConfig c;
  c.prior = 0.3;
  RemissionClassifier clf(c);
  ASSERT_TRUE(clf.setModel(svm, nullptr));
  RemissionOutcome o;
  EXPECT_DOUBLE_EQ(clf.probability(5.5, 0.2, 3000, &o), 0.3);
  EXPECT_EQ(o, RemissionOutcome::BeyondRange);
  EXPECT_DOUBLE_EQ(clf.probability(2.0, 0.2, 1e6, &o), 0.3);
  EXPECT_EQ(o, RemissionOutcome::OutsideBox);
  EXPECT_DOUBLE_EQ(clf.probability(2.0, NAN, 3000, &o), 0.3);
  EXPECT_EQ(o, RemissionOutcome::Invalid);
  EXPECT_DOUBLE_EQ(clf.probabilityExact(2.0, -1.0, 3000, &o), 0.3);
  EXPECT_EQ(o, RemissionOutcome::OutsideBox);

  Sweep sw;
  sw.scans = 1;
  sw.beams = 5;
  sw.points.resize(5);
  for (auto& p : sw.points) {
    p.x = p.y = p.z = 0.0f;
    p.range = 2.0f;
    p.incidence = 0.3f;
    p.remission = 3500.0f;
  }
  sw.points[1].x = NAN;
  sw.points[2].range = 9.0f;
  sw.points[3].remission = 1e7f;
  sw.points[4].remission = 300.0f;
  std::vector<float> p;
  RemissionStats st;
  clf.classify(sw, &p, &st);
  ASSERT_EQ(p.size(), 5u);
  EXPECT_EQ(st.points, 5u);
  EXPECT_EQ(st.invalid, 1u);
  EXPECT_EQ(st.beyond_range, 1u);
  EXPECT_EQ(st.outside_box, 1u);
  EXPECT_EQ(st.classified, 2u);
  EXPECT_EQ(st.vegetation, 1u);
  EXPECT_GT(p[0], 0.5f);
  EXPECT_LT(p[4], 0.5f);
  EXPECT_FLOAT_EQ(p[1], 0.3f);
}

TEST(RemissionClassifier, LoadChecksModelKind) {
  auto svm = trainModel();
  ASSERT_TRUE(svm);
  const std::string prefix = "/tmp/vegnav_test_rem_" + std::to_string(::getpid());
  std::string err;
  RemissionClassifier clf{RemissionClassifierConfig()};
  EXPECT_FALSE(clf.load(prefix, &err));  // no file yet
  EXPECT_FALSE(clf.loaded());
  ASSERT_TRUE(svm->save(prefix, {{"sensor", "x"}}, &err)) << err;
  EXPECT_FALSE(clf.load(prefix, &err));  // no 'features' key
  EXPECT_NE(err.find("features"), std::string::npos) << err;
  ASSERT_TRUE(svm->save(prefix, RemissionClassifier::modelMetadata("lms291", "ptu", 5.0), &err));
  ASSERT_TRUE(clf.load(prefix, &err)) << err;
  EXPECT_EQ(clf.metadata().at("sensor"), "lms291");
  EXPECT_NEAR(clf.probability(2.0, 0.2, 3500), clf.probabilityExact(2.0, 0.2, 3500), 0.05);
  std::remove((prefix + ".model").c_str());
  std::remove((prefix + ".meta").c_str());
}
