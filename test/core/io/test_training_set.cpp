#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "vegetation_nav/core/io/training_set.hpp"

using namespace vegetation_nav;

namespace {
std::string tmpPath(const std::string& name) {
  return "/tmp/vegnav_test_ts_" + name + "_" + std::to_string(::getpid()) + ".csv";
}
void writeText(const std::string& p, const std::string& s) { std::ofstream(p) << s; }
}  // namespace

TEST(TrainingSet, RoundTripIsExact) {
  std::vector<TrainingSample> in;
  for (int i = 0; i < 100; ++i) {
    TrainingSample s;
    s.range = 0.1f + i * 0.0471f;
    s.incidence = 0.001f * i * i;
    s.remission = 123.456f + i / 7.0f;
    s.label = i % 2;
    s.probability = 0.5f + 0.005f * i;
    s.x = -3.3f * i;
    s.y = 1e-7f * i;
    s.z = 0.3f;
    s.stamp = 1.6e9 + i * 0.013;
    in.push_back(s);
  }
  const std::string p = tmpPath("rt");
  std::string err;
  ASSERT_TRUE(writeTrainingSetCsv(p, in, &err)) << err;
  std::vector<TrainingSample> out;
  ASSERT_TRUE(readTrainingSetCsv(p, &out, &err)) << err;
  ASSERT_EQ(out.size(), in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    EXPECT_EQ(out[i].range, in[i].range);
    EXPECT_EQ(out[i].incidence, in[i].incidence);
    EXPECT_EQ(out[i].remission, in[i].remission);
    EXPECT_EQ(out[i].label, in[i].label);
    EXPECT_EQ(out[i].probability, in[i].probability);
    EXPECT_EQ(out[i].x, in[i].x);
    EXPECT_EQ(out[i].y, in[i].y);
    EXPECT_EQ(out[i].z, in[i].z);
    EXPECT_EQ(out[i].stamp, in[i].stamp);
  }
  std::remove(p.c_str());
}

TEST(TrainingSet, AnyColumnOrderAndOptionalColumns) {
  const std::string p = tmpPath("order");
  writeText(p,
            "# from another robot\nlabel, remission "
            ",extra,incidence,range\n1,200,x,0.5,3.0\n\n0,80,y,0.1,1.5\n");
  std::vector<TrainingSample> out;
  std::string err;
  ASSERT_TRUE(readTrainingSetCsv(p, &out, &err)) << err;
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].label, 1);
  EXPECT_FLOAT_EQ(out[0].remission, 200.0f);
  EXPECT_FLOAT_EQ(out[0].incidence, 0.5f);
  EXPECT_FLOAT_EQ(out[0].range, 3.0f);
  EXPECT_FLOAT_EQ(out[0].probability, 1.0f);
  EXPECT_EQ(out[1].label, 0);
  std::remove(p.c_str());
}

TEST(TrainingSet, RejectsMalformedFiles) {
  const std::string p = tmpPath("bad");
  std::string err;
  std::vector<TrainingSample> out;
  const char* bad[] = {
      "range,incidence,label\n1,2,1\n",                      // missing remission
      "range,incidence,remission,label\n1,2,3\n",            // short line
      "range,incidence,remission,label\n1,2,abc,1\n",        // not a number
      "range,incidence,remission,label\n1,2,nan,1\n",        // NaN
      "range,incidence,remission,label\n1,2,3,2\n",          // bad label
      "range,range,incidence,remission,label\n1,1,2,3,1\n",  // duplicate column
      "",                                                    // no header
  };
  for (const char* text : bad) {
    writeText(p, text);
    err.clear();
    EXPECT_FALSE(readTrainingSetCsv(p, &out, &err)) << text;
    EXPECT_FALSE(err.empty());
  }
  EXPECT_TRUE(out.empty());
  EXPECT_FALSE(readTrainingSetCsv("/nonexistent/x.csv", &out, &err));
  TrainingSample s;
  s.range = NAN;
  EXPECT_FALSE(writeTrainingSetCsv(p, {s}, &err));
  EXPECT_FALSE(writeTrainingSetCsv("/nonexistent/dir/x.csv", {}, &err));
  std::remove(p.c_str());
}

