#include "vegetation_nav/ros/grid_conversions.hpp"

#include <sensor_msgs/image_encodings.h>

#include <cmath>
#include <cstring>

namespace vegetation_nav {

bool toMsg(const GridLayer& layer, nav_msgs::OccupancyGrid* msg, std::string* why) {
  if (!layer.valid(why)) return false;
  msg->header.frame_id = layer.frame_id;
  msg->header.stamp.fromSec(std::max(0.0, layer.stamp));
  msg->info.map_load_time = msg->header.stamp;
  msg->info.resolution = static_cast<float>(layer.resolution);
  msg->info.width = layer.width;
  msg->info.height = layer.height;
  msg->info.origin.position.x = layer.origin_x;
  msg->info.origin.position.y = layer.origin_y;
  msg->info.origin.position.z = 0.0;
  msg->info.origin.orientation.x = msg->info.origin.orientation.y = 0.0;
  msg->info.origin.orientation.z = 0.0;
  msg->info.origin.orientation.w = 1.0;
  msg->data.assign(layer.cells.begin(), layer.cells.end());
  return true;
}

bool fromMsg(const nav_msgs::OccupancyGrid& msg, GridLayer* layer, std::string* why) {
  auto bad = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  const auto& q = msg.info.origin.orientation;
  const double norm = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  if (!(norm > 0.999 && norm < 1.001) || std::fabs(q.x) > 1e-6 || std::fabs(q.y) > 1e-6 ||
      std::fabs(q.z) > 1e-6)
    return bad("rotated occupancy grids are not supported (origin orientation must be identity)");
  GridLayer l;
  l.frame_id = msg.header.frame_id;
  l.stamp = msg.header.stamp.toSec();
  l.resolution = msg.info.resolution;
  l.origin_x = msg.info.origin.position.x;
  l.origin_y = msg.info.origin.position.y;
  l.width = msg.info.width;
  l.height = msg.info.height;
  if (msg.data.size() != static_cast<std::size_t>(l.width) * l.height)
    return bad("data has " + std::to_string(msg.data.size()) + " cells, width * height is " +
               std::to_string(static_cast<std::size_t>(l.width) * l.height));
  l.cells.assign(msg.data.begin(), msg.data.end());
  if (!l.valid(why)) return false;
  *layer = std::move(l);
  return true;
}

bool toImageMsg(const std::vector<uint8_t>& rgb, uint32_t width, uint32_t height,
                const std::string& frame_id, double stamp, sensor_msgs::Image* msg,
                std::string* why) {
  if (rgb.size() != static_cast<std::size_t>(width) * height * 3) {
    if (why) *why = "rgb buffer does not match width * height * 3";
    return false;
  }
  msg->header.frame_id = frame_id;
  msg->header.stamp.fromSec(std::max(0.0, stamp));
  msg->width = width;
  msg->height = height;
  msg->encoding = sensor_msgs::image_encodings::RGB8;
  msg->is_bigendian = 0;
  msg->step = width * 3;
  msg->data = rgb;
  return true;
}

}  // namespace vegetation_nav
