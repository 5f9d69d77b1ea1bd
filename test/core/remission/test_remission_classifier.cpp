#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <stdexcept>

#include "vegetation_nav/core/remission/remission_classifier.hpp"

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

/// One scan line of n valid points, all at (range, incidence, remission).
Sweep uniformSweep(uint32_t n, float range, float incidence, float remission) {
  Sweep sw;
  sw.scans = 1;
  sw.beams = n;
  sw.points.resize(n);
  for (auto& p : sw.points) {
    p.x = p.y = p.z = 0.0f;
    p.range = range;
    p.incidence = incidence;
    p.remission = remission;
  }
  return sw;
}

/// A small coarse grid around where these synthetic sets' best points lie.
SvmTrainConfig smallGrid(int log2_c_min, int log2_c_max) {
  SvmTrainConfig c;
  c.log2_l_min = -4;
  c.log2_l_max = 0;
  c.log2_c_min = log2_c_min;
  c.log2_c_max = log2_c_max;
  c.log2_step = 2;
  return c;
}

std::shared_ptr<const SvmClassifier> trainModel() {
  static std::shared_ptr<const SvmClassifier> model;
  if (model) return model;
  std::vector<std::vector<double>> X;
  std::vector<int> y;
  makeSet(1500, 1, &X, &y);
  const SvmTrainConfig c = smallGrid(2, 10);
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

  Sweep sw = uniformSweep(5, 2.0f, 0.3f, 3500.0f);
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

TEST(RemissionClassifier, BatchKernelAndClassifyMatchPerPointApi) {
  auto svm = trainModel();
  ASSERT_TRUE(svm);
  RemissionClassifierConfig c;
  c.prior = 0.4;
  RemissionClassifier clf(c);
  ASSERT_TRUE(clf.setModel(svm, nullptr));
  const RemissionFeatureBox& b = clf.box();
  std::mt19937_64 rng(7);
  // Slightly beyond the box on every axis, so gated points are mixed in.
  std::uniform_real_distribution<float> ur(float(b.min[0]) - 0.2f, float(b.max[0]) + 0.5f),
      ui(float(b.min[1]) - 0.1f, float(b.max[1]) + 0.1f),
      um(float(b.min[2]) - 50.0f, float(b.max[2]) + 50.0f);
  Sweep sw;
  sw.scans = 1;
  sw.beams = 4000;
  sw.points.resize(sw.beams);
  std::vector<float> rim;
  for (std::size_t k = 0; k < sw.points.size(); ++k) {
    SweepPoint& p = sw.points[k];
    p.x = p.y = p.z = 0.0f;
    p.range = ur(rng);
    p.incidence = k % 97 == 0 ? NAN : ui(rng);
    p.remission = k % 89 == 0 ? INFINITY : um(rng);
    rim.insert(rim.end(), {p.range, p.incidence, p.remission});
  }
  std::vector<float> batch(sw.points.size()), classified;
  clf.probabilityLut(rim.data(), sw.points.size(), batch.data());
  RemissionStats st;
  clf.classify(sw, &classified, &st);
  std::size_t inside = 0, veg = 0;
  for (std::size_t k = 0; k < sw.points.size(); ++k) {
    const SweepPoint& p = sw.points[k];
    RemissionOutcome o;
    const float one = static_cast<float>(clf.probabilityLut(p.range, p.incidence, p.remission, &o));
    EXPECT_FLOAT_EQ(batch[k], one) << k;
    EXPECT_FLOAT_EQ(classified[k], one) << k;
    if (o == RemissionOutcome::Classified) {
      ++inside;
      veg += one >= 0.5f;
    } else {
      EXPECT_FLOAT_EQ(one, 0.4f);
    }
  }
  EXPECT_GT(inside, 1000u);
  EXPECT_LT(inside, sw.points.size() - 500);
  EXPECT_EQ(st.classified, inside);
  EXPECT_EQ(st.vegetation, veg);
  EXPECT_EQ(st.classified + st.invalid + st.beyond_range + st.outside_box, st.points);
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

namespace {
std::map<std::string, std::string> coverageMeta(const RemissionCoverage& c) {
  std::map<std::string, std::string> md;
  c.toMetadata(&md);
  return md;
}
}  // namespace

TEST(RemissionCoverage, BuildsFromSamplesAndRoundTripsThroughMetadata) {
  std::vector<std::vector<double>> X;
  for (int k = 0; k < 400; ++k) X.push_back({0.5 + 0.005 * k, 1.2, 1000.0 + k});  // range < 2.5
  X.push_back({4.0, 0.2, 3000.0});  // a lone sample: below min_samples
  const double lo[3] = {0.0, 0.0, 0.0}, hi[3] = {5.0, 1.6, 8000.0};
  const int bins[3] = {10, 8, 16};
  const RemissionCoverage c = RemissionCoverage::fromSamples(X, lo, hi, bins, 3);
  ASSERT_EQ(c.occupied.size(), 10u * 8u * 16u);
  EXPECT_TRUE(c.contains(1.0, 1.2, 1100.0));
  EXPECT_FALSE(c.contains(4.0, 0.2, 3000.0));  // one sample only
  EXPECT_FALSE(c.contains(1.0, 0.2, 1100.0));  // no sample at that incidence
  EXPECT_FALSE(c.contains(NAN, 1.2, 1100.0));
  EXPECT_FALSE(c.contains(1.0, 1.2, 9000.0));  // outside the box
  EXPECT_GT(c.occupiedShare(), 0.0);
  EXPECT_LT(c.occupiedShare(), 0.05);

  RemissionCoverage back;
  std::string err;
  ASSERT_TRUE(RemissionCoverage::fromMetadata(coverageMeta(c), &back, &err)) << err;
  EXPECT_EQ(back.occupied, c.occupied);
  EXPECT_EQ(back.min_samples, 3);
  for (int j = 0; j < 3; ++j) {
    EXPECT_EQ(back.bins[j], c.bins[j]);
    EXPECT_DOUBLE_EQ(back.min[j], c.min[j]);
    EXPECT_DOUBLE_EQ(back.max[j], c.max[j]);
  }
  // No coverage keys at all: no mask, not an error (models from before the mask).
  ASSERT_TRUE(RemissionCoverage::fromMetadata({}, &back, &err));
  EXPECT_TRUE(back.empty());
}

TEST(RemissionCoverage, RejectsMalformedMetadata) {
  std::vector<std::vector<double>> X(5, std::vector<double>{1.0, 1.0, 1000.0});
  const double lo[3] = {0.0, 0.0, 0.0}, hi[3] = {5.0, 1.6, 8000.0};
  const int bins[3] = {4, 4, 4};
  const auto good = coverageMeta(RemissionCoverage::fromSamples(X, lo, hi, bins, 1));
  RemissionCoverage out;
  std::string err;
  ASSERT_TRUE(RemissionCoverage::fromMetadata(good, &out, &err)) << err;
  auto bad = [&](const char* key, const std::string& value) {
    auto md = good;
    if (value == "<erase>")
      md.erase(key);
    else
      md[key] = value;
    err.clear();
    const bool ok = RemissionCoverage::fromMetadata(md, &out, &err);
    EXPECT_FALSE(ok) << key << " = " << value;
    EXPECT_FALSE(err.empty()) << key;
  };
  bad("coverage_mask", "<erase>");                           // incomplete key set
  bad("coverage_mask", good.at("coverage_mask") + "0");      // too long
  bad("coverage_mask", good.at("coverage_mask").substr(1));  // truncated
  bad("coverage_mask", std::string(16, 'g'));                // not hex
  bad("coverage_bins", "4,4");
  bad("coverage_bins", "4,4,0");
  bad("coverage_bins", "4,4,4.5");
  bad("coverage_bins", "4000,4000,4000");
  bad("coverage_min", "0,0,nan");
  bad("coverage_max", "5,0,8000");  // max <= min on an axis
  // 3 bins: one hex digit whose top bit would be a fourth, nonexistent bin.
  auto odd = good;
  odd["coverage_bins"] = "1,1,3";
  odd["coverage_mask"] = "f";
  EXPECT_FALSE(RemissionCoverage::fromMetadata(odd, &out, &err));
  odd["coverage_mask"] = "7";
  EXPECT_TRUE(RemissionCoverage::fromMetadata(odd, &out, &err)) << err;
}

TEST(RemissionClassifier, PointsOutsideTrainingCoverageGetThePrior) {
  auto svm = trainModel();
  ASSERT_TRUE(svm);
  // Pretend the training data covered only ranges below 2.5 m.
  std::vector<std::vector<double>> X;
  std::mt19937_64 rng(3);
  const FeatureScaling& s = svm->scaling();
  std::uniform_real_distribution<double> ur(s.min[0], 2.5), ui(s.min[1], s.max[1]),
      um(s.min[2], s.max[2]);
  for (int k = 0; k < 200000; ++k) X.push_back({ur(rng), ui(rng), um(rng)});
  RemissionCoverageConfig cc;
  const RemissionCoverage cov = RemissionCoverage::forModel(*svm, X, cc);
  ASSERT_FALSE(cov.empty());
  RemissionClassifierConfig c;
  c.prior = 0.45;
  RemissionClassifier masked(c), plain(c);
  std::string err;
  ASSERT_TRUE(masked.setModel(svm, &err, &cov)) << err;
  ASSERT_TRUE(plain.setModel(svm, &err)) << err;
  for (const bool lut : {true, false}) {
    RemissionOutcome o;
    const double near = lut ? masked.probabilityLut(1.5, 0.7, 2000.0, &o)
                            : masked.probabilityExact(1.5, 0.7, 2000.0, &o);
    EXPECT_EQ(o, RemissionOutcome::Classified) << lut;
    EXPECT_NEAR(near, plain.probabilityExact(1.5, 0.7, 2000.0), 0.05) << lut;
    const double far = lut ? masked.probabilityLut(4.0, 0.7, 2000.0, &o)
                           : masked.probabilityExact(4.0, 0.7, 2000.0, &o);
    EXPECT_EQ(o, RemissionOutcome::Uncovered) << lut;
    EXPECT_DOUBLE_EQ(far, 0.45) << lut;
  }
  Sweep sw = uniformSweep(2, 1.5f, 0.7f, 2000.0f);
  sw.points[1].range = 4.0f;
  std::vector<float> p;
  RemissionStats st;
  masked.classify(sw, &p, &st);
  EXPECT_EQ(st.classified, 1u);
  EXPECT_EQ(st.uncovered, 1u);
  EXPECT_FLOAT_EQ(p[1], 0.45f);
  // The mask survives save + load through the model's .meta.
  char dir[] = "/tmp/vegnav_cov_XXXXXX";
  ASSERT_NE(mkdtemp(dir), nullptr);
  const std::string prefix = std::string(dir) + "/m";
  ASSERT_TRUE(svm->save(prefix, RemissionClassifier::modelMetadata("s", "m", 5.0, &cov), &err))
      << err;
  RemissionClassifier loaded(c);
  ASSERT_TRUE(loaded.load(prefix, &err)) << err;
  EXPECT_EQ(loaded.coverage().occupied, cov.occupied);
  RemissionOutcome o;
  EXPECT_DOUBLE_EQ(loaded.probability(4.0, 0.7, 2000.0, &o), 0.45);
  EXPECT_EQ(o, RemissionOutcome::Uncovered);
  // use_coverage: false ignores the mask (the SVM is trusted everywhere in the box).
  RemissionClassifierConfig trusting = c;
  trusting.use_coverage = false;
  RemissionClassifier everywhere(trusting);
  ASSERT_TRUE(everywhere.load(prefix, &err)) << err;
  EXPECT_TRUE(everywhere.coverage().empty());
  EXPECT_NEAR(everywhere.probability(4.0, 0.7, 2000.0, &o),
              plain.probabilityExact(4.0, 0.7, 2000.0), 0.05);
  EXPECT_EQ(o, RemissionOutcome::Classified);
  // A model whose coverage keys are corrupt is refused (and the previous model kept).
  {
    std::ifstream in(prefix + ".meta");
    std::stringstream ss;
    ss << in.rdbuf();
    std::string text = ss.str();
    const std::size_t at = text.find("coverage_mask: ");
    ASSERT_NE(at, std::string::npos);
    text[at + 15] = 'z';
    std::ofstream(prefix + ".meta") << text;
  }
  EXPECT_FALSE(loaded.load(prefix, &err));
  EXPECT_NE(err.find("coverage"), std::string::npos) << err;
  EXPECT_TRUE(loaded.loaded());
  std::remove((prefix + ".meta").c_str());
  std::remove((prefix + ".model").c_str());
  rmdir(dir);
}

// A multiplicative law, as the scanner's: vegetation 4x as bright as street at every range,
// the response falling 40x towards the scanner (tens of raw units near, thousands far). With
// the asinh remission feature the table agrees with libsvm near and far, the coverage mask
// bins evenly in asinh units (dark returns get bins of their own), and both survive the files.
TEST(RemissionClassifier, AsinhRemissionFeatureNearAndFar) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> ur(0.5, 5.0), ui(0.0, 1.4), un(-0.25, 0.25);
  auto level = [](double r) { return 4000.0 * std::pow(r / 5.0, 1.6); };  // street 23..1000
  std::vector<std::vector<double>> X;
  std::vector<int> y;
  while (X.size() < 3000) {
    const double r = ur(rng), i = ui(rng);
    const int veg = X.size() % 2 == 0;
    X.push_back({r, i, level(r) * (veg ? 1.0 : 0.25) * std::exp(un(rng))});
    y.push_back(veg);
  }
  SvmTrainConfig tc = smallGrid(0, 8);
  tc.max_search_samples = 600;
  tc.feature_asinh_scale = remissionFeatureAsinhScale(50.0);
  std::string err;
  std::shared_ptr<const SvmClassifier> svm(SvmClassifier::train(X, y, tc, nullptr, &err));
  ASSERT_TRUE(svm) << err;
  RemissionCoverageConfig cc;
  const RemissionCoverage cov = RemissionCoverage::forModel(*svm, X, cc);
  ASSERT_FALSE(cov.empty());
  EXPECT_DOUBLE_EQ(cov.asinh_scale[2], 50.0);
  EXPECT_DOUBLE_EQ(cov.asinh_scale[0], 0.0);
  // Bin of raw remission 30 and 90 at 0.6 m: apart in asinh bins, one linear bin.
  EXPECT_NE(cov.index(0.6, 0.7, 30.0), cov.index(0.6, 0.7, 90.0));
  RemissionCoverage linear = cov;
  linear.asinh_scale[2] = 0.0;
  EXPECT_EQ(linear.index(0.6, 0.7, 30.0), linear.index(0.6, 0.7, 90.0));
  RemissionClassifierConfig c;
  c.use_coverage = false;
  RemissionClassifier clf(c);
  ASSERT_TRUE(clf.setModel(svm, &err)) << err;
  int wrong = 0, lut_off = 0;
  for (double r : {0.6, 0.8, 1.2, 2.0, 3.5, 4.8})
    for (double i : {0.2, 0.7, 1.2}) {
      const double street = level(r) * 0.25, veg = level(r);
      for (double m : {street * 0.9, veg * 1.1, street * 1.3, veg * 0.75}) {
        const bool is_veg = m > 0.5 * (street + veg);
        const double pe = clf.probabilityExact(r, i, m), pl = clf.probabilityLut(r, i, m);
        wrong += (pe >= 0.5) != is_veg;
        lut_off += std::fabs(pe - pl) > 0.03;
      }
    }
  EXPECT_EQ(wrong, 0);
  EXPECT_EQ(lut_off, 0);
  char dir[] = "/tmp/vegnav_asinh_XXXXXX";
  ASSERT_NE(mkdtemp(dir), nullptr);
  const std::string prefix = std::string(dir) + "/m";
  ASSERT_TRUE(svm->save(prefix, RemissionClassifier::modelMetadata("s", "m", 5.0, &cov), &err))
      << err;
  RemissionClassifierConfig cm;
  RemissionClassifier loaded(cm);
  ASSERT_TRUE(loaded.load(prefix, &err)) << err;
  EXPECT_DOUBLE_EQ(loaded.coverage().asinh_scale[2], 50.0);  // from the model's scaling
  EXPECT_EQ(loaded.coverage().index(0.6, 0.7, 30.0), cov.index(0.6, 0.7, 30.0));
  for (double m : {10.0, 40.0, 300.0, 2500.0}) {
    const double x[3] = {2.0, 0.7, m};
    EXPECT_DOUBLE_EQ(loaded.svm()->probability(x), svm->probability(x)) << m;
  }
  std::remove((prefix + ".model").c_str());
  std::remove((prefix + ".meta").c_str());
  rmdir(dir);
}
