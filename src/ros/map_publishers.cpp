#include "vegetation_nav/ros/map_publishers.hpp"

#include <nav_msgs/OccupancyGrid.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_ros/buffer.h>
#include <visualization_msgs/MarkerArray.h>

#include <boost/make_shared.hpp>

#include "vegetation_nav/ros/conversions.hpp"
#include "vegetation_nav/ros/map_conversions.hpp"

namespace vegetation_nav {

MapPublishers::MapPublishers(ros::NodeHandle& nh, const VegetationMapNodeletConfig& config)
    : config_(config),
      vegetation_(nh.advertise<nav_msgs::OccupancyGrid>("vegetation", 1, true)),
      elevation_(nh.advertise<nav_msgs::OccupancyGrid>("elevation", 1, true)),
      cost_(nh.advertise<nav_msgs::OccupancyGrid>("cost", 1, true)),
      surfaces_(nh.advertise<sensor_msgs::PointCloud2>("surfaces", 1)),
      markers_(nh.advertise<visualization_msgs::MarkerArray>("markers", 1, true)) {}

bool MapPublishers::wantsMarkers(const ros::WallTime& now) const {
  return markers_.getNumSubscribers() > 0 && (now - last_markers_).toSec() >= config_.markers_period_s;
}

void MapPublishers::publish(const MapLayers& layers, const std::vector<SurfacePatch>& patches,
                            bool markers, const ros::Time& stamp, const ros::WallTime& now) {
  const std::string& frame = config_.map.frame_id;
  auto veg = boost::make_shared<nav_msgs::OccupancyGrid>();
  auto elev = boost::make_shared<nav_msgs::OccupancyGrid>();
  auto cost = boost::make_shared<nav_msgs::OccupancyGrid>();
  toOccupancyGrid(layers.vegetation, frame, stamp, veg.get());
  elevationToOccupancyGrid(layers.elevation, config_.elevation_min_m, config_.elevation_max_m, frame,
                           stamp, elev.get());
  toOccupancyGrid(layers.cost, frame, stamp, cost.get());
  vegetation_.publish(nav_msgs::OccupancyGridConstPtr(std::move(veg)));
  elevation_.publish(nav_msgs::OccupancyGridConstPtr(std::move(elev)));
  cost_.publish(nav_msgs::OccupancyGridConstPtr(std::move(cost)));
  if (wantsSurfaces()) {
    auto cloud = boost::make_shared<sensor_msgs::PointCloud2>();
    surfacesToMsg(patches, frame, stamp, cloud.get());
    surfaces_.publish(sensor_msgs::PointCloud2ConstPtr(std::move(cloud)));
  }
  if (markers) {
    auto m = boost::make_shared<visualization_msgs::MarkerArray>();
    surfaceMarkers(layers, frame, stamp, config_.max_markers, m.get());
    markers_.publish(visualization_msgs::MarkerArrayConstPtr(std::move(m)));
    last_markers_ = now;
  }
}

bool lookupIsometry(const tf2_ros::Buffer& tf, const std::string& target, const std::string& source,
                    const ros::Time& stamp, Eigen::Isometry3d* out, std::string* why) {
  try {
    *out = fromMsg(tf.lookupTransform(target, source, stamp).transform);
    return true;
  } catch (const std::exception& e) {
    if (why) *why = e.what();
    return false;
  }
}

}  // namespace vegetation_nav
