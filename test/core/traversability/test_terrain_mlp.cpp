#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>

#include "vegetation_nav/core/io/atomic_file.hpp"
#include "vegetation_nav/core/traversability/terrain_mlp.hpp"

using namespace vegetation_nav;

namespace {

/// Three separable clusters in (absolute height, relative height) [m], like clean cells:
/// path near 0, grass a few cm up, obstacles above phi with a step to their neighbours.
std::vector<TerrainPattern> toySet(std::size_t per_class, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<TerrainPattern> out;
  for (std::size_t i = 0; i < per_class; ++i) {
    out.push_back({static_cast<float>(0.008 * u(rng)), static_cast<float>(0.01 * u(rng)),
                   TerrainClass::Navigable});
    out.push_back({static_cast<float>(0.03 + 0.03 * u(rng)), static_cast<float>(0.015 * u(rng)),
                   TerrainClass::PartiallyNavigable});
    out.push_back({static_cast<float>(0.15 + 0.4 * u(rng)), static_cast<float>(0.3 * u(rng)),
                   TerrainClass::NonNavigable});
  }
  return out;
}

TerrainMlpConfig toyConfig(int hidden, uint64_t seed = 1) {
  TerrainMlpConfig c;
  c.hidden = hidden;
  c.epochs = 300;
  c.seed = seed;
  return c;
}

std::string tempPath(const std::string& name) {
  return "/tmp/test_terrain_mlp_" + std::to_string(getpid()) + "_" + name;
}

const TerrainMlp& trainedNet() {
  static TerrainMlp net;
  static bool done = false;
  if (!done) {
    std::string err;
    EXPECT_TRUE(TerrainMlp::train(toySet(60, 1), toySet(40, 2), toyConfig(4), &net, nullptr,
                                  nullptr, &err))
        << err;
    done = true;
  }
  return net;
}

}  // namespace

TEST(TerrainMlp, LearnsASeparableToySet) {
  const auto train = toySet(60, 1), validation = toySet(40, 2);
  for (int h : {4, 32}) {
    TerrainMlp net;
    MlpLearningCurve curve;
    int calls = 0;
    std::string err;
    ASSERT_TRUE(TerrainMlp::train(train, validation, toyConfig(h), &net, &curve,
                                  [&](int, double, double) { ++calls; }, &err))
        << err;
    EXPECT_EQ(net.hidden(), h);
    ASSERT_EQ(curve.train_mse.size(), 300u);
    ASSERT_EQ(curve.validation_mse.size(), 300u);
    EXPECT_EQ(calls, 300);
    EXPECT_GT(curve.train_mse.front(), 0.02) << h;  // it really learned something
    EXPECT_LT(curve.train_mse.back(), 0.005) << h;
    EXPECT_LT(curve.validation_mse.back(), 0.005) << h;
    EXPECT_NEAR(curve.train_mse.back(), net.mse(train), 1e-12);
    const MlpAnalysis a = net.analyze(validation);
    EXPECT_EQ(a.total(), validation.size());
    EXPECT_GE(a.rightShare(), 0.99) << h;
    EXPECT_EQ(net.classify(0.002, 0.003), TerrainClass::Navigable);
    EXPECT_EQ(net.classify(0.045, 0.005), TerrainClass::PartiallyNavigable);
    EXPECT_EQ(net.classify(0.40, 0.25), TerrainClass::NonNavigable);
    EXPECT_EQ(net.classify(NAN, 0.0), TerrainClass::Unknown);  // a cell without method 2
  }
}

TEST(TerrainMlp, DeterministicGivenASeed) {
  const auto train = toySet(30, 5);
  TerrainMlp a, b, c;
  std::string err;
  TerrainMlpConfig cfg = toyConfig(8, 7);
  cfg.epochs = 50;
  ASSERT_TRUE(TerrainMlp::train(train, {}, cfg, &a, nullptr, nullptr, &err)) << err;
  ASSERT_TRUE(TerrainMlp::train(train, {}, cfg, &b, nullptr, nullptr, &err)) << err;
  cfg.seed = 8;
  ASSERT_TRUE(TerrainMlp::train(train, {}, cfg, &c, nullptr, nullptr, &err)) << err;
  double oa[3], ob[3], oc[3];
  bool differs = false;
  for (double x : {0.0, 0.02, 0.05, 0.1, 0.3}) {
    a.outputs(x, 0.01, oa);
    b.outputs(x, 0.01, ob);
    c.outputs(x, 0.01, oc);
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(oa[k], ob[k]);  // bit for bit
      differs |= oa[k] != oc[k];
    }
  }
  EXPECT_TRUE(differs);
}

