#include "vegetation_nav/ros/sweep_conversions.hpp"

#include <ros/time.h>
#include <sensor_msgs/PointField.h>

#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>

namespace vegetation_nav {

namespace {

using sensor_msgs::PointField;

constexpr const char* kNames[8] = {"x",     "y",         "z",    "remission",
                                   "range", "incidence", "beam", "scan"};
constexpr uint32_t kSweepPointStep = 32;

// The wire layout equals SweepPoint's, so the common case is one memcpy per cloud.
static_assert(sizeof(SweepPoint) == kSweepPointStep, "SweepPoint layout changed");
static_assert(offsetof(SweepPoint, x) == 0 && offsetof(SweepPoint, y) == 4 &&
                  offsetof(SweepPoint, z) == 8 && offsetof(SweepPoint, remission) == 12 &&
                  offsetof(SweepPoint, range) == 16 && offsetof(SweepPoint, incidence) == 20 &&
                  offsetof(SweepPoint, beam) == 24 && offsetof(SweepPoint, scan) == 28,
              "SweepPoint layout changed");

bool fail(std::string* why, const std::string& msg) {
  if (why) *why = msg;
  return false;
}

PointField field(const std::string& name, uint32_t offset, uint8_t type) {
  PointField f;
  f.name = name;
  f.offset = offset;
  f.datatype = type;
  f.count = 1;
  return f;
}

bool hostIsLittleEndian() {
  const uint16_t one = 1;
  uint8_t b;
  std::memcpy(&b, &one, 1);
  return b == 1;
}

// Checks the cloud's geometry; a message from the wire may be anything.
bool checkCloud(const sensor_msgs::PointCloud2& msg, std::string* why) {
  if (msg.is_bigendian != !hostIsLittleEndian()) return fail(why, "cloud endianness differs");
  const uint64_t points = static_cast<uint64_t>(msg.width) * msg.height;
  if (points > 0 && msg.point_step == 0) return fail(why, "point_step is 0");
  if (static_cast<uint64_t>(msg.row_step) < static_cast<uint64_t>(msg.width) * msg.point_step)
    return fail(why, "row_step < width * point_step");
  if (msg.data.size() < static_cast<uint64_t>(msg.row_step) * msg.height)
    return fail(why, "data shorter than row_step * height");
  return true;
}

const PointField* findField(const sensor_msgs::PointCloud2& msg, const std::string& name) {
  for (const auto& f : msg.fields)
    if (f.name == name) return &f;
  return nullptr;
}

bool fieldUsable(const sensor_msgs::PointCloud2& msg, const PointField* f, std::string* why,
                 const std::string& name, bool allow_uint32) {
  if (!f) return fail(why, "cloud has no field '" + name + "'");
  const bool type_ok =
      f->datatype == PointField::FLOAT32 || (allow_uint32 && f->datatype == PointField::UINT32);
  if (!type_ok) return fail(why, "field '" + name + "' has an unsupported datatype");
  if (f->count != 1) return fail(why, "field '" + name + "' must have count 1");
  if (static_cast<uint64_t>(f->offset) + 4 > msg.point_step)
    return fail(why, "field '" + name + "' lies outside point_step");
  return true;
}

bool checkExtra(const std::vector<ExtraFloatField>& extra, size_t points,
                const sensor_msgs::PointCloud2* existing, std::string* why) {
  for (size_t i = 0; i < extra.size(); ++i) {
    const ExtraFloatField& e = extra[i];
    if (e.name.empty()) return fail(why, "extra field without a name");
    if (!e.values || e.values->size() != points)
      return fail(why, "extra field '" + e.name + "' needs one value per point");
    for (const char* n : kNames)
      if (e.name == n) return fail(why, "extra field '" + e.name + "' clashes with a sweep field");
    if (existing && findField(*existing, e.name))
      return fail(why, "cloud already has a field '" + e.name + "'");
    for (size_t j = 0; j < i; ++j)
      if (extra[j].name == e.name) return fail(why, "extra field '" + e.name + "' given twice");
  }
  return true;
}

float readFloat(const uint8_t* p, uint8_t type) {
  if (type == PointField::UINT32) {
    uint32_t u;
    std::memcpy(&u, p, 4);
    return static_cast<float>(u);
  }
  float f;
  std::memcpy(&f, p, 4);
  return f;
}

uint32_t readIndex(const uint8_t* p, uint8_t type) {
  if (type == PointField::UINT32) {
    uint32_t u;
    std::memcpy(&u, p, 4);
    return u;
  }
  float f;
  std::memcpy(&f, p, 4);
  return (f >= 0.f && f < 4.0e9f) ? static_cast<uint32_t>(f) : 0u;
}

}  // namespace

bool toMsg(const Sweep& sweep, sensor_msgs::PointCloud2* msg,
           const std::vector<ExtraFloatField>& extra, std::string* why) {
  const size_t n = static_cast<size_t>(sweep.scans) * sweep.beams;
  if (sweep.points.size() != n) return fail(why, "sweep has points.size() != scans * beams");
  if (!checkExtra(extra, n, nullptr, why)) return false;
  const uint32_t step = kSweepPointStep + 4 * static_cast<uint32_t>(extra.size());
  msg->header.stamp.fromSec(std::max(0.0, sweep.stamp_end));
  msg->header.frame_id = sweep.frame_id;
  msg->height = sweep.scans;
  msg->width = sweep.beams;
  msg->fields.clear();
  msg->fields.reserve(8 + extra.size());
  for (int i = 0; i < 6; ++i) msg->fields.push_back(field(kNames[i], 4 * i, PointField::FLOAT32));
  msg->fields.push_back(field("beam", 24, PointField::UINT32));
  msg->fields.push_back(field("scan", 28, PointField::UINT32));
  for (size_t i = 0; i < extra.size(); ++i)
    msg->fields.push_back(field(extra[i].name, kSweepPointStep + 4 * i, PointField::FLOAT32));
  msg->is_bigendian = !hostIsLittleEndian();
  msg->point_step = step;
  msg->row_step = step * sweep.beams;
  msg->is_dense = false;
  msg->data.resize(static_cast<size_t>(step) * n);
  if (extra.empty()) {
    if (n > 0) std::memcpy(msg->data.data(), sweep.points.data(), n * kSweepPointStep);
    return true;
  }
  uint8_t* dst = msg->data.data();
  for (size_t i = 0; i < n; ++i, dst += step) {
    std::memcpy(dst, &sweep.points[i], kSweepPointStep);
    for (size_t k = 0; k < extra.size(); ++k)
      std::memcpy(dst + kSweepPointStep + 4 * k, &(*extra[k].values)[i], 4);
  }
  return true;
}

bool fromMsg(const sensor_msgs::PointCloud2& msg, Sweep* sweep, std::string* why) {
  if (!checkCloud(msg, why)) return false;
  const PointField* f[8];
  for (int i = 0; i < 8; ++i) {
    f[i] = findField(msg, kNames[i]);
    if (!fieldUsable(msg, f[i], why, kNames[i], i >= 6)) return false;
  }
  sweep->scans = msg.height;
  sweep->beams = msg.width;
  sweep->frame_id = msg.header.frame_id;
  sweep->stamp_end = msg.header.stamp.toSec();
  sweep->stamp_begin = sweep->stamp_end;
  sweep->points.resize(static_cast<size_t>(msg.height) * msg.width);
  for (uint32_t s = 0; s < msg.height; ++s) {
    const uint8_t* row = msg.data.data() + static_cast<size_t>(s) * msg.row_step;
    for (uint32_t b = 0; b < msg.width; ++b) {
      const uint8_t* p = row + static_cast<size_t>(b) * msg.point_step;
      SweepPoint& q = sweep->points[static_cast<size_t>(s) * msg.width + b];
      q.x = readFloat(p + f[0]->offset, f[0]->datatype);
      q.y = readFloat(p + f[1]->offset, f[1]->datatype);
      q.z = readFloat(p + f[2]->offset, f[2]->datatype);
      q.remission = readFloat(p + f[3]->offset, f[3]->datatype);
      q.range = readFloat(p + f[4]->offset, f[4]->datatype);
      q.incidence = readFloat(p + f[5]->offset, f[5]->datatype);
      q.beam = readIndex(p + f[6]->offset, f[6]->datatype);
      q.scan = readIndex(p + f[7]->offset, f[7]->datatype);
      // Downstream code tests validity on x alone.
      if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z))
        q.x = q.y = q.z = std::numeric_limits<float>::quiet_NaN();
    }
  }
  return true;
}

