// cfg/<Nodelet>Reconfigure.cfg against the nodelet Configs: every reconfigurable value is a
// field of the Config with the same type, default and bounds (a changed core default or range
// fails here), and requests go through the Config's own checks: out of bounds, unknown names
// and invalid combinations are refused and leave the Config as it was.
#include <gtest/gtest.h>

#include <map>

#include "vegetation_nav/GlobalPlannerReconfigureConfig.h"
#include "vegetation_nav/RemissionClassifierReconfigureConfig.h"
#include "vegetation_nav/TraversabilityGridReconfigureConfig.h"
#include "vegetation_nav/VegetationMapReconfigureConfig.h"
#include "vegetation_nav/ros/nodelet_configs.hpp"
#include "vegetation_nav/ros/reconfigure.hpp"

using namespace vegetation_nav;

namespace {

/// Type, default and bounds of every numeric or bool field, as numbers.
struct FieldSpec {
  std::string type;
  double value = 0, min = 0, max = 0;
};
class SpecCollector : public ConfigVisitor {
 public:
  std::map<std::string, FieldSpec> specs;
  void field(const std::string& n, double* v, double lo, double hi, const char*) override {
    specs[fullName(n)] = {"double", *v, lo, hi};
  }
  void field(const std::string& n, int* v, int lo, int hi, const char*) override {
    specs[fullName(n)] = {"int", double(*v), double(lo), double(hi)};
  }
  void field(const std::string& n, std::size_t* v, std::size_t lo, std::size_t hi,
             const char*) override {
    specs[fullName(n)] = {"int", double(*v), double(lo), double(hi)};
  }
  void field(const std::string& n, bool* v, const char*) override {
    specs[fullName(n)] = {"bool", double(*v), 0, 1};
  }
  void field(const std::string& n, std::string*, const std::vector<std::string>&,
             const char*) override {
    specs[fullName(n)] = {"string", 0, 0, 0};
  }
};

std::map<std::string, double> doubles(const dynamic_reconfigure::Config& m) {
  std::map<std::string, double> out;
  for (const auto& d : m.doubles) out[d.name] = d.value;
  for (const auto& i : m.ints) out[i.name] = i.value;
  for (const auto& b : m.bools) out[b.name] = b.value;
  return out;
}

template <class DrConfig, class Config>
void expectCfgMatchesConfig(const char* name) {
  SCOPED_TRACE(name);
  Config c;
  SpecCollector sc;
  c.visit(sc);
  dynamic_reconfigure::Config dflt, lo, hi;
  DrConfig::__getDefault__().__toMessage__(dflt);
  DrConfig::__getMin__().__toMessage__(lo);
  DrConfig::__getMax__().__toMessage__(hi);
  EXPECT_TRUE(dflt.strs.empty()) << "string parameters are not reconfigurable";
  const auto d = doubles(dflt), mn = doubles(lo), mx = doubles(hi);
  ASSERT_FALSE(d.empty());
  for (const auto& kv : d) {
    SCOPED_TRACE(kv.first);
    auto it = sc.specs.find(kv.first);
    ASSERT_NE(it, sc.specs.end()) << "the .cfg's parameter is not a field of the Config";
    EXPECT_EQ(kv.second, it->second.value) << "default differs from the Config's";
    if (it->second.type == "bool") continue;
    EXPECT_EQ(mn.at(kv.first), it->second.min) << "lower bound differs from the Config's";
    EXPECT_EQ(mx.at(kv.first), it->second.max) << "upper bound differs from the Config's";
  }
  // The message of a default Config is the .cfg's defaults.
  dynamic_reconfigure::Config msg;
  std::string err;
  ASSERT_TRUE((reconfigureMessage<DrConfig>(c, &msg, &err))) << err;
  EXPECT_EQ(doubles(msg), d);
}

dynamic_reconfigure::Config request(const std::string& name, double value) {
  dynamic_reconfigure::Config m;
  dynamic_reconfigure::DoubleParameter p;
  p.name = name;
  p.value = value;
  m.doubles.push_back(p);
  return m;
}

}  // namespace

TEST(Reconfigure, CfgDefaultsAndBoundsAreTheConfigs) {
  expectCfgMatchesConfig<RemissionClassifierReconfigureConfig, RemissionClassifierNodeletConfig>(
      "remission_classifier");
  expectCfgMatchesConfig<GlobalPlannerReconfigureConfig, GlobalPlannerNodeletConfig>("global_planner");
  expectCfgMatchesConfig<TraversabilityGridReconfigureConfig, TraversabilityGridNodeletConfig>(
      "traversability_grid");
  expectCfgMatchesConfig<VegetationMapReconfigureConfig, VegetationMapNodeletConfig>("vegetation_map");
}