TEST(TerrainMlp, UnknownRuleIs402040) {
  const MlpDecisionRule r;  // h = 0.6, l = 0.4
  auto d = [&](double a, double b, double c) {
    const double o[3] = {a, b, c};
    return TerrainMlp::decide(o, r);
  };
  EXPECT_EQ(d(0.9, 0.1, 0.05), TerrainClass::Navigable);
  EXPECT_EQ(d(0.1, 0.8, 0.2), TerrainClass::PartiallyNavigable);
  EXPECT_EQ(d(0.0, 0.4, 0.6), TerrainClass::NonNavigable);  // both limits inclusive
  EXPECT_EQ(d(0.7, 0.5, 0.1), TerrainClass::Unknown);       // a unit in the middle band
  EXPECT_EQ(d(0.7, 0.65, 0.1), TerrainClass::Unknown);      // two confident units
  EXPECT_EQ(d(0.55, 0.3, 0.2), TerrainClass::Unknown);      // winner not confident
  EXPECT_EQ(d(0.3, 0.2, 0.1), TerrainClass::Unknown);       // nothing confident
  EXPECT_EQ(d(0.9, NAN, 0.0), TerrainClass::Unknown);
  MlpDecisionRule loose;
  loose.high = 0.5;
  loose.low = 0.5;
  EXPECT_FALSE(loose.validate(nullptr));  // low must stay below high
  loose.low = 0.45;
  const double o[3] = {0.55, 0.3, 0.2};
  EXPECT_EQ(TerrainMlp::decide(o, loose), TerrainClass::Navigable);

  // Table 1 counts: right, wrong and unknown, and the confusion.
  MlpAnalysis a;
  a.add(TerrainClass::Navigable, TerrainClass::Navigable);
  a.add(TerrainClass::Navigable, TerrainClass::PartiallyNavigable);
  a.add(TerrainClass::NonNavigable, TerrainClass::Unknown);
  a.add(TerrainClass::NonNavigable, TerrainClass::NonNavigable);
  EXPECT_EQ(a.right, 2u);
  EXPECT_EQ(a.wrong, 1u);
  EXPECT_EQ(a.unknown, 1u);
  EXPECT_DOUBLE_EQ(a.rightShare(), 0.5);
  EXPECT_DOUBLE_EQ(a.unknownShare(), 0.25);
  EXPECT_EQ(a.confusion[0][1], 1u);
  EXPECT_EQ(a.confusion[2][3], 1u);
}

TEST(TerrainMlp, RefusesBadTrainingInput) {
  TerrainMlp net;
  std::string err;
  EXPECT_FALSE(TerrainMlp::train({}, {}, toyConfig(4), &net, nullptr, nullptr, &err));
  EXPECT_NE(err.find("no training patterns"), std::string::npos);
  auto bad = toySet(5, 1);
  bad[3].rel_height = NAN;
  EXPECT_FALSE(TerrainMlp::train(bad, {}, toyConfig(4), &net, nullptr, nullptr, &err));
  bad = toySet(5, 1);
  bad[0].label = TerrainClass::Unknown;
  EXPECT_FALSE(TerrainMlp::train(bad, {}, toyConfig(4), &net, nullptr, nullptr, &err));
  TerrainMlpConfig c = toyConfig(0);
  EXPECT_FALSE(TerrainMlp::train(toySet(5, 1), {}, c, &net, nullptr, nullptr, &err));
  EXPECT_NE(err.find("hidden"), std::string::npos);
  EXPECT_FALSE(net.trained());
}

TEST(TerrainMlp, SaveLoadRoundTrip) {
  const TerrainMlp& net = trainedNet();
  const std::string path = tempPath("roundtrip.mlp");
  std::string err;
  ASSERT_TRUE(net.save(path, {{"phi_m", "0.1"}, {"train_seeds", "101,102"}}, &err)) << err;
  TerrainMlp back;
  ASSERT_TRUE(back.load(path, &err)) << err;
  EXPECT_EQ(back.hidden(), 4);
  EXPECT_EQ(back.metadata().at("train_seeds"), "101,102");
  double a[3], b[3];
  for (double x : {0.0, 0.01, 0.04, 0.2})
    for (double y : {0.0, 0.05, 0.3}) {
      net.outputs(x, y, a);
      back.outputs(x, y, b);
      for (int k = 0; k < 3; ++k) EXPECT_EQ(a[k], b[k]);  // full precision
    }
  EXPECT_FALSE(net.save(path, {{"hidden", "3"}}, &err));  // reserved key
  EXPECT_NE(err.find("reserved"), std::string::npos);
  EXPECT_FALSE(net.save(path, {{"bad key", "x"}}, &err));
  EXPECT_FALSE(TerrainMlp().save(path, {}, &err));  // nothing trained
  std::remove(path.c_str());
}

