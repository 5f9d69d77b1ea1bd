#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>

#include "vegetation_nav/core/io/key_value_file.hpp"
#include "vegetation_nav/core/learning/svm.hpp"

using namespace vegetation_nav;

namespace {

std::string tmpPrefix(const std::string& name) {
  return "/tmp/vegnav_test_svm_" + name + "_" + std::to_string(::getpid());
}

/// Two classes separated by a circle of radius 0.5 in (x0, x1), x1 spanning [0, 100].
void makeCircle(std::size_t n, std::uint64_t seed, std::vector<std::vector<double>>* X,
                std::vector<int>* y) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (std::size_t i = 0; i < n; ++i) {
    const double a = u(rng), b = u(rng);
    X->push_back({a, 50.0 + 50.0 * b});
    y->push_back(a * a + b * b < 0.5 ? 1 : 0);
  }
}

SvmTrainConfig smallGrid() {
  SvmTrainConfig c;
  c.log2_l_min = -4;
  c.log2_l_max = 1;
  c.log2_c_min = -1;
  c.log2_c_max = 6;
  c.max_search_samples = 400;
  return c;
}

std::string readAll(const std::string& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST(FeatureScaling, MapsTrainingBoxToUnitInterval) {
  FeatureScaling s;
  s.fit({{1.0, 10.0, 5.0}, {3.0, -10.0, 5.0}, {2.0, 0.0, 5.0}});
  double out[3];
  const double x[3] = {3.0, 0.0, 7.0};
  s.apply(x, out);
  EXPECT_DOUBLE_EQ(out[0], 1.0);
  EXPECT_DOUBLE_EQ(out[1], 0.5);
  EXPECT_DOUBLE_EQ(out[2], 0.0);  // constant feature
  const double lo[3] = {1.0, -10.0, 5.0};
  s.apply(lo, out);
  EXPECT_DOUBLE_EQ(out[0], 0.0);
  EXPECT_DOUBLE_EQ(out[1], 0.0);
}

TEST(FeatureScaling, AsinhFeatureIsLinearNearZeroAndLogarithmicFarAway) {
  FeatureScaling s;
  s.fit({{0.0, 0.0}, {8000.0, 8000.0}});
  s.asinh_scale = {0.0, 500.0};
  EXPECT_TRUE(s.linear(0));
  EXPECT_FALSE(s.linear(1));
  EXPECT_DOUBLE_EQ(s.scaled(0, 4000.0), 0.5);
  const double top = std::asinh(16.0);
  EXPECT_DOUBLE_EQ(s.scaled(1, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(s.scaled(1, 8000.0), 1.0);
  EXPECT_NEAR(s.scaled(1, 50.0), std::asinh(0.1) / top, 1e-15);
  // Ratios, not differences, count far from zero: 1000 -> 2000 about as wide as 3000 -> 6000
  // (the linear feature: a third).
  const double a = s.scaled(1, 2000.0) - s.scaled(1, 1000.0);
  const double b = s.scaled(1, 6000.0) - s.scaled(1, 3000.0);
  EXPECT_NEAR(a / b, 1.0, 0.1);
  EXPECT_NEAR(
      (s.scaled(0, 2000.0) - s.scaled(0, 1000.0)) / (s.scaled(0, 6000.0) - s.scaled(0, 3000.0)),
      1.0 / 3.0, 1e-12);
  // Near zero a raw unit is worth 16 / asinh(16) = 4.6 times as much as a linear one.
  EXPECT_NEAR(s.maxSlope(1, 0.0, 8000.0), 1.0 / (500.0 * top), 1e-15);
  EXPECT_NEAR(s.maxSlope(1, 0.0, 8000.0) / s.maxSlope(0, 0.0, 8000.0), 16.0 / top, 1e-9);
  EXPECT_LT(s.maxSlope(1, 2000.0, 8000.0), s.maxSlope(1, 0.0, 8000.0));
  double out[2];
  const double x[2] = {2000.0, 2000.0};
  s.apply(x, out);
  EXPECT_DOUBLE_EQ(out[0], s.scaled(0, 2000.0));
  EXPECT_DOUBLE_EQ(out[1], s.scaled(1, 2000.0));
}

TEST(Platt, RecoversKnownSigmoid) {
  const double A = -2.0, B = 0.7;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uf(-4.0, 4.0), u(0.0, 1.0);
  std::vector<double> f;
  std::vector<int> y;
  for (int i = 0; i < 40000; ++i) {
    const double fi = uf(rng);
    f.push_back(fi);
    y.push_back(u(rng) < 1.0 / (1.0 + std::exp(A * fi + B)) ? 1 : 0);
  }
  double a = 0, b = 0;
  ASSERT_TRUE(fitPlatt(f, y, false, &a, &b, nullptr));
  EXPECT_NEAR(a, A, 0.08);
  EXPECT_NEAR(b, B, 0.06);
  double a0 = 0, b0 = 1;
  ASSERT_TRUE(fitPlatt(f, y, true, &a0, &b0, nullptr));
  EXPECT_EQ(b0, 0.0);
  EXPECT_LT(a0, 0.0);
}

TEST(Platt, RejectsBadInput) {
  double a, b;
  std::string err;
  EXPECT_FALSE(fitPlatt({}, {}, false, &a, &b, &err));
  EXPECT_FALSE(fitPlatt({1.0, NAN}, {1, 0}, false, &a, &b, &err));
  EXPECT_FALSE(fitPlatt({1.0, 2.0}, {1, 2}, false, &a, &b, &err));
}

TEST(SvmConfig, Validates) {
  SvmTrainConfig c;
  EXPECT_TRUE(c.validate(nullptr));
  c.folds = 1;
  std::string why;
  EXPECT_FALSE(c.validate(&why));
  EXPECT_FALSE(why.empty());
  c = SvmTrainConfig();
  c.log2_l_min = 5;
  EXPECT_FALSE(c.validate(nullptr));
}

TEST(Svm, LearnsNonLinearBoundaryAndIsConsistent) {
  std::vector<std::vector<double>> X, Xt;
  std::vector<int> y, yt;
  makeCircle(1200, 1, &X, &y);
  makeCircle(2000, 2, &Xt, &yt);
  std::size_t calls = 0, last_total = 0;
  std::string err;
  auto clf = SvmClassifier::train(
      X, y, smallGrid(),
      [&](const SvmGridPoint& g, std::size_t done, std::size_t total) {
        ++calls;
        last_total = total;
        EXPECT_GE(g.cv_accuracy, 0.0);
        EXPECT_LE(done, total);
      },
      &err);
  ASSERT_TRUE(clf) << err;
  EXPECT_EQ(calls, 6u * 8u);
  EXPECT_EQ(last_total, 48u);
  EXPECT_EQ(clf->grid().size(), 48u);
  EXPECT_EQ(clf->dims(), 2u);
  EXPECT_GT(clf->cvAccuracy(), 0.95);
  EXPECT_LT(clf->plattA(), 0.0);
  std::size_t correct = 0;
  for (std::size_t i = 0; i < Xt.size(); ++i) {
    const double p = clf->probability(Xt[i].data());
    const double d = clf->decision(Xt[i].data());
    const int lab = clf->predict(Xt[i].data());
    ASSERT_GE(p, 0.0);
    ASSERT_LE(p, 1.0);
    EXPECT_EQ(lab == 1, p >= 0.5);
    EXPECT_EQ(lab == 1, d >= 0.0);
    // Own dense evaluation equals libsvm's.
    std::vector<double> xs(2);
    clf->scaling().apply(Xt[i].data(), xs.data());
    EXPECT_NEAR(clf->rawDecisionScaled(xs.data()), clf->rawDecision(Xt[i].data()), 1e-9);
    if (lab == yt[i]) ++correct;
  }
  EXPECT_GT(static_cast<double>(correct) / Xt.size(), 0.95);
  const double nan_x[2] = {NAN, 1.0};
  EXPECT_TRUE(std::isnan(clf->rawDecision(nan_x)));
}

TEST(Svm, DeterministicForSeed) {
  std::vector<std::vector<double>> X;
  std::vector<int> y;
  makeCircle(500, 3, &X, &y);
  SvmTrainConfig c = smallGrid();
  c.threads = 2;
  auto a = SvmClassifier::train(X, y, c, nullptr, nullptr);
  c.threads = 1;
  auto b = SvmClassifier::train(X, y, c, nullptr, nullptr);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->log2L(), b->log2L());
  EXPECT_EQ(a->log2C(), b->log2C());
  EXPECT_EQ(a->plattA(), b->plattA());
  EXPECT_EQ(a->plattB(), b->plattB());
  EXPECT_EQ(a->cvAccuracy(), b->cvAccuracy());
}

TEST(Svm, TiesInCvAccuracyGoToTheLowestLogLoss) {
  // Well separated classes: many grid points reach 100 % CV accuracy.
  std::vector<std::vector<double>> X;
  std::vector<int> y;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  while (X.size() < 300) {
    const double a = u(rng), b = u(rng);
    if (std::fabs(a - 0.5) < 0.15) continue;
    X.push_back({a, b});
    y.push_back(a > 0.5 ? 1 : 0);
  }
  SvmTrainConfig c = smallGrid();
  std::string err;
  auto best = SvmClassifier::train(X, y, c, nullptr, &err);
  ASSERT_TRUE(best) << err;
  ASSERT_EQ(best->cvAccuracy(), 1.0);
  ASSERT_TRUE(std::isfinite(best->cvLogLoss()));
  EXPECT_GT(best->cvLogLoss(), 0.0);
  std::size_t tied = 0;
  for (const SvmGridPoint& g : best->grid()) {
    if (g.cv_accuracy != 1.0) continue;
    ++tied;
    // The same search restricted to this grid point alone: its log-loss is no better.
    SvmTrainConfig one = c;
    one.log2_l_min = one.log2_l_max = static_cast<int>(g.log2_l);
    one.log2_c_min = one.log2_c_max = static_cast<int>(g.log2_c);
    auto other = SvmClassifier::train(X, y, one, nullptr, &err);
    ASSERT_TRUE(other) << err;
    EXPECT_GE(other->cvLogLoss(), best->cvLogLoss()) << g.log2_l << " " << g.log2_c;
  }
  EXPECT_GT(tied, 3u);  // the test is about ties
  // The log-loss is kept with the model.
  const std::string prefix = tmpPrefix("logloss");
  ASSERT_TRUE(best->save(prefix, {}, &err)) << err;
  auto loaded = SvmClassifier::load(prefix, &err);
  ASSERT_TRUE(loaded) << err;
  EXPECT_NEAR(loaded->cvLogLoss(), best->cvLogLoss(), 1e-12);
  std::remove((prefix + ".model").c_str());
  std::remove((prefix + ".meta").c_str());
}

TEST(Svm, RejectsBadTrainingInput) {
  std::string err;
  EXPECT_FALSE(SvmClassifier::train({}, {}, smallGrid(), nullptr, &err));
  EXPECT_FALSE(SvmClassifier::train({{1.0}, {2.0, 3.0}}, {0, 1}, smallGrid(), nullptr, &err));
  std::vector<std::vector<double>> X(20, std::vector<double>{1.0});
  std::vector<int> y(20, 1);
  EXPECT_FALSE(SvmClassifier::train(X, y, smallGrid(), nullptr, &err));  // one class
  EXPECT_NE(err.find("each class"), std::string::npos) << err;
  y[0] = 0;
  y[1] = 0;
  y[2] = 0;
  y[3] = 0;
  y[4] = 0;
  X[3][0] = NAN;
  EXPECT_FALSE(SvmClassifier::train(X, y, smallGrid(), nullptr, &err));
  X[3][0] = 1.0;
  y[5] = 3;
  EXPECT_FALSE(SvmClassifier::train(X, y, smallGrid(), nullptr, &err));
}

class SvmFile : public ::testing::Test {
 protected:
  void SetUp() override {
    std::vector<std::vector<double>> X;
    std::vector<int> y;
    makeCircle(400, 4, &X, &y);
    clf_ = SvmClassifier::train(X, y, smallGrid(), nullptr, &err_);
    ASSERT_TRUE(clf_) << err_;
    prefix_ = tmpPrefix("file");
    ASSERT_TRUE(clf_->save(prefix_, {{"sensor", "LMS291-S05"}, {"mounting", "ptu"}}, &err_))
        << err_;
    model_ = readAll(prefix_ + ".model");
    meta_ = readAll(prefix_ + ".meta");
  }
  void TearDown() override {
    std::remove((prefix_ + ".model").c_str());
    std::remove((prefix_ + ".meta").c_str());
  }
  bool loads(const std::string& model, const std::string& meta) {
    err_.clear();
    auto c = SvmClassifier::loadFromStrings(model, meta, &err_);
    if (!c) {
      EXPECT_FALSE(err_.empty());
    }
    return c != nullptr;
  }
  static std::string replace(std::string s, const std::string& from, const std::string& to) {
    const std::size_t p = s.find(from);
    EXPECT_NE(p, std::string::npos) << from;
    if (p != std::string::npos) s.replace(p, from.size(), to);
    return s;
  }
  std::unique_ptr<SvmClassifier> clf_;
  std::string prefix_, model_, meta_, err_;
};

TEST_F(SvmFile, RoundTripIsExact) {
  std::map<std::string, std::string> md;
  auto b = SvmClassifier::load(prefix_, &err_, &md);
  ASSERT_TRUE(b) << err_;
  EXPECT_EQ(md["sensor"], "LMS291-S05");
  EXPECT_EQ(md["mounting"], "ptu");
  EXPECT_EQ(b->dims(), clf_->dims());
  EXPECT_EQ(b->supportVectors(), clf_->supportVectors());
  EXPECT_EQ(b->plattA(), clf_->plattA());
  EXPECT_EQ(b->cvAccuracy(), clf_->cvAccuracy());
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const double x[2] = {u(rng), 50 + 50 * u(rng)};
    EXPECT_DOUBLE_EQ(b->rawDecision(x), clf_->rawDecision(x));
    EXPECT_DOUBLE_EQ(b->probability(x), clf_->probability(x));
  }
}

// A class boundary at a fixed ratio (x1 > 3 x0, both spanning 10..8000): the asinh feature
// learns it from dark to bright alike and its transform survives the model file.
TEST(SvmAsinh, RatioBoundaryTrainsAndRoundTrips) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(std::log(10.0), std::log(8000.0));
  std::vector<std::vector<double>> X;
  std::vector<int> y;
  while (X.size() < 600) {
    const double a = std::exp(u(rng)), b = std::exp(u(rng));
    if (std::fabs(std::log(b / (3 * a))) < 0.15) continue;
    X.push_back({a, b});
    y.push_back(b > 3 * a ? 1 : 0);
  }
  SvmTrainConfig c = smallGrid();
  c.feature_asinh_scale = {20.0, 20.0};
  std::string err;
  auto m = SvmClassifier::train(X, y, c, nullptr, &err);
  ASSERT_TRUE(m) << err;
  EXPECT_EQ(m->scaling().asinh_scale, c.feature_asinh_scale);
  int wrong_dark = 0, wrong_bright = 0;
  for (double a : {30.0, 40.0, 60.0}) {  // dark: the boundary is 60 raw units wide here
    const double hi[2] = {a, 4.5 * a}, lo[2] = {a, 2.0 * a};
    wrong_dark += (m->predict(hi) != 1) + (m->predict(lo) != 0);
  }
  for (double a : {600.0, 1000.0, 1500.0}) {
    const double hi[2] = {a, 4.5 * a}, lo[2] = {a, 2.0 * a};
    wrong_bright += (m->predict(hi) != 1) + (m->predict(lo) != 0);
  }
  EXPECT_EQ(wrong_dark, 0);
  EXPECT_EQ(wrong_bright, 0);
  const std::string prefix = tmpPrefix("asinh");
  ASSERT_TRUE(m->save(prefix, {}, &err)) << err;
  EXPECT_NE(readAll(prefix + ".meta").find("scale_asinh: 20 20"), std::string::npos)
      << readAll(prefix + ".meta");
  auto b = SvmClassifier::load(prefix, &err);
  ASSERT_TRUE(b) << err;
  EXPECT_EQ(b->scaling().asinh_scale, c.feature_asinh_scale);
  for (const auto& row : X)
    EXPECT_DOUBLE_EQ(b->rawDecision(row.data()), m->rawDecision(row.data()));
  const std::string model = readAll(prefix + ".model"), meta = readAll(prefix + ".meta");
  std::remove((prefix + ".model").c_str());
  std::remove((prefix + ".meta").c_str());
  auto bad = [&](const std::string& from, const std::string& to) {
    std::string t = meta;
    t.replace(t.find(from), from.size(), to);
    return SvmClassifier::loadFromStrings(model, t, &err) == nullptr;
  };
  EXPECT_TRUE(bad("scale_asinh: 20 20", "scale_asinh: 20"));
  EXPECT_TRUE(bad("scale_asinh: 20 20", "scale_asinh: 20 -1"));
  EXPECT_TRUE(bad("scale_asinh: 20 20", "scale_asinh: 20 nan"));
  EXPECT_TRUE(bad("scale_asinh: 20 20", "scale_asinh: x 20"));
  EXPECT_FALSE(bad("scale_asinh: 20 20", "scale_asinh: 20 0"));  // 0 = linear feature
  // Version 2 says "transformed features": a version-1 reader refuses it instead of reading a
  // linear model, and the two never mix.
  EXPECT_NE(meta.find("version: 2"), std::string::npos) << meta;
  EXPECT_TRUE(bad("version: 2", "version: 1"));
  EXPECT_TRUE(bad("scale_asinh: 20 20", "scale_min_copy: 1"));
  // Training rejects a transform list of the wrong length or with negative entries.
  c.feature_asinh_scale = {20.0};
  EXPECT_FALSE(SvmClassifier::train(X, y, c, nullptr, &err));
  EXPECT_NE(err.find("feature_asinh_scale"), std::string::npos) << err;
  c.feature_asinh_scale = {20.0, -1.0};
  EXPECT_FALSE(SvmClassifier::train(X, y, c, nullptr, &err));
}

