// One field list per Config (config_fields.hpp): the key-value reader's policy (unknown names,
// types, ranges, choices, negative counts), the describer's YAML that reads back to the same
// values, and that a bad value leaves the others as given.
#include <gtest/gtest.h>

#include "vegetation_nav/core/io/config_fields.hpp"
#include "vegetation_nav/core/io/key_value_file.hpp"
#include "vegetation_nav/core/sweep/scan_front_end.hpp"

using namespace vegetation_nav;

namespace {
struct Toy {
  double gain = 1.5;
  int count = 3;
  std::size_t size = 10;
  bool on = true;
  std::string mode = "a";
  struct Inner {
    double x = 0.25;
    void visit(ConfigVisitor& v) { v.field("x", &x, 0.0, 1.0, "[m] inner"); }
  } inner;
  void visit(ConfigVisitor& v) {
    v.field("gain", &gain, 0.0, 10.0, "gain");
    v.field("count", &count, 0, 100, "count");
    v.field("size", &size, 1, 1000, "size");
    v.field("on", &on, "switch");
    v.field("mode", &mode, {"a", "b"}, "mode");
    v.nested("inner", &inner);
  }
  bool validate(std::string* why) const {
    if (mode == "b" && count == 0) {
      if (why) *why = "mode b needs count > 0";
      return false;
    }
    return true;
  }
};
}  // namespace

TEST(ConfigFields, ReaderAppliesValuesAndNestedNames) {
  Toy t;
  std::string err;
  ASSERT_TRUE(applyConfigValues({{"gain", "2"}, {"inner/x", "0.5"}, {"mode", "b"}, {"on", "false"}},
                                "--set", &t, &err))
      << err;
  EXPECT_DOUBLE_EQ(t.gain, 2.0);
  EXPECT_DOUBLE_EQ(t.inner.x, 0.5);
  EXPECT_EQ(t.mode, "b");
  EXPECT_FALSE(t.on);
}

TEST(ConfigFields, EveryBadValueIsNamedOthersKept) {
  Toy t;
  std::string err;
  EXPECT_FALSE(applyConfigValues({{"gain", "20"},
                                  {"count", "1.5"},
                                  {"size", "-1"},
                                  {"on", "yes"},
                                  {"mode", "c"},
                                  {"inner/x", "0.75"},
                                  {"gian", "1"}},
                                 "test.yaml", &t, &err));
  for (const char* what : {"gain: 20 is outside", "count: '1.5' is not an integer",
                           "size: -1 is outside", "on: 'yes'", "mode: 'c' is not one of a, b",
                           "unknown parameter 'gian'"})
    EXPECT_NE(err.find(what), std::string::npos) << what << " not in:\n" << err;
  EXPECT_DOUBLE_EQ(t.inner.x, 0.75);  // the good one is applied
  EXPECT_EQ(t.size, 10u);             // no wrap of -1
  EXPECT_DOUBLE_EQ(t.gain, 1.5);
}

TEST(ConfigFields, ValidateRunsAfterReading) {
  Toy t;
  std::string err;
  EXPECT_FALSE(applyConfigValues({{"mode", "b"}, {"count", "0"}}, "--set", &t, &err));
  EXPECT_NE(err.find("mode b needs count > 0"), std::string::npos) << err;
}

TEST(ConfigFields, DescribedYamlReadsBackToTheDefaults) {
  ScanFrontEndConfig defaults;
  ConfigDescriber d;
  defaults.visit(d);
  ASSERT_GT(d.rows().size(), 20u);
  KeyValueFile f;
  std::string err;
  ASSERT_TRUE(f.parse(d.yaml(), &err)) << err << "\n" << d.yaml();
  EXPECT_EQ(f.values().at("normals/min_gate"), formatConfigDouble(defaults.assembler.normals.min_gate));
  // Every described name reads back, and changes nothing.
  std::vector<std::pair<std::string, std::string>> values(f.values().begin(), f.values().end());
  ScanFrontEndConfig c;
  ASSERT_TRUE(applyConfigValues(values, "yaml", &c, &err)) << err;
  ConfigDescriber again;
  c.visit(again);
  ASSERT_EQ(again.rows().size(), d.rows().size());
  for (std::size_t k = 0; k < d.rows().size(); ++k) EXPECT_EQ(again.rows()[k].value, d.rows()[k].value);
}
