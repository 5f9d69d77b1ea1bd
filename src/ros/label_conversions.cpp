#include "vegetation_nav/ros/label_conversions.hpp"

#include <sensor_msgs/point_cloud2_iterator.h>

#include <cstring>

namespace vegetation_nav {
namespace {
const char* const kFields[] = {"x", "y", "z", "range", "incidence", "remission", "label",
                               "probability"};
}

void toMsg(const std::vector<TrainingSample>& samples, sensor_msgs::PointCloud2* msg) {
  sensor_msgs::PointCloud2Modifier mod(*msg);
  mod.setPointCloud2Fields(8, "x", 1, sensor_msgs::PointField::FLOAT32, "y", 1,
                           sensor_msgs::PointField::FLOAT32, "z", 1,
                           sensor_msgs::PointField::FLOAT32, "range", 1,
                           sensor_msgs::PointField::FLOAT32, "incidence", 1,
                           sensor_msgs::PointField::FLOAT32, "remission", 1,
                           sensor_msgs::PointField::FLOAT32, "label", 1,
                           sensor_msgs::PointField::FLOAT32, "probability", 1,
                           sensor_msgs::PointField::FLOAT32);
  mod.resize(samples.size());
  msg->height = 1;
  msg->width = static_cast<uint32_t>(samples.size());
  if (samples.empty()) return;
  sensor_msgs::PointCloud2Iterator<float> it(*msg, "x");
  for (const auto& s : samples) {
    it[0] = s.x;
    it[1] = s.y;
    it[2] = s.z;
    it[3] = s.range;
    it[4] = s.incidence;
    it[5] = s.remission;
    it[6] = static_cast<float>(s.label);
    it[7] = s.probability;
    ++it;
  }
}

bool fromMsg(const sensor_msgs::PointCloud2& msg, std::vector<TrainingSample>* samples,
             std::string* why) {
  int offset[8];
  for (int k = 0; k < 8; ++k) {
    offset[k] = -1;
    for (const auto& f : msg.fields)
      if (f.name == kFields[k] && f.datatype == sensor_msgs::PointField::FLOAT32 && f.count == 1)
        offset[k] = static_cast<int>(f.offset);
    if (offset[k] < 0 || offset[k] + 4 > static_cast<int>(msg.point_step)) {
      if (why) *why = std::string("labels cloud has no FLOAT32 field '") + kFields[k] + "'";
      return false;
    }
  }
  const std::size_t n = static_cast<std::size_t>(msg.width) * msg.height;
  if (msg.is_bigendian || msg.data.size() < n * msg.point_step) {
    if (why) *why = "labels cloud: data shorter than width * height * point_step or big-endian";
    return false;
  }
  std::vector<TrainingSample> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    const uint8_t* p = &msg.data[i * msg.point_step];
    float v[8];
    for (int k = 0; k < 8; ++k) std::memcpy(&v[k], p + offset[k], 4);
    TrainingSample& s = out[i];
    s.x = v[0];
    s.y = v[1];
    s.z = v[2];
    s.range = v[3];
    s.incidence = v[4];
    s.remission = v[5];
    if (v[6] != 0.f && v[6] != 1.f) {
      if (why) *why = "labels cloud: label " + std::to_string(v[6]) + " is not 0 or 1";
      return false;
    }
    s.label = static_cast<int>(v[6]);
    s.probability = v[7];
  }
  samples->swap(out);
  return true;
}

}  // namespace vegetation_nav
