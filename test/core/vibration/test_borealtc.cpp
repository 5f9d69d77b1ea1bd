// The BorealTC reader on small generated recordings (temp dir): columns by name, pairing
// whatever the zero padding, unpaired files reported, wheel speeds never read from currents.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "vegetation_nav/core/vibration/borealtc.hpp"

using namespace vegetation_nav;

namespace {

class BorealTcFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/vegnav_borealtc_XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    root_ = tmpl;
  }
  void TearDown() override {
    for (const std::string& f : files_) std::remove(f.c_str());
    for (auto it = dirs_.rbegin(); it != dirs_.rend(); ++it) rmdir(it->c_str());
    rmdir(root_.c_str());
  }
  std::string dir(const std::string& terrain) {
    const std::string d = root_ + "/" + terrain;
    if (mkdir(d.c_str(), 0755) == 0) dirs_.push_back(d);
    return d;
  }
  std::string write(const std::string& terrain, const std::string& name, const std::string& text) {
    const std::string p = dir(terrain) + "/" + name;
    std::ofstream(p) << text;
    files_.push_back(p);
    return p;
  }

  /// 10 s of 100 Hz IMU (a_z vibrating at `hz`), columns in the order given by `order`
  /// (a permutation of time,wx,wy,wz,ax,ay,az, possibly with extra unknown names).
  static std::string imuCsv(const std::vector<std::string>& order, double hz) {
    std::ostringstream s;
    s.precision(17);
    for (std::size_t c = 0; c < order.size(); ++c) s << (c ? "," : "") << order[c];
    s << "\n";
    for (int k = 0; k < 1000; ++k) {
      const double t = 0.01 * k;
      for (std::size_t c = 0; c < order.size(); ++c) {
        const std::string& n = order[c];
        double v = 0.0;
        if (n == "time") v = t;
        else if (n == "wx") v = 0.01 * std::sin(3.0 * t);
        else if (n == "wy") v = 0.02 * std::cos(5.0 * t);
        else if (n == "wz") v = 0.1;
        else if (n == "ax") v = 0.3 * std::sin(2 * M_PI * 7.0 * t);
        else if (n == "ay") v = 0.2 * std::cos(2 * M_PI * 11.0 * t);
        else if (n == "az") v = 9.81 + std::sin(2 * M_PI * hz * t) + 0.1 * std::sin(37.0 * t);
        else v = 1234.5;  // an unknown column
        s << (c ? "," : "") << v;
      }
      s << "\n";
    }
    return s.str();
  }

  /// Wheel speeds at 6.5 Hz: velL = 0.7, velR = 0.9 m/s, motor currents 5 and 6 A.
  static std::string proCsv(const std::vector<std::string>& order) {
    std::ostringstream s;
    s.precision(17);
    for (std::size_t c = 0; c < order.size(); ++c) s << (c ? "," : "") << order[c];
    s << "\n";
    for (int k = 0; k < 66; ++k) {
      for (std::size_t c = 0; c < order.size(); ++c) {
        const std::string& n = order[c];
        const double v = n == "time" ? k / 6.5 : n == "velL" ? 0.7 : n == "velR" ? 0.9
                                                : n == "curL" ? 5.0 : 6.0;
        s << (c ? "," : "") << v;
      }
      s << "\n";
    }
    return s.str();
  }

  std::string root_;
  std::vector<std::string> files_, dirs_;
};

const std::vector<std::string> kImu = {"time", "wx", "wy", "wz", "ax", "ay", "az"};
const std::vector<std::string> kPro = {"time", "curL", "curR", "velL", "velR"};

VibrationFeatureConfig richConfig() {
  VibrationFeatureConfig c;
  c.hop = 64;
  c.detrend = true;
  c.scaling = "log";
  c.accel_x = c.accel_y = c.gyro_x = c.gyro_y = true;
  c.stats = true;
  c.imu_rate = 100;
  return c;
}

}  // namespace

