// The one parameter policy (ros/params.hpp) on a fake parameter server: absent keeps the
// default, wrong types / ranges / choices / negative counts are errors naming the parameter,
// one bad parameter does not reset the others, and validate() runs on the result.
#include <gtest/gtest.h>

#include <map>

#include "vegetation_nav/core/sweep/sweep_assembler.hpp"
#include "vegetation_nav/ros/params.hpp"

using namespace vegetation_nav;

namespace {

struct Fake {
  std::map<std::string, XmlRpc::XmlRpcValue> values;
  RosParamReader reader() {
    return RosParamReader(
        [this](const std::string& n, XmlRpc::XmlRpcValue* v) {
          auto it = values.find(n);
          if (it == values.end()) return false;
          *v = it->second;
          return true;
        },
        "/node");
  }
};

}  // namespace

TEST(RosParams, AbsentKeepsDefaultsPresentOverrides) {
  Fake f;
  f.values["mode"] = std::string("fixed");
  f.values["scans_per_sweep"] = 40;
  f.values["min_range"] = 1;  // an int for a double is fine
  f.values["normals/min_gate"] = 0.2;
  SweepAssemblerConfig c;
  RosParamReader r = f.reader();
  std::string err;
  ASSERT_TRUE(readParams(r, &c, &err)) << err;
  EXPECT_EQ(c.mode, "fixed");
  EXPECT_EQ(c.scans_per_sweep, 40);
  EXPECT_DOUBLE_EQ(c.min_range, 1.0);
  EXPECT_DOUBLE_EQ(c.normals.min_gate, 0.2);
  EXPECT_EQ(c.max_scans_per_sweep, SweepAssemblerConfig().max_scans_per_sweep);
}

TEST(RosParams, BadValuesAreNamedAndDoNotResetTheOthers) {
  Fake f;
  f.values["mode"] = std::string("sideways");     // not a choice
  f.values["scans_per_sweep"] = 7.5;              // not an integer
  f.values["min_scans_per_sweep"] = -3;           // out of range (no wrap)
  f.values["compute_normals"] = 1;                // an int is not a bool
  f.values["max_range"] = std::string("far");     // a string for a number
  f.values["tilt_hysteresis"] = 0.01;             // good: must be kept
  SweepAssemblerConfig c;
  RosParamReader r = f.reader();
  std::string err;
  EXPECT_FALSE(readParams(r, &c, &err));
  for (const char* name : {"/node/mode", "/node/scans_per_sweep", "/node/min_scans_per_sweep",
                           "/node/compute_normals", "/node/max_range"})
    EXPECT_NE(err.find(name), std::string::npos) << name << " missing in: " << err;
  EXPECT_EQ(r.errors().size(), 5u) << err;
  EXPECT_DOUBLE_EQ(c.tilt_hysteresis, 0.01);
  EXPECT_EQ(c.mode, "nodding");  // the bad one keeps its default
}

TEST(RosParams, ValidateRunsOnTheCombination) {
  Fake f;
  f.values["mode"] = std::string("fixed");
  f.values["scans_per_sweep"] = 0;
  f.values["distance_per_sweep"] = 0.0;
  SweepAssemblerConfig c;
  RosParamReader r = f.reader();
  std::string err;
  EXPECT_FALSE(readParams(r, &c, &err));
  EXPECT_NE(err.find("fixed mode needs"), std::string::npos) << err;
}
