// The remission scores evaluate_remission prints: a model trained on a separable synthetic set
// scores (near) perfectly on fresh points from the same law, inverted labels score 0, points
// beyond max_range count as no evidence, and the threshold baseline is split near/far.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "vegetation_nav/core/evaluation/remission_evaluation.hpp"

using namespace vegetation_nav;

namespace {

double boundary(double r, double i) { return 1500.0 + 800.0 * std::sin(r) - 600.0 * i; }

std::vector<LabelledPoint> points(std::size_t n, uint64_t seed, double r_max = 5.0) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ur(0.3, r_max), ui(0.0, 1.4), um(200.0, 4000.0);
  std::vector<LabelledPoint> out;
  while (out.size() < n) {
    const double r = ur(rng), i = ui(rng), m = um(rng);
    if (std::fabs(m - boundary(r, i)) < 60.0) continue;
    LabelledPoint p{float(r), float(i), float(m), 0.f, false, 0, Material::Asphalt};
    p.label = m > boundary(r, i) ? 1 : 0;
    p.material = p.label ? Material::Grass : Material::Asphalt;
    p.roughness = float(0.01 * p.label + 0.002 * (seed % 3));
    p.roughness_valid = true;
    out.push_back(p);
  }
  return out;
}

std::shared_ptr<const SvmClassifier> train(const std::vector<LabelledPoint>& pts) {
  std::vector<std::vector<double>> X;
  std::vector<int> y;
  for (const auto& p : pts) {
    X.push_back({p.range, p.incidence, p.remission});
    y.push_back(p.label);
  }
  SvmTrainConfig c;
  c.log2_l_min = -4;
  c.log2_l_max = 0;
  c.log2_c_min = 2;
  c.log2_c_max = 10;
  c.log2_step = 2;
  std::string err;
  std::shared_ptr<const SvmClassifier> m(SvmClassifier::train(X, y, c, nullptr, &err));
  EXPECT_TRUE(m) << err;
  return m;
}

/// The SVM settings of the baseline tests: small subsamples, the rest default.
SvmTrainConfig smallSvm(std::size_t samples) {
  SvmTrainConfig c;
  c.max_search_samples = samples;
  c.max_train_samples = samples;
  return c;
}

}  // namespace

TEST(RemissionEvaluation, ScoresReportsAndNoEvidence) {
  const auto train_pts = points(1500, 1);
  const auto svm = train(train_pts);
  ASSERT_TRUE(svm);
  RemissionClassifierConfig rc;
  rc.max_range = 4.0;  // the test reaches 5 m: the last metre is no evidence
  RemissionClassifier deployed(rc), unmasked(rc);
  std::string err;
  ASSERT_TRUE(deployed.setModel(svm, &err)) << err;
  ASSERT_TRUE(unmasked.setModel(svm, &err)) << err;
  auto test = points(2000, 2);
  std::size_t visited = 0;
  const RemissionScores s =
      scoreRemission(deployed, unmasked, test,
                     [&](const LabelledPoint&, double, RemissionOutcome, double) { ++visited; });
  EXPECT_EQ(visited, test.size());
  EXPECT_GT(s.outside_box, 200u);
  EXPECT_EQ(s.lut.total() + s.outside_box + s.uncovered, test.size());
  EXPECT_GT(s.lut.precision(), 0.97);
  EXPECT_GT(s.lut.recall(), 0.97);
  EXPECT_EQ(s.materials.binary().tp, s.lut.tp);
  const std::string r = s.report();
  EXPECT_NE(r.find("remission_precision: "), std::string::npos);
  EXPECT_NE(r.find("remission_errors_grass: "), std::string::npos) << r;
  // The same points with every label flipped: nothing is right.
  for (auto& p : test) p.label = 1 - p.label;
  const RemissionScores flipped = scoreRemission(deployed, unmasked, test);
  EXPECT_LT(flipped.lut.accuracy(), 0.03);
}

