// config/<nodelet>.yaml holds exactly the defaults of the nodelet's Config: the same names and
// the same values, so a launch file loading it changes nothing, and a stale file (a renamed
// parameter, a changed default) fails here. Regenerate with `print_config --write-dir config`.
#include <gtest/gtest.h>

#include <map>

#include "vegetation_nav/core/io/key_value_file.hpp"
#include "vegetation_nav/ros/nodelet_configs.hpp"

using namespace vegetation_nav;

TEST(ConfigFiles, EveryNodeletYamlMatchesItsConfigDefaults) {
  const auto configs = nodeletConfigs();
  ASSERT_GE(configs.size(), 3u);
  for (const auto& c : configs) {
    SCOPED_TRACE(c.name);
    KeyValueFile f;
    std::string err;
    ASSERT_TRUE(f.load("../config/" + c.name + ".yaml", &err)) << err;
    std::map<std::string, std::string> want;
    for (const auto& field : c.fields) want[field.name] = field.value;
    for (const auto& kv : f.values()) {
      auto it = want.find(kv.first);
      ASSERT_NE(it, want.end()) << "config/" << c.name << ".yaml has '" << kv.first
                                << "', which is not a parameter";
      if (it->second != kv.second) {
        // Numbers may be written differently ("0.50" vs "0.5"): compare as numbers then.
        double a = 0, b = 0;
        const bool numeric = parseFiniteDouble(it->second, &a) && parseFiniteDouble(kv.second, &b);
        EXPECT_TRUE(numeric && a == b) << kv.first << ": file has '" << kv.second
                                       << "', the default is '" << it->second << "'";
      }
      want.erase(it);
    }
    for (const auto& missing : want) ADD_FAILURE() << "missing in the file: " << missing.first;
  }
}
