#include "vegetation_nav/ros/map_conversions.hpp"

#include <sensor_msgs/point_cloud2_iterator.h>

#include <algorithm>
#include <cmath>

namespace vegetation_nav {

namespace {

template <typename T>
void gridInfo(const Grid2D<T>& g, const std::string& frame_id, const ros::Time& stamp,
              nav_msgs::OccupancyGrid* msg) {
  msg->header.frame_id = frame_id;
  msg->header.stamp = stamp;
  msg->info.map_load_time = stamp;
  msg->info.resolution = static_cast<float>(g.resolution());
  msg->info.width = static_cast<uint32_t>(std::max(0, g.sizeX()));
  msg->info.height = static_cast<uint32_t>(std::max(0, g.sizeY()));
  msg->info.origin.position.x = g.originX();
  msg->info.origin.position.y = g.originY();
  msg->info.origin.position.z = 0.0;
  msg->info.origin.orientation.x = msg->info.origin.orientation.y = 0.0;
  msg->info.origin.orientation.z = 0.0;
  msg->info.origin.orientation.w = 1.0;
}

}  // namespace

void toOccupancyGrid(const Grid2D<int8_t>& grid, const std::string& frame_id,
                     const ros::Time& stamp, nav_msgs::OccupancyGrid* msg) {
  gridInfo(grid, frame_id, stamp, msg);
  msg->data.assign(grid.data().begin(), grid.data().end());
}

void elevationToOccupancyGrid(const Grid2D<float>& grid, double z_min, double z_max,
                              const std::string& frame_id, const ros::Time& stamp,
                              nav_msgs::OccupancyGrid* msg) {
  gridInfo(grid, frame_id, stamp, msg);
  const double scale = z_max > z_min ? 100.0 / (z_max - z_min) : 0.0;
  msg->data.resize(grid.data().size());
  for (std::size_t i = 0; i < grid.data().size(); ++i) {
    const float z = grid.data()[i];
    msg->data[i] = std::isfinite(z) ? static_cast<int8_t>(std::lround(
                                          std::min(100.0, std::max(0.0, (z - z_min) * scale))))
                                    : int8_t(-1);
  }
}

bool fromOccupancyGrid(const nav_msgs::OccupancyGrid& msg, Grid2D<int8_t>* grid, std::string* why) {
  const auto& i = msg.info;
  if (!(i.resolution > 0.0f)) {
    if (why) *why = "resolution must be > 0";
    return false;
  }
  if (msg.data.size() != static_cast<std::size_t>(i.width) * i.height) {
    if (why)
      *why = "data has " + std::to_string(msg.data.size()) + " cells, width x height = " +
             std::to_string(static_cast<std::size_t>(i.width) * i.height);
    return false;
  }
  const auto& q = i.origin.orientation;
  if (std::abs(q.x) > 1e-9 || std::abs(q.y) > 1e-9 || std::abs(q.z) > 1e-9) {
    if (why) *why = "rotated grids are not supported";
    return false;
  }
  *grid = Grid2D<int8_t>(i.origin.position.x, i.origin.position.y, i.resolution,
                         static_cast<int>(i.width), static_cast<int>(i.height), -1);
  std::copy(msg.data.begin(), msg.data.end(), grid->data().begin());
  return true;
}

void surfacesToMsg(const std::vector<SurfacePatch>& patches, const std::string& frame_id,
                   const ros::Time& stamp, sensor_msgs::PointCloud2* msg) {
  msg->header.frame_id = frame_id;
  msg->header.stamp = stamp;
  sensor_msgs::PointCloud2Modifier mod(*msg);
  mod.setPointCloud2Fields(6, "x", 1, sensor_msgs::PointField::FLOAT32, "y", 1,
                           sensor_msgs::PointField::FLOAT32, "z", 1,
                           sensor_msgs::PointField::FLOAT32, "depth", 1,
                           sensor_msgs::PointField::FLOAT32, "p_vegetation", 1,
                           sensor_msgs::PointField::FLOAT32, "count", 1,
                           sensor_msgs::PointField::UINT32);
  mod.resize(patches.size());
  msg->height = 1;
  msg->width = static_cast<uint32_t>(patches.size());
  msg->is_dense = true;
  sensor_msgs::PointCloud2Iterator<float> x(*msg, "x"), y(*msg, "y"), z(*msg, "z");
  sensor_msgs::PointCloud2Iterator<float> d(*msg, "depth"), p(*msg, "p_vegetation");
  sensor_msgs::PointCloud2Iterator<uint32_t> c(*msg, "count");
  for (const SurfacePatch& s : patches) {
    *x = s.x;
    *y = s.y;
    *z = s.z;
    *d = s.depth;
    *p = s.p_vegetation;
    *c = s.count;
    ++x, ++y, ++z, ++d, ++p, ++c;
  }
}

bool surfacesFromMsg(const sensor_msgs::PointCloud2& msg, std::vector<SurfacePatch>* patches,
                     std::string* why) {
  const char* names[6] = {"x", "y", "z", "depth", "p_vegetation", "count"};
  for (int k = 0; k < 6; ++k) {
    const auto it = std::find_if(msg.fields.begin(), msg.fields.end(),
                                 [&](const sensor_msgs::PointField& f) { return f.name == names[k]; });
    const uint8_t want = k == 5 ? sensor_msgs::PointField::UINT32 : sensor_msgs::PointField::FLOAT32;
    if (it == msg.fields.end() || it->datatype != want || it->count != 1) {
      if (why) *why = std::string("missing or mistyped field '") + names[k] + "'";
      return false;
    }
  }
  const std::size_t n = static_cast<std::size_t>(msg.width) * msg.height;
  if (msg.data.size() < n * msg.point_step) {
    if (why) *why = "data shorter than width x height x point_step";
    return false;
  }
  patches->assign(n, SurfacePatch());
  sensor_msgs::PointCloud2ConstIterator<float> x(msg, "x"), y(msg, "y"), z(msg, "z");
  sensor_msgs::PointCloud2ConstIterator<float> d(msg, "depth"), p(msg, "p_vegetation");
  sensor_msgs::PointCloud2ConstIterator<uint32_t> c(msg, "count");
  for (std::size_t i = 0; i < n; ++i, ++x, ++y, ++z, ++d, ++p, ++c) {
    SurfacePatch& s = (*patches)[i];
    s.x = *x;
    s.y = *y;
    s.z = *z;
    s.depth = *d;
    s.p_vegetation = *p;
    s.count = *c;
  }
  return true;
}

void surfaceMarkers(const MapLayers& layers, const std::string& frame_id, const ros::Time& stamp,
                    std::size_t max_cubes, visualization_msgs::MarkerArray* msg) {
  msg->markers.clear();
  const Grid2D<int8_t>& v = layers.vegetation;
  std::size_t n = 0;
  for (int8_t c : v.data()) n += c >= 0;
  visualization_msgs::Marker m;
  m.header.frame_id = frame_id;
  m.header.stamp = stamp;
  m.ns = "vegetation";
  m.id = 0;
  if (n == 0) {
    m.action = visualization_msgs::Marker::DELETEALL;
    msg->markers.push_back(m);
    return;
  }
  m.type = visualization_msgs::Marker::CUBE_LIST;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.orientation.w = 1.0;
  const double res = v.resolution();
  m.scale.x = m.scale.y = res;
  m.scale.z = res;
  m.color.a = 1.0;
  const std::size_t stride = max_cubes > 0 && n > max_cubes ? (n + max_cubes - 1) / max_cubes : 1;
  m.points.reserve(n / stride + 1);
  m.colors.reserve(n / stride + 1);
  std::size_t k = 0;
  for (int iy = 0; iy < v.sizeY(); ++iy)
    for (int ix = 0; ix < v.sizeX(); ++ix) {
      const int8_t c = v.at(ix, iy);
      if (c < 0 || (k++ % stride) != 0) continue;
      geometry_msgs::Point p;
      p.x = v.cellCenterX(ix);
      p.y = v.cellCenterY(iy);
      const float z = layers.elevation.at(ix, iy);
      p.z = std::isfinite(z) ? z : 0.0;
      m.points.push_back(p);
      std_msgs::ColorRGBA col;
      const float pv = c / 100.0f;  // blue (street) -> green (vegetation)
      col.r = 0.0f;
      col.g = 0.8f * pv;
      col.b = 1.0f - pv;
      col.a = 1.0f;
      m.colors.push_back(col);
    }
  msg->markers.push_back(m);
}

}  // namespace vegetation_nav