TEST(RemissionEvaluation, BaselinesSplitNearAndFar) {
  const auto train_pts = points(800, 3);
  const auto test = points(800, 4);
  const SvmTrainConfig c = smallSvm(400);
  BaselineScores b;
  std::string err;
  ASSERT_TRUE(scoreBaselines(train_pts, test, c, &b, &err)) << err;
  EXPECT_EQ(b.threshold_near.total() + b.threshold_far.total(), test.size());
  EXPECT_GT(b.threshold_near.total(), 0u);
  EXPECT_GT(b.threshold_far.total(), 0u);
  EXPECT_EQ(b.range_difference.total(), test.size());
  EXPECT_EQ(b.best_threshold_near.total(), b.threshold_near.total());
  EXPECT_EQ(b.best_threshold_all.total(), test.size());
  // The best threshold is fitted for training accuracy; the class-mean rule cannot beat it.
  EXPECT_GE(b.best_threshold.training_accuracy, b.threshold.training_accuracy);
  EXPECT_DOUBLE_EQ(b.threshold.threshold,
                   0.5 * (b.threshold.mean_vegetation + b.threshold.mean_street));
  EXPECT_GE(b.near_vegetation_in_far_street, 0.0);
  EXPECT_LE(b.near_vegetation_in_far_street, 1.0);
  const std::string r = b.report();
  EXPECT_NE(r.find("threshold_accuracy_near: "), std::string::npos) << r;
  EXPECT_NE(r.find("best_threshold_accuracy_near: "), std::string::npos) << r;
  EXPECT_NE(r.find("near_vegetation_in_far_street: "), std::string::npos) << r;
  EXPECT_NE(r.find("range_difference_accuracy: "), std::string::npos) << r;
}

// The paper's Fig. 2-3 situation by hand: near vegetation as dark as far street. The class
// means put the threshold between far street and far vegetation, so the near vegetation is
// called street; the best threshold cannot help either, as near vegetation and far street
// share their values.
TEST(RemissionEvaluation, NearVegetationAsDarkAsFarStreetFailsTheThreshold) {
  std::vector<LabelledPoint> pts;
  auto add = [&](float range, float remission, int label) {
    LabelledPoint p{
        range, 0.5f, remission, 0.f, true, label, label ? Material::Grass : Material::Asphalt};
    p.roughness = 0.01f * label;
    pts.push_back(p);
  };
  for (int i = 0; i < 50; ++i) {
    add(4.0f, 400.0f + 4.0f * i, 0);    // far street 400..596
    add(4.5f, 3000.0f + 10.0f * i, 1);  // far vegetation
    add(1.5f, 100.0f + 2.0f * i, 0);    // near street, darker still
    add(1.5f, 450.0f + 2.0f * i, 1);    // near vegetation 450..548: inside far street's range
  }
  const SvmTrainConfig c = smallSvm(200);
  BaselineScores b;
  std::string err;
  ASSERT_TRUE(scoreBaselines(pts, pts, c, &b, &err)) << err;
  EXPECT_DOUBLE_EQ(b.near_vegetation_in_far_street, 1.0);
  EXPECT_NEAR(b.threshold_near.accuracy(), 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(b.threshold_far.accuracy(), 1.0);
  EXPECT_LT(b.best_threshold_all.accuracy(), 0.9);
  // Brighter near vegetation (1500..1598) leaves far street's range and the near range.
  for (auto& p : pts)
    if (p.range < 3.0f && p.label == 1) p.remission += 1050.0f;
  BaselineScores brighter;
  ASSERT_TRUE(scoreBaselines(pts, pts, c, &brighter, &err)) << err;
  EXPECT_DOUBLE_EQ(brighter.near_vegetation_in_far_street, 0.0);
  EXPECT_GT(brighter.best_threshold_all.accuracy(), 0.99);
  EXPECT_GT(brighter.threshold_near.accuracy(), 0.99);
}
