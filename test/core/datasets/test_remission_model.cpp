// trainRemissionModel / selfSupervisedRemissionSet: the one in-memory model path of the
// evaluate_* tools (evaluate_map, evaluate_navigation).
#include <gtest/gtest.h>

#include <random>

#include "vegetation_nav/core/datasets/remission_model.hpp"

using namespace vegetation_nav;

namespace {
// Vegetation reflects less at the same range and incidence (the paper's Fig. 3 in miniature).
RemissionTrainingSet syntheticSet(std::size_t n) {
  RemissionTrainingSet s;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> range(1.0, 5.0), inc(0.2, 1.2), noise(-40.0, 40.0);
  for (std::size_t i = 0; i < n; ++i) {
    const int veg = static_cast<int>(i % 2);
    const double r = range(rng), a = inc(rng);
    s.X.push_back({r, a, (veg ? 250.0 : 450.0) - 20.0 * r + noise(rng)});
    s.y.push_back(veg);
  }
  return s;
}
}  // namespace

TEST(RemissionModel, TrainsAClassifierWithItsCoverage) {
  const RemissionTrainingSet set = syntheticSet(600);
  EXPECT_EQ(set.vegetation(), 300u);
  EXPECT_EQ(set.street(), 300u);
  RemissionModelTrainConfig tc;
  tc.svm.log2_l_min = tc.svm.log2_l_max = -1;
  tc.svm.log2_c_min = tc.svm.log2_c_max = 1;
  tc.coverage.bins[0] = tc.coverage.bins[1] = tc.coverage.bins[2] = 4;  // 600 samples fill them
  RemissionModel m;
  std::string err;
  ASSERT_TRUE(trainRemissionModel(set, tc, &m, &err)) << err;
  ASSERT_TRUE(m.svm);
  EXPECT_EQ(m.vegetation_samples, 300u);
  EXPECT_GT(m.coverage.occupiedShare(), 0.3);
  EXPECT_TRUE(m.coverage.contains(3.0, 0.7, 190.0));
  RemissionClassifierConfig rc;
  rc.use_lut = false;
  RemissionClassifier clf(rc);
  ASSERT_TRUE(clf.setModel(m.svm, &err, &m.coverage)) << err;
  EXPECT_GT(clf.probability(3.0, 0.7, 190.0), 0.9);   // dark: vegetation
  EXPECT_LT(clf.probability(3.0, 0.7, 390.0), 0.1);   // bright: street
}

TEST(RemissionModel, RefusesASetWithOneClassAndBadConfigs) {
  RemissionTrainingSet set = syntheticSet(100);
  for (int& y : set.y) y = 0;
  RemissionModel m;
  std::string err;
  EXPECT_FALSE(trainRemissionModel(set, RemissionModelTrainConfig(), &m, &err));
  EXPECT_NE(err.find("lacks a class"), std::string::npos) << err;
  EXPECT_FALSE(m.svm);

  SelfSupervisedRemissionConfig c;
  RemissionTrainingSet out;
  EXPECT_FALSE(selfSupervisedRemissionSet(c, &out, &err));
  EXPECT_NE(err.find("vibration seeds"), std::string::npos) << err;
  c.vibration_seeds = {1};
  EXPECT_FALSE(selfSupervisedRemissionSet(c, &out, &err));
  EXPECT_NE(err.find("training seeds"), std::string::npos) << err;
  c.training_seeds = {2};
  c.max_range = 0.0;
  EXPECT_FALSE(selfSupervisedRemissionSet(c, &out, &err));
  EXPECT_TRUE(out.X.empty());
}
