#include <gtest/gtest.h>

#include <cmath>

#include "vegetation_nav/core/remission/baselines.hpp"

using namespace vegetation_nav;

TEST(RemissionThreshold, FindsSeparatingThresholdAndSide) {
  RemissionThreshold t;
  ASSERT_TRUE(t.fit({10, 20, 30, 40, 50, 60}, {0, 0, 0, 1, 1, 1}, nullptr));
  EXPECT_DOUBLE_EQ(t.threshold, 35.0);
  EXPECT_TRUE(t.vegetation_above);
  EXPECT_DOUBLE_EQ(t.training_accuracy, 1.0);
  EXPECT_EQ(t.predict(36), 1);
  EXPECT_EQ(t.predict(34), 0);
  ASSERT_TRUE(t.fit({10, 20, 30, 40}, {1, 1, 0, 0}, nullptr));
  EXPECT_FALSE(t.vegetation_above);
  EXPECT_EQ(t.predict(15), 1);
  ASSERT_TRUE(t.fit({10, 20, 30, 40, 50}, {0, 1, 0, 1, 1}, nullptr));
  EXPECT_DOUBLE_EQ(t.training_accuracy, 0.8);
  std::string err;
  EXPECT_FALSE(t.fit({}, {}, &err));
  EXPECT_FALSE(t.fit({NAN}, {1}, &err));
}

TEST(RemissionThreshold, ClassMeansRuleIsTheMidpointOfTheMeans) {
  // Street 10..30 (mean 20), vegetation 40, 50 and a bright 210 (mean 100): the paper's rule
  // puts the threshold at 60 and calls 40 and 50 street; the best threshold separates all.
  const std::vector<double> rem = {10, 20, 30, 40, 50, 210};
  const std::vector<int> lab = {0, 0, 0, 1, 1, 1};
  RemissionThreshold t;
  ASSERT_TRUE(t.fitClassMeans(rem, lab, nullptr));
  EXPECT_DOUBLE_EQ(t.mean_street, 20.0);
  EXPECT_DOUBLE_EQ(t.mean_vegetation, 100.0);
  EXPECT_DOUBLE_EQ(t.threshold, 60.0);
  EXPECT_TRUE(t.vegetation_above);
  EXPECT_EQ(t.predict(50), 0);
  EXPECT_EQ(t.predict(61), 1);
  EXPECT_NEAR(t.training_accuracy, 4.0 / 6.0, 1e-12);
  RemissionThreshold best;
  ASSERT_TRUE(best.fit(rem, lab, nullptr));
  EXPECT_DOUBLE_EQ(best.threshold, 35.0);
  EXPECT_DOUBLE_EQ(best.training_accuracy, 1.0);
  EXPECT_DOUBLE_EQ(best.mean_vegetation, 100.0);
  // Darker vegetation flips the side.
  ASSERT_TRUE(t.fitClassMeans({100, 120, 10, 30}, {0, 0, 1, 1}, nullptr));
  EXPECT_FALSE(t.vegetation_above);
  EXPECT_DOUBLE_EQ(t.threshold, 65.0);
  EXPECT_EQ(t.predict(20), 1);
  std::string err;
  EXPECT_FALSE(t.fitClassMeans({10, 20}, {1, 1}, &err));  // no street
  EXPECT_NE(err.find("both classes"), std::string::npos) << err;
  EXPECT_FALSE(t.fitClassMeans({10, INFINITY}, {0, 1}, &err));
  EXPECT_FALSE(t.fitClassMeans({10, 20}, {0, 2}, &err));
  EXPECT_FALSE(t.fitClassMeans({10}, {0, 1}, &err));
}

TEST(RangeDifference, FlatLineIsSmoothStepIsRough) {
  Sweep sw;
  sw.scans = 1;
  sw.beams = 10;
  sw.points.resize(10);
  const double amin = -0.5, inc = 0.1;
  // A straight line x = 2 in the scan plane: x_i constant -> d = 0 -> roughness 0.
  for (uint32_t b = 0; b < 10; ++b) {
    SweepPoint& p = sw.points[b];
    p.x = p.y = p.z = 0.0f;
    p.beam = b;
    p.range = static_cast<float>(2.0 / std::cos(amin + inc * b));
  }
  sw.points[6].range += 0.3f;  // a bump
  sw.points[3].x = NAN;        // a missing return
  std::vector<RangeDifferenceFeature> f;
  rangeDifferenceFeatures(sw, amin, inc, &f);
  ASSERT_EQ(f.size(), 10u);
  EXPECT_FALSE(f[0].valid);
  EXPECT_FALSE(f[1].valid);
  EXPECT_TRUE(f[2].valid);
  EXPECT_NEAR(f[2].roughness, 0.0, 1e-5);
  EXPECT_FALSE(f[3].valid);
  EXPECT_FALSE(f[4].valid);
  EXPECT_FALSE(f[5].valid);
  EXPECT_TRUE(f[6].valid);
  EXPECT_GT(f[6].roughness, 0.2);
  EXPECT_GT(f[7].roughness, 0.4);  // |(-b) - (+b)| = 2b
  EXPECT_NEAR(f[9].roughness, 0.0, 1e-5);
  EXPECT_FLOAT_EQ(f[9].range, sw.points[9].range);
}