TEST_F(SvmFile, LoaderRejectsMalformedFiles) {
  ASSERT_TRUE(loads(model_, meta_)) << err_;
  // Truncations anywhere in the model.
  for (std::size_t cut : {std::size_t(0), std::size_t(10), model_.find("SV\n"),
                          model_.find("SV\n") + 3, model_.size() / 2, model_.size() - 5}) {
    EXPECT_FALSE(loads(model_.substr(0, cut), meta_)) << "cut at " << cut;
  }
  // Wrong counts: more SVs promised than present (the CVE-2020-28975 pattern).
  const std::string total = "total_sv " + std::to_string(clf_->supportVectors());
  EXPECT_FALSE(loads(replace(model_, total, "total_sv 100000000"), meta_));
  EXPECT_NE(err_.find("nr_sv"), std::string::npos) << err_;
  EXPECT_FALSE(loads(replace(model_, "nr_class 2", "nr_class 3"), meta_));
  EXPECT_FALSE(loads(replace(model_, "label 1 -1", "label 1"), meta_) &&
               loads(replace(model_, "label -1 1", "label 1"), meta_));
  EXPECT_FALSE(loads(replace(model_, "rbf", "linear"), meta_));
  EXPECT_FALSE(loads(replace(model_, "svm_type c_svc", "svm_type c_svx"), meta_));
  EXPECT_FALSE(loads(replace(model_, "svm_type", "bogus_key"), meta_));
  // NaN / inf values.
  EXPECT_FALSE(loads(replace(model_, "2:", "2:nan "), meta_));
  EXPECT_FALSE(loads(replace(model_, "gamma ", "gamma inf"), meta_));
  EXPECT_FALSE(loads(model_, replace(meta_, "platt_a: ", "platt_a: nan")));
  // Bad feature indices.
  EXPECT_FALSE(loads(replace(model_, "2:", "7:"), meta_));
  EXPECT_FALSE(loads(replace(model_, "2:", "1:"), meta_));
  // Extra SV line.
  EXPECT_FALSE(loads(model_ + "1 1:0.5 2:0.5\n", meta_));
  // Bad / missing meta.
  EXPECT_FALSE(loads(model_, ""));
  EXPECT_FALSE(loads(model_, replace(meta_, "format: vegetation_nav_svm", "format: other")));
  EXPECT_FALSE(loads(model_, replace(meta_, "version: 1", "version: 99")));
  EXPECT_FALSE(loads(model_, replace(meta_, "dims: 2", "dims: 3")));
  EXPECT_FALSE(loads(model_, replace(meta_, "log2_l: ", "log2_l: 1")));  // gamma mismatch
  EXPECT_FALSE(loads(model_, meta_ + "sensor: again\n"));                // duplicate key
  EXPECT_FALSE(loads(model_, meta_ + "garbage line\n"));
  std::string err;
  EXPECT_FALSE(SvmClassifier::load("/nonexistent/model", &err));
  EXPECT_NE(err.find("/nonexistent/model"), std::string::npos);
}

