#include "vegetation_nav/ros/planning_conversions.hpp"

#include <tf2/exceptions.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>

#include "vegetation_nav/ros/tf_wait_queue.hpp"

namespace vegetation_nav {

using planning::CostGrid;
using planning::Pose2;

double yawOf(double x, double y, double z, double w) {
  const double n = x * x + y * y + z * z + w * w;
  if (!(n > 0)) return 0.0;
  // scale-invariant form: also right for a quaternion that is not quite unit length
  return std::atan2(2.0 * (w * z + x * y), w * w + x * x - y * y - z * z);
}

bool fromMsg(const nav_msgs::OccupancyGrid& msg, CostGrid* out, std::string* why,
             int full_cost_value, int lethal_value) {
  const auto& o = msg.info.origin;
  const auto& q = o.orientation;
  if (!std::isfinite(o.position.x) || !std::isfinite(o.position.y)) {
    if (why) *why = "grid origin is not finite";
    return false;
  }
  // The planner's grid is axis-aligned with its frame; a rotated origin would need resampling.
  const double yaw = yawOf(q.x, q.y, q.z, q.w);
  const double tilt = std::abs(q.x) + std::abs(q.y);
  if (!std::isfinite(yaw) || std::abs(yaw) > 1e-6 || tilt > 1e-6) {
    if (why) {
      char b[128];
      std::snprintf(b, sizeof(b), "grid origin is rotated (yaw %.6f rad); only axis-aligned grids",
                    yaw);
      *why = b;
    }
    return false;
  }
  const uint64_t cells = static_cast<uint64_t>(msg.info.width) * msg.info.height;
  if (msg.data.size() != cells) {
    if (why)
      *why = "grid data has " + std::to_string(msg.data.size()) + " values for " +
             std::to_string(msg.info.width) + " x " + std::to_string(msg.info.height) + " cells";
    return false;
  }
  if (msg.info.width > 32767 || msg.info.height > 32767) {
    if (why) *why = "grid is larger than 32767 cells per side";
    return false;
  }
  return CostGrid::fromOccupancy(o.position.x, o.position.y, msg.info.resolution,
                                 static_cast<int>(msg.info.width),
                                 static_cast<int>(msg.info.height), msg.data, out, why,
                                 full_cost_value, lethal_value);
}

std::shared_ptr<const planning::CostField> costFieldFromMsg(
    const nav_msgs::OccupancyGrid& msg, const planning::CostModelConfig& model,
    int full_cost_value, int lethal_value, std::string* why, double margin_m,
    const std::vector<std::pair<double, double>>& hold) {
  CostGrid grid;
  if (!fromMsg(msg, &grid, why, full_cost_value, lethal_value)) return nullptr;
  if (margin_m > 0) {
    double x0 = grid.origin_x, y0 = grid.origin_y, x1 = grid.maxX(), y1 = grid.maxY();
    for (const auto& p : hold) {
      x0 = std::min(x0, p.first), y0 = std::min(y0, p.second);
      x1 = std::max(x1, p.first), y1 = std::max(y1, p.second);
    }
    grid = grid.extendedTo(x0 - margin_m, y0 - margin_m, x1 + margin_m, y1 + margin_m);
  }
  try {
    return std::make_shared<const planning::CostField>(grid, model);
  } catch (const std::exception& e) {
    if (why) *why = e.what();
    return nullptr;
  }
}

void toMsg(const CostGrid& g, const std::string& frame_id, const ros::Time& stamp,
           nav_msgs::OccupancyGrid* msg, int full_cost_value, int lethal_value) {
  msg->header.frame_id = frame_id;
  msg->header.stamp = stamp;
  msg->info.map_load_time = stamp;
  msg->info.resolution = static_cast<float>(g.resolution);
  msg->info.width = static_cast<uint32_t>(std::max(0, g.width));
  msg->info.height = static_cast<uint32_t>(std::max(0, g.height));
  msg->info.origin = geometry_msgs::Pose();
  msg->info.origin.position.x = g.origin_x;
  msg->info.origin.position.y = g.origin_y;
  msg->info.origin.orientation.w = 1.0;
  msg->data.resize(g.cost.size());
  const int top = std::max(0, std::min(lethal_value - 1, 127));
  for (size_t i = 0; i < g.cost.size(); ++i) {
    const float c = g.cost[i];
    int v;
    if (CostGrid::isLethal(c))
      v = lethal_value;
    else if (CostGrid::isUnknown(c))
      v = -1;
    else
      v = std::min(top, static_cast<int>(std::lround(std::min(1.0f, c) * full_cost_value)));
    msg->data[i] = static_cast<int8_t>(std::max(-128, std::min(127, v)));
  }
}

void toMsg(const std::vector<Pose2>& path, const std::string& frame_id, const ros::Time& stamp,
           nav_msgs::Path* msg) {
  msg->header.frame_id = frame_id;
  msg->header.stamp = stamp;
  msg->poses.resize(path.size());
  for (size_t i = 0; i < path.size(); ++i) {
    geometry_msgs::PoseStamped& p = msg->poses[i];
    p.header = msg->header;
    p.pose.position.x = path[i].x;
    p.pose.position.y = path[i].y;
    p.pose.position.z = 0.0;
    p.pose.orientation.x = 0.0;
    p.pose.orientation.y = 0.0;
    p.pose.orientation.z = std::sin(0.5 * path[i].yaw);
    p.pose.orientation.w = std::cos(0.5 * path[i].yaw);
  }
}

bool fromMsg(const nav_msgs::Path& msg, std::vector<Pose2>* out, std::string* why) {
  std::vector<Pose2> p;
  p.reserve(msg.poses.size());
  for (size_t i = 0; i < msg.poses.size(); ++i) {
    const geometry_msgs::Pose& q = msg.poses[i].pose;
    const auto& o = q.orientation;
    if (!std::isfinite(q.position.x) || !std::isfinite(q.position.y) || !std::isfinite(o.x) ||
        !std::isfinite(o.y) || !std::isfinite(o.z) || !std::isfinite(o.w)) {
      if (why) *why = "path pose " + std::to_string(i) + " is not finite";
      return false;
    }
    p.push_back(toPose2(q));
  }
  *out = std::move(p);
  return true;
}

Pose2 toPose2(const geometry_msgs::Pose& pose) {
  const auto& o = pose.orientation;
  return Pose2{pose.position.x, pose.position.y, yawOf(o.x, o.y, o.z, o.w)};
}

Pose2 toPose2(const geometry_msgs::Transform& t) {
  const auto& o = t.rotation;
  return Pose2{t.translation.x, t.translation.y, yawOf(o.x, o.y, o.z, o.w)};
}

bool latestPose2(const tf2::BufferCore& tf, const std::string& target, const std::string& source,
                 const ros::Time& now, double max_age_s, Pose2* out, std::string* why) {
  const std::string t = tfFrameId(target), s = tfFrameId(source);
  std::string err;
  if (t.empty() || s.empty()) {
    if (why) *why = "empty frame id";
    return false;
  }
  if (!tf.canTransform(t, s, ros::Time(0), &err)) {
    if (why) *why = "no tf " + t + " <- " + s + ": " + err;
    return false;
  }
  geometry_msgs::TransformStamped ts;
  try {
    ts = tf.lookupTransform(t, s, ros::Time(0));
  } catch (const tf2::TransformException& e) {
    if (why) *why = std::string("no tf ") + t + " <- " + s + ": " + e.what();
    return false;
  }
  // A static chain has stamp 0: it never gets old.
  if (max_age_s > 0 && !ts.header.stamp.isZero() && (now - ts.header.stamp).toSec() > max_age_s) {
    if (why) {
      char b[192];
      std::snprintf(b, sizeof(b), "tf %s <- %s is %.2f s old (more than %.2f s)", t.c_str(),
                    s.c_str(), (now - ts.header.stamp).toSec(), max_age_s);
      *why = b;
    }
    return false;
  }
  *out = toPose2(ts.transform);
  return true;
}

bool poseInFrame(const tf2::BufferCore& tf, const std::string& target,
                 const geometry_msgs::PoseStamped& pose, Pose2* out, std::string* why) {
  Pose2 p = toPose2(pose.pose);
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.yaw)) {
    if (why) *why = "pose is not finite";
    return false;
  }
  const std::string frame = tfFrameId(pose.header.frame_id);
  if (!frame.empty() && frame != tfFrameId(target)) {
    Pose2 t;
    if (!latestPose2(tf, target, frame, ros::Time(), 0.0, &t, why)) return false;
    const double c = std::cos(t.yaw), s = std::sin(t.yaw);
    p = {t.x + c * p.x - s * p.y, t.y + s * p.x + c * p.y, std::remainder(p.yaw + t.yaw, 2 * M_PI)};
  }
  *out = p;
  return true;
}

}  // namespace vegetation_nav
