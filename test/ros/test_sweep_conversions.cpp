// Sweep <-> PointCloud2: field layout contract, round trip, extra fields, malformed clouds.
#include <gtest/gtest.h>
#include <sensor_msgs/PointField.h>

#include <cmath>
#include <cstring>

#include "vegetation_nav/ros/sweep_conversions.hpp"

using namespace vegetation_nav;

namespace {

Sweep makeSweep(uint32_t scans, uint32_t beams) {
  Sweep s;
  s.scans = scans;
  s.beams = beams;
  s.frame_id = "odom";
  s.stamp_begin = 10.0;
  s.stamp_end = 12.5;
  s.points.resize(scans * beams);
  for (uint32_t i = 0; i < scans; ++i)
    for (uint32_t j = 0; j < beams; ++j) {
      SweepPoint& p = s.at(i, j);
      p.scan = i;
      p.beam = j;
      if ((i + j) % 5 == 0) continue;  // invalid point: NaN xyz
      p.x = 0.5f * i;
      p.y = -0.25f * j;
      p.z = 0.01f * (i + j);
      p.remission = 100.f + j;
      p.range = 1.f + i;
      p.incidence = 0.01f * j;
    }
  return s;
}

}  // namespace

TEST(SweepConversions, LayoutMatchesContract) {
  sensor_msgs::PointCloud2 msg;
  ASSERT_TRUE(toMsg(makeSweep(4, 7), &msg));
  EXPECT_EQ(msg.height, 4u);
  EXPECT_EQ(msg.width, 7u);
  EXPECT_FALSE(msg.is_dense);
  EXPECT_EQ(msg.header.frame_id, "odom");
  EXPECT_DOUBLE_EQ(msg.header.stamp.toSec(), 12.5);
  const char* names[] = {"x", "y", "z", "remission", "range", "incidence", "beam", "scan"};
  ASSERT_EQ(msg.fields.size(), 8u);
  for (int i = 0; i < 8; ++i) {
    EXPECT_EQ(msg.fields[i].name, names[i]);
    EXPECT_EQ(msg.fields[i].offset, 4u * i);
    EXPECT_EQ(msg.fields[i].count, 1u);
    EXPECT_EQ(msg.fields[i].datatype,
              i < 6 ? sensor_msgs::PointField::FLOAT32 : sensor_msgs::PointField::UINT32);
  }
  EXPECT_EQ(msg.point_step, 32u);
  EXPECT_EQ(msg.row_step, 32u * 7);
  EXPECT_EQ(msg.data.size(), 32u * 28);
  // Point (2, 4): x at offset 0 of point 2*7+4.
  float x;
  std::memcpy(&x, &msg.data[32 * (2 * 7 + 4)], 4);
  EXPECT_FLOAT_EQ(x, 1.0f);
}

TEST(SweepConversions, RoundTripKeepsEveryField) {
  const Sweep in = makeSweep(5, 9);
  sensor_msgs::PointCloud2 msg;
  ASSERT_TRUE(toMsg(in, &msg));
  Sweep out;
  std::string why;
  ASSERT_TRUE(fromMsg(msg, &out, &why)) << why;
  ASSERT_EQ(out.scans, in.scans);
  ASSERT_EQ(out.beams, in.beams);
  EXPECT_EQ(out.frame_id, in.frame_id);
  EXPECT_DOUBLE_EQ(out.stamp_end, in.stamp_end);
  for (size_t i = 0; i < in.points.size(); ++i) {
    const SweepPoint &a = in.points[i], &b = out.points[i];
    EXPECT_EQ(a.valid(), b.valid());
    EXPECT_EQ(a.beam, b.beam);
    EXPECT_EQ(a.scan, b.scan);
    if (!a.valid()) continue;
    EXPECT_FLOAT_EQ(a.x, b.x);
    EXPECT_FLOAT_EQ(a.y, b.y);
    EXPECT_FLOAT_EQ(a.z, b.z);
    EXPECT_FLOAT_EQ(a.remission, b.remission);
    EXPECT_FLOAT_EQ(a.range, b.range);
    EXPECT_FLOAT_EQ(a.incidence, b.incidence);
  }
}