TEST_F(SvmFile, LoaderSurvivesRandomCorruption) {
  std::mt19937_64 rng(11);
  for (int i = 0; i < 300; ++i) {
    std::string m = model_, t = meta_;
    std::string& victim = (i % 3 == 0) ? t : m;
    for (int k = 0; k < 3; ++k) {
      std::uniform_int_distribution<std::size_t> pos(0, victim.size() - 1);
      victim[pos(rng)] = static_cast<char>(rng() & 0xff);
    }
    std::string err;
    auto c = SvmClassifier::loadFromStrings(m, t, &err);
    if (c) {
      const double x[2] = {0.1, 50.0};
      (void)c->probability(x);
    } else {
      EXPECT_FALSE(err.empty());
    }
  }
}

TEST_F(SvmFile, SaveRejectsBadMetadata) {
  EXPECT_FALSE(clf_->save(prefix_ + "x", {{"dims", "5"}}, &err_));
  EXPECT_FALSE(clf_->save(prefix_ + "x", {{"bad key", "5"}}, &err_));
  EXPECT_FALSE(clf_->save(prefix_ + "x", {{"k", "two\nlines"}}, &err_));
}

// Models written before the loader moved to KeyValueFile (the fuzz seeds were saved by that
// code: meta, NUL, model) still load, and give the probabilities they were trained with.
TEST(SvmLegacyFiles, ModelsSavedByTheOldWriterStillLoad) {
  for (const char* name : {"generic_2d", "remission_3d", "remission_3d_coverage", "truncated"}) {
    const std::string blob = readAll(std::string("../fuzz/corpus/model_loader/") + name);
    const std::size_t nul = blob.find('\0');
    ASSERT_NE(nul, std::string::npos) << name;
    std::string err;
    std::map<std::string, std::string> md;
    auto c = SvmClassifier::loadFromStrings(blob.substr(nul + 1), blob.substr(0, nul), &err, &md);
    if (std::string(name) == "truncated") {
      EXPECT_FALSE(c);
      EXPECT_NE(err.find("model"), std::string::npos) << err;
      continue;
    }
    ASSERT_TRUE(c) << name << ": " << err;
    EXPECT_EQ(md.at("format"), "vegetation_nav_svm");
    EXPECT_EQ(std::to_string(c->supportVectors()), md.at("support_vectors"));
    EXPECT_EQ(c->dims(), std::string(name) == "generic_2d" ? 2u : 3u);
    EXPECT_LT(c->plattA(), 0.0);
    // Saved again and loaded back: the very same function.
    const std::string prefix = tmpPrefix(std::string("legacy_") + name);
    std::map<std::string, std::string> caller;
    for (const auto& kv : md)
      if (kv.first == "sensor" || kv.first == "mounting" || kv.first.rfind("coverage_", 0) == 0)
        caller.insert(kv);
    ASSERT_TRUE(c->save(prefix, caller, &err)) << err;
    auto again = SvmClassifier::load(prefix, &err);
    ASSERT_TRUE(again) << err;
    const double x[3] = {0.4, 0.6, 900.0};
    EXPECT_EQ(again->rawDecision(x), c->rawDecision(x));
    EXPECT_EQ(again->probability(x), c->probability(x));
    std::remove((prefix + ".model").c_str());
    std::remove((prefix + ".meta").c_str());
  }
}

