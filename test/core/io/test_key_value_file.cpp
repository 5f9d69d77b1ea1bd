#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>

#include "vegetation_nav/core/io/key_value_file.hpp"

using vegetation_nav::KeyValueFile;

TEST(KeyValueFile, ParsesValuesCommentsQuotesAndLists) {
  KeyValueFile f;
  std::string err;
  ASSERT_TRUE(f.parse("# sensor\nname: \"lms # 291\"  # trailing\nbeams: 181\n"
                      "fov: 3.14159\nlist: [1, 2.5, -3]\n\n",
                      &err))
      << err;
  std::string name;
  ASSERT_TRUE(f.getString("name", &name, &err));
  EXPECT_EQ(name, "lms # 291");
  long beams = 0;
  ASSERT_TRUE(f.getInt("beams", &beams, &err));
  EXPECT_EQ(beams, 181);
  double fov = 0;
  ASSERT_TRUE(f.getDouble("fov", &fov, &err));
  EXPECT_DOUBLE_EQ(fov, 3.14159);
  std::vector<double> list;
  ASSERT_TRUE(f.getDoubleList("list", &list, &err));
  ASSERT_EQ(list.size(), 3u);
  EXPECT_DOUBLE_EQ(list[1], 2.5);
}

TEST(KeyValueFile, RejectsMalformedInputWithLineNumbers) {
  KeyValueFile f;
  std::string err;
  EXPECT_FALSE(f.parse("a: 1\nthis is not a pair\n", &err));
  EXPECT_NE(err.find("line 2"), std::string::npos) << err;
  EXPECT_FALSE(f.parse("a: 1\na: 2\n", &err));
  EXPECT_NE(err.find("duplicate"), std::string::npos) << err;
}

TEST(KeyValueFile, TypedGettersRejectJunkNanAndMissing) {
  KeyValueFile f;
  std::string err;
  ASSERT_TRUE(f.parse("x: 1.5x\ny: nan\nz: inf\nn: 12.5\nl: [1, nope]\n", &err));
  double v = 7;
  EXPECT_FALSE(f.getDouble("x", &v, &err));
  EXPECT_FALSE(f.getDouble("y", &v, &err));
  EXPECT_FALSE(f.getDouble("z", &v, &err));
  EXPECT_FALSE(f.getDouble("missing", &v, &err));
  long i = 0;
  EXPECT_FALSE(f.getInt("n", &i, &err));
  std::vector<double> l;
  EXPECT_FALSE(f.getDoubleList("l", &l, &err));
  EXPECT_DOUBLE_EQ(v, 7);  // untouched on failure
  double d = 3;
  EXPECT_TRUE(f.getDoubleOr("missing", &d, &err));
  EXPECT_DOUBLE_EQ(d, 3);
  EXPECT_FALSE(f.getDoubleOr("x", &d, &err));
}

TEST(KeyValueFile, SaveLoadRoundTripIsAtomic) {
  char tmpl[] = "/tmp/vegnav_kvXXXXXX";
  ASSERT_NE(mkdtemp(tmpl), nullptr);
  const std::string path = std::string(tmpl) + "/meta.yaml";
  KeyValueFile a;
  a.set("gamma", 0.1);
  a.set("sensor", std::string("lms291"));
  std::string err;
  ASSERT_TRUE(a.save(path, &err)) << err;
  KeyValueFile b;
  ASSERT_TRUE(b.load(path, &err)) << err;
  double g = 0;
  ASSERT_TRUE(b.getDouble("gamma", &g, &err));
  EXPECT_EQ(g, 0.1);  // %.17g round-trips exactly
  EXPECT_EQ(b.values(), a.values());
  // No temporary file is left behind.
  std::ifstream tmp(path + ".tmp." + std::to_string(::getpid()));
  EXPECT_FALSE(tmp.good());
  EXPECT_FALSE(b.load(std::string(tmpl) + "/absent.yaml", &err));
  std::remove(path.c_str());
  rmdir(tmpl);
}

TEST(KeyValueFile, NestedMappingsReadAsSlashNames) {
  KeyValueFile f;
  std::string err;
  ASSERT_TRUE(f.parse("mode: fixed\n"
                      "normals:\n"
                      "  min_gate: 0.2   # comment\n"
                      "  deeper:\n"
                      "    x: 1\n"
                      "  half_window_beams: 3\n"
                      "empty:\n"
                      "after: 5\n",
                      &err))
      << err;
  EXPECT_EQ(f.values().at("mode"), "fixed");
  EXPECT_EQ(f.values().at("normals/min_gate"), "0.2");
  EXPECT_EQ(f.values().at("normals/deeper/x"), "1");
  EXPECT_EQ(f.values().at("normals/half_window_beams"), "3");
  EXPECT_EQ(f.values().at("empty"), "");
  EXPECT_EQ(f.values().at("after"), "5");
  EXPECT_FALSE(f.has("normals"));
  EXPECT_FALSE(f.parse("a:\n  b: 1\n  b: 2\n", &err));
  EXPECT_NE(err.find("duplicate key 'a/b'"), std::string::npos) << err;
}