TEST(SweepConversions, ExtraFieldsAppendAndReadBack) {
  const Sweep in = makeSweep(3, 4);
  std::vector<float> p(12), q(12);
  for (int i = 0; i < 12; ++i) p[i] = i / 12.f, q[i] = -i;
  sensor_msgs::PointCloud2 msg, appended;
  ASSERT_TRUE(toMsg(in, &msg, {{"p_vegetation", &p}}));
  EXPECT_EQ(msg.point_step, 36u);
  std::vector<float> got;
  ASSERT_TRUE(readFloatField(msg, "p_vegetation", &got));
  EXPECT_EQ(got, p);
  ASSERT_TRUE(appendFloatFields(msg, {{"label", &q}}, &appended));
  EXPECT_EQ(appended.point_step, 40u);
  ASSERT_TRUE(readFloatField(appended, "label", &got));
  EXPECT_EQ(got, q);
  ASSERT_TRUE(readFloatField(appended, "p_vegetation", &got));
  EXPECT_EQ(got, p);
  Sweep out;
  ASSERT_TRUE(fromMsg(appended, &out));  // extra fields are ignored by the sweep reader
  EXPECT_FLOAT_EQ(out.at(2, 3).remission, in.at(2, 3).remission);
  // Wrong sizes and clashing names are refused.
  std::vector<float> short_values(5);
  std::string why;
  EXPECT_FALSE(toMsg(in, &msg, {{"p_vegetation", &short_values}}, &why));
  EXPECT_FALSE(toMsg(in, &msg, {{"range", &p}}, &why));
  EXPECT_FALSE(appendFloatFields(appended, {{"label", &q}}, &msg, &why));
  EXPECT_NE(why.find("label"), std::string::npos);
}

TEST(SweepConversions, MalformedCloudsAreRefused) {
  sensor_msgs::PointCloud2 msg;
  ASSERT_TRUE(toMsg(makeSweep(2, 3), &msg));
  Sweep out;
  std::string why;
  sensor_msgs::PointCloud2 bad = msg;
  bad.data.resize(bad.data.size() - 1);
  EXPECT_FALSE(fromMsg(bad, &out, &why));
  bad = msg;
  bad.fields.erase(bad.fields.begin() + 5);  // no incidence
  EXPECT_FALSE(fromMsg(bad, &out, &why));
  EXPECT_NE(why.find("incidence"), std::string::npos);
  bad = msg;
  bad.fields[0].offset = 30;  // x would straddle the next point
  EXPECT_FALSE(fromMsg(bad, &out, &why));
  bad = msg;
  bad.fields[0].datatype = sensor_msgs::PointField::FLOAT64;
  EXPECT_FALSE(fromMsg(bad, &out, &why));
  bad = msg;
  bad.row_step = 10;
  EXPECT_FALSE(fromMsg(bad, &out, &why));
  std::vector<float> v;
  EXPECT_FALSE(readFloatField(msg, "p_vegetation", &v, &why));
  // Malformed sweep.
  Sweep broken = makeSweep(2, 3);
  broken.points.pop_back();
  EXPECT_FALSE(toMsg(broken, &msg, {}, &why));
}

// Labels cloud (VibrationLabeller `labels`): round trip and refusal of a malformed cloud.
#include "vegetation_nav/ros/label_conversions.hpp"

TEST(LabelConversions, RoundTripAndRefusals) {
  std::vector<vegetation_nav::TrainingSample> in(3);
  for (int k = 0; k < 3; ++k) {
    in[k].x = 1.f + k;
    in[k].y = -2.f * k;
    in[k].z = 0.1f;
    in[k].range = 3.5f;
    in[k].incidence = 0.25f * k;
    in[k].remission = 180.f + k;
    in[k].label = k % 2;
    in[k].probability = 0.9f;
  }
  sensor_msgs::PointCloud2 msg;
  vegetation_nav::toMsg(in, &msg);
  EXPECT_EQ(msg.width, 3u);
  std::vector<vegetation_nav::TrainingSample> out;
  std::string why;
  ASSERT_TRUE(vegetation_nav::fromMsg(msg, &out, &why)) << why;
  ASSERT_EQ(out.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(out[k].x, in[k].x);
    EXPECT_EQ(out[k].y, in[k].y);
    EXPECT_EQ(out[k].remission, in[k].remission);
    EXPECT_EQ(out[k].label, in[k].label);
    EXPECT_EQ(out[k].probability, in[k].probability);
  }
  sensor_msgs::PointCloud2 bad = msg;
  bad.fields.pop_back();
  EXPECT_FALSE(vegetation_nav::fromMsg(bad, &out, &why));
  EXPECT_NE(why.find("probability"), std::string::npos) << why;
  bad = msg;
  bad.data.resize(bad.data.size() - 1);
  EXPECT_FALSE(vegetation_nav::fromMsg(bad, &out, &why));
}