TEST_F(SvmFile, MetaIsAKeyValueFileAndAnyValueRoundTrips) {
  const std::map<std::string, std::string> odd = {{"note", "run #3 (wet)"},
                                                  {"quoted", "\"as is\""},
                                                  {"single", "'x' # y"},
                                                  {"padded", "  spaces  "},
                                                  {"empty", ""}};
  ASSERT_TRUE(clf_->save(prefix_, odd, &err_)) << err_;
  KeyValueFile kv;
  ASSERT_TRUE(kv.load(prefix_ + ".meta", &err_)) << err_;  // the metadata parser reads it
  EXPECT_EQ(kv.values().at("format"), "vegetation_nav_svm");
  std::map<std::string, std::string> md;
  ASSERT_TRUE(SvmClassifier::load(prefix_, &err_, &md)) << err_;
  for (const auto& e : odd) EXPECT_EQ(md.at(e.first), e.second) << e.first;
}

TEST_F(SvmFile, ErrorsNameTheFileAndTheLine) {
  auto lineOf = [](const std::string& text, const std::string& what) {
    const std::size_t p = text.find(what);
    return 1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + p, '\n'));
  };
  const std::string platt = meta_.substr(meta_.find("platt_a: "));
  const std::string platt_line = platt.substr(0, platt.find('\n'));
  const std::string bad_meta = replace(meta_, platt_line, "platt_a: 0.5");
  std::ofstream(prefix_ + ".meta") << bad_meta;
  std::string err;
  EXPECT_FALSE(SvmClassifier::load(prefix_, &err));
  EXPECT_NE(err.find(prefix_ + ".meta: line " + std::to_string(lineOf(bad_meta, "platt_a"))),
            std::string::npos)
      << err;
  std::ofstream(prefix_ + ".meta") << meta_ + "no colon here\n";
  EXPECT_FALSE(SvmClassifier::load(prefix_, &err));
  EXPECT_NE(err.find(prefix_ + ".meta: line "), std::string::npos) << err;
  std::ofstream(prefix_ + ".meta") << meta_;
  const std::string bad_model = replace(model_, "2:", "2:x");
  std::ofstream(prefix_ + ".model") << bad_model;
  EXPECT_FALSE(SvmClassifier::load(prefix_, &err));
  EXPECT_NE(err.find(prefix_ + ".model: line " + std::to_string(lineOf(bad_model, "2:x"))),
            std::string::npos)
      << err;
}