TEST(Reconfigure, GoodValueIsApplied) {
  RemissionClassifierNodeletConfig cur, next;
  std::string err;
  ASSERT_TRUE(applyReconfigure(request("max_range", 3.5), cur, &next, &err)) << err;
  EXPECT_EQ(next.classifier.max_range, 3.5);
  EXPECT_EQ(next.classifier.prior, cur.classifier.prior);  // the rest is untouched
  dynamic_reconfigure::Config msg;
  ASSERT_TRUE((reconfigureMessage<RemissionClassifierReconfigureConfig>(next, &msg, &err))) << err;
  ASSERT_EQ(msg.doubles.size(), 1u);
  EXPECT_EQ(msg.doubles[0].value, 3.5);
}

TEST(Reconfigure, OutOfBoundsIsRefusedNotClamped) {
  RemissionClassifierNodeletConfig cur, next;
  next.classifier.max_range = 42.0;  // must stay untouched on refusal
  std::string err;
  EXPECT_FALSE(applyReconfigure(request("max_range", 1000.0), cur, &next, &err));
  EXPECT_NE(err.find("max_range"), std::string::npos) << err;
  EXPECT_NE(err.find("outside"), std::string::npos) << err;
  EXPECT_EQ(next.classifier.max_range, 42.0);
  TraversabilityGridNodeletConfig g, gn;
  EXPECT_FALSE(applyReconfigure(request("phi_m", 0.0), g, &gn, &err));
  EXPECT_NE(err.find("phi_m"), std::string::npos) << err;
}

TEST(Reconfigure, InvalidCombinationIsRefused) {
  // 1e6 is within the field's bounds [0, 1e6], but the cost model's validate() wants < 1e6.
  GlobalPlannerNodeletConfig p, pn;
  std::string err;
  EXPECT_FALSE(applyReconfigure(request("vegetation_weight", 1e6), p, &pn, &err));
  EXPECT_NE(err.find("vegetation_weight"), std::string::npos) << err;
  EXPECT_EQ(pn.replanner.planner.cost.vegetation_weight, 10.0);
  EXPECT_TRUE(applyReconfigure(request("vegetation_weight", 25.0), p, &pn, &err)) << err;
  EXPECT_EQ(pn.replanner.planner.cost.vegetation_weight, 25.0);
  // The clamps must bracket the prior (0.5); each alone is within its bounds.
  VegetationMapNodeletConfig m, mn;
  EXPECT_FALSE(applyReconfigure(request("vegetation_clamp_min", 0.7), m, &mn, &err));
  EXPECT_NE(err.find("vegetation_clamp_min"), std::string::npos) << err;
  dynamic_reconfigure::Config both = request("vegetation_clamp_min", 0.01);
  both.doubles.push_back(request("vegetation_clamp_max", 0.99).doubles[0]);
  ASSERT_TRUE(applyReconfigure(both, m, &mn, &err)) << err;
  EXPECT_EQ(mn.map.vegetation_clamp_min, 0.01);
  EXPECT_EQ(mn.map.vegetation_clamp_max, 0.99);
}

TEST(Reconfigure, UnknownNameIsRefused) {
  TraversabilityGridNodeletConfig g, gn;
  std::string err;
  EXPECT_FALSE(applyReconfigure(request("phi", 0.2), g, &gn, &err));
  EXPECT_NE(err.find("unknown parameter 'phi'"), std::string::npos) << err;
}

TEST(Reconfigure, FillRefusesACfgThatDoesNotFitTheConfig) {
  dynamic_reconfigure::Config m = request("no_such_field", 1.0);
  RemissionClassifierNodeletConfig c;
  ConfigDescriber d;
  c.visit(d);
  std::string err;
  EXPECT_FALSE(fillReconfigure(d.rows(), &m, &err));
  EXPECT_NE(err.find("no_such_field"), std::string::npos) << err;
  dynamic_reconfigure::Config wrong_type;
  dynamic_reconfigure::IntParameter i;
  i.name = "max_range";
  wrong_type.ints.push_back(i);
  EXPECT_FALSE(fillReconfigure(d.rows(), &wrong_type, &err));
  EXPECT_NE(err.find("max_range"), std::string::npos) << err;
}