TEST_F(BorealTcFiles, ReorderedColumnsGiveIdenticalFeatures) {
  const std::string imu_a = write("A", "imu_01.csv", imuCsv(kImu, 20.0));
  const std::string pro_a = write("A", "pro_01.csv", proCsv(kPro));
  // The other recording: wheel files as time,velL,velR,curL,curR; IMU columns shuffled, with
  // unknown columns (a temperature, an unnamed index) in between.
  const std::string imu_b =
      write("B", "imu_01.csv", imuCsv({"", "az", "time", "temp", "ay", "wz", "ax", "wy", "wx"}, 20.0));
  const std::string pro_b = write("B", "pro_01.csv", proCsv({"time", "velL", "velR", "curL", "curR"}));
  BorealRun a, b;
  std::string err;
  ASSERT_TRUE(loadBorealRun(imu_a, pro_a, 0.555, &a, &err)) << err;
  ASSERT_TRUE(loadBorealRun(imu_b, pro_b, 0.555, &b, &err)) << err;
  ASSERT_EQ(a.odom.size(), 66u);
  ASSERT_EQ(b.odom.size(), a.odom.size());
  for (std::size_t k = 0; k < a.odom.size(); ++k) {
    // Wheel speeds, not motor currents (5 and 6 A would give v = 5.5, w = 1.8).
    EXPECT_DOUBLE_EQ(b.odom[k].v, 0.8);
    EXPECT_DOUBLE_EQ(b.odom[k].w, 0.2 / 0.555);
    EXPECT_EQ(a.odom[k].v, b.odom[k].v);
    EXPECT_EQ(a.odom[k].w, b.odom[k].w);
  }
  ASSERT_EQ(b.imu.size(), a.imu.size());
  std::vector<std::vector<double>> fa, fb;
  borealFeatures(a, richConfig(), &fa);
  borealFeatures(b, richConfig(), &fb);
  ASSERT_GT(fa.size(), 5u);
  ASSERT_EQ(fa.size(), fb.size());
  for (std::size_t w = 0; w < fa.size(); ++w) EXPECT_EQ(fa[w], fb[w]) << "window " << w;
  // And a different vibration does change them (the comparison can fail).
  const std::string imu_c = write("C", "imu_01.csv", imuCsv(kImu, 31.0));
  BorealRun c;
  ASSERT_TRUE(loadBorealRun(imu_c, pro_a, 0.555, &c, &err)) << err;
  std::vector<std::vector<double>> fc;
  borealFeatures(c, richConfig(), &fc);
  ASSERT_EQ(fc.size(), fa.size());
  EXPECT_NE(fc[2], fa[2]);
}

TEST_F(BorealTcFiles, MissingColumnIsAnErrorNamingFileAndColumn) {
  const std::string imu = write("A", "imu_1.csv", imuCsv(kImu, 20.0));
  // Only currents and one wheel: the reader must not fall back to positions.
  const std::string pro = write("A", "pro_1.csv", proCsv({"time", "curL", "curR", "velL"}));
  BorealRun r;
  std::string err;
  EXPECT_FALSE(loadBorealRun(imu, pro, 0.555, &r, &err));
  EXPECT_NE(err.find(pro), std::string::npos) << err;
  EXPECT_NE(err.find("'velR'"), std::string::npos) << err;
  const std::string imu_no_az = write("A", "imu_2.csv", imuCsv({"time", "wx", "wy", "wz", "ax", "ay"}, 20.0));
  EXPECT_FALSE(loadBorealRun(imu_no_az, pro, 0.555, &r, &err));
  EXPECT_NE(err.find(imu_no_az), std::string::npos) << err;
  EXPECT_NE(err.find("'az'"), std::string::npos) << err;
  // A headerless file (the old reader took columns by position) is refused too.
  std::string headerless = imuCsv(kImu, 20.0);
  headerless.erase(0, headerless.find('\n') + 1);
  const std::string imu_raw = write("A", "imu_3.csv", headerless);
  EXPECT_FALSE(loadBorealRun(imu_raw, pro, 0.555, &r, &err));
  EXPECT_NE(err.find("missing required column 'time'"), std::string::npos) << err;
  // A bad number names file and line.
  std::string bad = proCsv(kPro);
  bad.replace(bad.find("\n", bad.find("\n") + 1) + 1, 1, "x");  // first cell of line 3
  const std::string pro_bad = write("A", "pro_4.csv", bad);
  EXPECT_FALSE(loadBorealRun(imu, pro_bad, 0.555, &r, &err));
  EXPECT_NE(err.find(pro_bad + ":3:"), std::string::npos) << err;
}