// The input transform: asinh(h / s) spreads millimetres and decimetres alike; a linear model
// (s = 0) is still written as version 1, and both round-trip to identical outputs.
TEST(TerrainMlp, InputTransformIsStoredWithTheModel) {
  const auto train = toySet(60, 1), validation = toySet(40, 2);
  for (double s : {0.0, 0.005}) {
    TerrainMlpConfig c = toyConfig(4);
    c.input_asinh_scale_m = s;
    TerrainMlp net;
    std::string err;
    ASSERT_TRUE(TerrainMlp::train(train, validation, c, &net, nullptr, nullptr, &err)) << err;
    EXPECT_EQ(net.inputAsinhScale(), s);
    EXPECT_GT(net.analyze(validation).rightShare(), 0.9) << s;
    const std::string path = tempPath("transform.mlp");
    ASSERT_TRUE(net.save(path, {}, &err)) << err;
    std::string text;
    ASSERT_TRUE(readFile(path, &text, &err)) << err;
    EXPECT_NE(text.find(s > 0 ? "version: 2" : "version: 1"), std::string::npos) << s;
    EXPECT_EQ(text.find("input_asinh_scale_m") != std::string::npos, s > 0);
    TerrainMlp back;
    ASSERT_TRUE(back.load(path, &err)) << err;
    std::remove(path.c_str());
    EXPECT_EQ(back.inputAsinhScale(), s);
    double a[3], b[3];
    for (double x : {0.0, 0.003, 0.02, 0.12, 0.8}) {
      net.outputs(x, 0.004, a);
      back.outputs(x, 0.004, b);
      for (int k = 0; k < 3; ++k) EXPECT_EQ(a[k], b[k]);
    }
  }
  TerrainMlpConfig bad = toyConfig(4);
  std::string why;
  bad.input_asinh_scale_m = -0.001;
  EXPECT_FALSE(bad.validate(&why));
  bad.input_asinh_scale_m = 1.0;  // above input_clip_m
  EXPECT_FALSE(bad.validate(&why));
  EXPECT_NE(why.find("input_asinh_scale_m"), std::string::npos);
}

TEST(TerrainMlp, RejectsMalformedFiles) {
  const TerrainMlp& net = trainedNet();
  const std::string path = tempPath("good.mlp");
  std::string err, good;
  ASSERT_TRUE(net.save(path, {{"note", "x"}}, &err)) << err;
  ASSERT_TRUE(readFile(path, &good, &err)) << err;
  std::remove(path.c_str());
  auto replaceLine = [&](const std::string& key, const std::string& line) {
    std::istringstream in(good);
    std::string l, out;
    while (std::getline(in, l)) out += (l.rfind(key + ":", 0) == 0 ? line : l) + "\n";
    return out;
  };
  auto dropLine = [&](const std::string& key) { return replaceLine(key, "# dropped"); };
  struct Case {
    std::string name, text, expect;
  };
  const std::vector<Case> cases = {
      {"empty", "", "empty"},
      {"garbage", "this is not a model\n", "expected 'key: value'"},
      {"truncated mid-value", good.substr(0, good.size() * 2 / 3), "truncated"},
      {"truncated at a line end", good.substr(0, good.rfind('\n', good.size() / 2) + 1), ""},
      {"wrong format", replaceLine("format", "format: vegetation_nav_svm"), "format"},
      {"future version", replaceLine("version", "version: 3"), "version 3"},
      // An asinh model read as linear would answer wrongly: version and key go together.
      {"asinh model as version 1", replaceLine("version", "version: 1"), "version-1"},
      {"asinh scale lost", replaceLine("input_asinh_scale_m", "# dropped"), "input_asinh_scale_m"},
      {"asinh scale negative", replaceLine("input_asinh_scale_m", "input_asinh_scale_m: -0.005"),
       "input_asinh_scale_m"},
      {"lost line", dropLine("note"), "key_count"},
      {"hidden count mismatch", replaceLine("hidden", "hidden: 5"), "expected 10"},
      {"hidden zero", replaceLine("hidden", "hidden: 0"), "hidden must be"},
      {"short weight list", replaceLine("b_output", "b_output: [0.1, 0.2]"), "b_output"},
      {"nan weight", replaceLine("b_output", "b_output: [0.1, nan, 0.2]"), "not a finite number"},
      {"unclosed list", replaceLine("w_output", "w_output: [0.1, 0.2"), "expected a list"},
      {"zero scale", replaceLine("input_scale", "input_scale: [0, 1]"), "input_scale"},
      {"bad rule", replaceLine("rule_low", "rule_low: 0.7"), "low < high"},
      {"wrong inputs", replaceLine("inputs", "inputs: 3"), "inputs must be 2"},
      {"other features", replaceLine("input_names", "input_names: a,b"), "input_names"},
  };
  for (const Case& c : cases) {
    TerrainMlp m = net;  // a failed load keeps what was there
    std::string why;
    EXPECT_FALSE(m.loadFromString(c.text, &why)) << c.name;
    EXPECT_FALSE(why.empty()) << c.name;
    if (!c.expect.empty()) {
      EXPECT_NE(why.find(c.expect), std::string::npos) << c.name << ": " << why;
    }
    EXPECT_EQ(m.hidden(), 4) << c.name;
    EXPECT_EQ(m.classify(0.002, 0.003), net.classify(0.002, 0.003)) << c.name;
  }
  TerrainMlp m;
  EXPECT_TRUE(m.loadFromString(good, &err)) << err;  // the unmodified text loads
  EXPECT_FALSE(m.load("/nonexistent/dir/model.mlp", &err));
  EXPECT_NE(err.find("/nonexistent/dir/model.mlp"), std::string::npos);
}