// The same points written with the columns in two orders (plus unknown and unnamed columns
// in the second) read back as identical samples.
TEST(TrainingSet, ReorderedFileGivesIdenticalSamples) {
  const std::string a = tmpPath("order_a"), b = tmpPath("order_b");
  writeText(a,
            "range,incidence,remission,label,probability,x,y,z,stamp\n"
            "1.5,0.25,812.5,1,0.875,1,2,3,100.5\n"
            "4.25,1.125,95,0,1,-1,-2,-3,101.25\n");
  writeText(b,
            ",stamp,z,robot,y,x,probability,label,remission,incidence,range\n"
            "0,100.5,3,husky,2,1,0.875,1,812.5,0.25,1.5\n"
            "1,101.25,-3,husky,-2,-1,1,0,95,1.125,4.25\n");
  std::vector<TrainingSample> sa, sb;
  std::string err;
  ASSERT_TRUE(readTrainingSetCsv(a, &sa, &err)) << err;
  ASSERT_TRUE(readTrainingSetCsv(b, &sb, &err)) << err;
  ASSERT_EQ(sa.size(), 2u);
  ASSERT_EQ(sb.size(), sa.size());
  for (std::size_t i = 0; i < sa.size(); ++i) {
    EXPECT_EQ(sa[i].range, sb[i].range);
    EXPECT_EQ(sa[i].incidence, sb[i].incidence);
    EXPECT_EQ(sa[i].remission, sb[i].remission);
    EXPECT_EQ(sa[i].label, sb[i].label);
    EXPECT_EQ(sa[i].probability, sb[i].probability);
    EXPECT_EQ(sa[i].x, sb[i].x);
    EXPECT_EQ(sa[i].y, sb[i].y);
    EXPECT_EQ(sa[i].z, sb[i].z);
    EXPECT_EQ(sa[i].stamp, sb[i].stamp);
  }
  EXPECT_FLOAT_EQ(sb[0].remission, 812.5f);
  EXPECT_FLOAT_EQ(sb[1].range, 4.25f);
  std::remove(a.c_str());
  std::remove(b.c_str());
}

TEST(TrainingSet, MissingColumnErrorNamesFileAndColumn) {
  const std::string p = tmpPath("missing");
  writeText(p, "# comment\nrange,label,remission,extra\n1,1,2,3\n");
  std::vector<TrainingSample> out;
  std::string err;
  EXPECT_FALSE(readTrainingSetCsv(p, &out, &err));
  EXPECT_NE(err.find(p + ":2:"), std::string::npos) << err;
  EXPECT_NE(err.find("'incidence'"), std::string::npos) << err;
  // A bad cell names file, line and column.
  writeText(p, "range,incidence,remission,label\n1,2,3,1\n1,2,x3,1\n");
  EXPECT_FALSE(readTrainingSetCsv(p, &out, &err));
  EXPECT_NE(err.find(p + ":3:"), std::string::npos) << err;
  EXPECT_NE(err.find("'remission'"), std::string::npos) << err;
  EXPECT_TRUE(out.empty());
  std::remove(p.c_str());
}

TEST(CsvByName, OptionalColumnsFallBackAndPresenceIsReported) {
  const std::string p = tmpPath("generic");
  writeText(p, "\xEF\xBB\xBF\"b\" , a,notes\n2,1,free text\n4,3,more text\n");
  std::vector<CsvColumn> cols = {{"a", true, 0.0}, {"b", true, 0.0}, {"c", false, -7.0}};
  std::vector<std::vector<double>> rows;
  std::vector<std::size_t> lines;
  std::vector<bool> present;
  std::string err;
  ASSERT_TRUE(readCsvByName(
      p, cols,
      [&](const double* v, std::size_t line, std::string*) {
        rows.push_back({v[0], v[1], v[2]});
        lines.push_back(line);
        return true;
      },
      &err, &present))
      << err;
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0], (std::vector<double>{1, 2, -7}));
  EXPECT_EQ(rows[1], (std::vector<double>{3, 4, -7}));
  EXPECT_EQ(lines, (std::vector<std::size_t>{2, 3}));
  EXPECT_EQ(present, (std::vector<bool>{true, true, false}));
  // The callback's refusal carries file and line.
  EXPECT_FALSE(readCsvByName(
      p, cols,
      [](const double* v, std::size_t, std::string* why) {
        *why = "too big";
        return v[0] < 2;
      },
      &err));
  EXPECT_NE(err.find(p + ":3: too big"), std::string::npos) << err;
  // A wanted column named twice is ambiguous.
  writeText(p, "a,b,a\n1,2,3\n");
  EXPECT_FALSE(readCsvByName(
      p, cols, [](const double*, std::size_t, std::string*) { return true; }, &err));
  EXPECT_NE(err.find("'a' appears twice"), std::string::npos) << err;
  std::remove(p.c_str());
}
