#pragma once
/// @file The VegetationMap nodelet's outputs: latched grids vegetation / elevation / cost, the
/// surface patches near the last sweep and the cube markers. Messages are built from a
/// snapshot the caller took under its map lock, published as new messages, never touched again.
#include <ros/ros.h>
#include <tf2_ros/buffer.h>

#include <Eigen/Geometry>
#include <string>

#include <vector>

#include "vegetation_nav/core/map/vegetation_map.hpp"
#include "vegetation_nav/ros/nodelet_configs.hpp"

namespace vegetation_nav {

class MapPublishers {
 public:
  /// Advertises vegetation, elevation, cost (latched), surfaces and markers (latched) on nh.
  MapPublishers(ros::NodeHandle& nh, const VegetationMapNodeletConfig& config);

  bool wantsSurfaces() const { return surfaces_.getNumSubscribers() > 0; }
  /// True when markers have subscribers and markers_period_s has passed since the last ones.
  bool wantsMarkers(const ros::WallTime& now) const;

  /// Publishes the grids, the patches (if wanted) and, when `markers`, the cubes.
  void publish(const MapLayers& layers, const std::vector<SurfacePatch>& patches, bool markers,
               const ros::Time& stamp, const ros::WallTime& now);

 private:
  const VegetationMapNodeletConfig& config_;
  ros::Publisher vegetation_, elevation_, cost_, surfaces_, markers_;
  ros::WallTime last_markers_;
};

/// map <- frame at stamp from a tf buffer, without waiting (the tf wait queue has waited).
/// False + *why if tf does not know it.
bool lookupIsometry(const tf2_ros::Buffer& tf, const std::string& target, const std::string& source,
                    const ros::Time& stamp, Eigen::Isometry3d* out, std::string* why);

}  // namespace vegetation_nav