TEST_F(BorealTcFiles, PairsRunsWhateverTheirZeroPadding) {
  write("ASPHALT", "imu_1.csv", imuCsv(kImu, 20.0));
  write("ASPHALT", "pro_01.csv", proCsv(kPro));
  write("ASPHALT", "imu_02.csv", imuCsv(kImu, 21.0));
  write("ASPHALT", "pro_2.csv", proCsv(kPro));
  write("ASPHALT", "imu_10.csv", imuCsv(kImu, 22.0));
  write("ASPHALT", "pro_010.csv", proCsv(kPro));
  write("ASPHALT", "README.txt", "not a run\n");
  write("SNOW", "imu_3.csv", imuCsv(kImu, 30.0));
  write("SNOW", "pro_3.csv", proCsv({"time", "velL", "velR", "curL", "curR"}));
  std::vector<BorealRun> runs;
  std::vector<std::string> warnings;
  std::string err;
  ASSERT_TRUE(loadBorealTc(root_, {"ASPHALT", "SNOW"}, 0.555, &runs, &err, &warnings)) << err;
  EXPECT_TRUE(warnings.empty());
  ASSERT_EQ(runs.size(), 4u);
  EXPECT_EQ(runs[0].name(), "ASPHALT/01");
  EXPECT_EQ(runs[1].name(), "ASPHALT/02");
  EXPECT_EQ(runs[2].name(), "ASPHALT/10");
  EXPECT_EQ(runs[3].name(), "SNOW/03");
  EXPECT_EQ(runs[0].label, 0);
  EXPECT_EQ(runs[3].label, 1);
  EXPECT_DOUBLE_EQ(runs[3].odom[0].v, 0.8);
}

TEST_F(BorealTcFiles, RunWithoutPartnerIsReportedNeverSkippedInSilence) {
  write("ASPHALT", "imu_1.csv", imuCsv(kImu, 20.0));
  write("ASPHALT", "pro_1.csv", proCsv(kPro));
  write("ASPHALT", "imu_4.csv", imuCsv(kImu, 20.0));   // no pro_4
  write("ASPHALT", "pro_06.csv", proCsv(kPro));         // no imu_6
  std::vector<BorealRun> runs;
  std::vector<std::string> warnings;
  std::string err;
  // Without a list to report into, it is an error naming the file.
  EXPECT_FALSE(loadBorealTc(root_, {"ASPHALT"}, 0.555, &runs, &err));
  EXPECT_NE(err.find("ASPHALT/imu_4.csv"), std::string::npos) << err;
  write("ASPHALT", "imu_5.csv.bak", "junk\n");  // not a run file
  ASSERT_TRUE(loadBorealTc(root_, {"ASPHALT"}, 0.555, &runs, &err, &warnings)) << err;
  ASSERT_EQ(runs.size(), 1u);
  ASSERT_EQ(warnings.size(), 3u);
  std::string all;
  for (const auto& w : warnings) all += w + "\n";
  EXPECT_NE(all.find("imu_4.csv has no pro_4.csv partner"), std::string::npos) << all;
  EXPECT_NE(all.find("pro_06.csv has no imu_6.csv partner"), std::string::npos) << all;
  EXPECT_NE(all.find("imu_5.csv.bak"), std::string::npos) << all;
  // Only unpaired files: reported, and "no runs" is an error.
  write("ICE", "imu_1.csv", imuCsv(kImu, 20.0));
  warnings.clear();
  EXPECT_FALSE(loadBorealTc(root_, {"ICE"}, 0.555, &runs, &err, &warnings));
  EXPECT_NE(err.find("no runs"), std::string::npos) << err;
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_NE(warnings[0].find("ICE/imu_1.csv has no pro_1.csv partner"), std::string::npos)
      << warnings[0];
}

TEST_F(BorealTcFiles, TwoFilesForOneRunAreAnError) {
  write("ASPHALT", "imu_1.csv", imuCsv(kImu, 20.0));
  write("ASPHALT", "imu_01.csv", imuCsv(kImu, 20.0));
  write("ASPHALT", "pro_1.csv", proCsv(kPro));
  std::vector<BorealRun> runs;
  std::vector<std::string> warnings;
  std::string err;
  EXPECT_FALSE(loadBorealTc(root_, {"ASPHALT"}, 0.555, &runs, &err, &warnings));
  EXPECT_NE(err.find("imu_01.csv"), std::string::npos) << err;
  EXPECT_NE(err.find("imu_1.csv"), std::string::npos) << err;
}