bool readFloatField(const sensor_msgs::PointCloud2& msg, const std::string& name,
                    std::vector<float>* values, std::string* why) {
  if (!checkCloud(msg, why)) return false;
  const PointField* f = findField(msg, name);
  if (!fieldUsable(msg, f, why, name, false)) return false;
  values->resize(static_cast<size_t>(msg.height) * msg.width);
  for (uint32_t s = 0; s < msg.height; ++s) {
    const uint8_t* row = msg.data.data() + static_cast<size_t>(s) * msg.row_step;
    for (uint32_t b = 0; b < msg.width; ++b)
      (*values)[static_cast<size_t>(s) * msg.width + b] =
          readFloat(row + static_cast<size_t>(b) * msg.point_step + f->offset, f->datatype);
  }
  return true;
}

bool appendFloatFields(const sensor_msgs::PointCloud2& msg,
                       const std::vector<ExtraFloatField>& extra, sensor_msgs::PointCloud2* out,
                       std::string* why) {
  if (!checkCloud(msg, why)) return false;
  const size_t n = static_cast<size_t>(msg.height) * msg.width;
  if (!checkExtra(extra, n, &msg, why)) return false;
  const uint32_t old_step = msg.point_step;
  const uint32_t step = old_step + 4 * static_cast<uint32_t>(extra.size());
  out->header = msg.header;
  out->height = msg.height;
  out->width = msg.width;
  out->fields = msg.fields;
  for (size_t k = 0; k < extra.size(); ++k)
    out->fields.push_back(field(extra[k].name, old_step + 4 * k, PointField::FLOAT32));
  out->is_bigendian = msg.is_bigendian;
  out->point_step = step;
  out->row_step = step * msg.width;
  out->is_dense = msg.is_dense;
  out->data.resize(static_cast<size_t>(step) * n);
  for (uint32_t s = 0; s < msg.height; ++s) {
    const uint8_t* src = msg.data.data() + static_cast<size_t>(s) * msg.row_step;
    uint8_t* dst = out->data.data() + static_cast<size_t>(s) * out->row_step;
    for (uint32_t b = 0; b < msg.width; ++b, src += old_step, dst += step) {
      std::memcpy(dst, src, old_step);
      const size_t i = static_cast<size_t>(s) * msg.width + b;
      for (size_t k = 0; k < extra.size(); ++k)
        std::memcpy(dst + old_step + 4 * k, &(*extra[k].values)[i], 4);
    }
  }
  return true;
}

}  // namespace vegetation_nav
