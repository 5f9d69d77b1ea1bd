#pragma once
/// @file VegetationMap <-> ROS messages: the 2D layers as nav_msgs/OccupancyGrid, the surface
/// patches as sensor_msgs/PointCloud2 (fields x y z depth p_vegetation FLOAT32, count UINT32)
/// and the drivable surfaces as rviz cubes coloured from blue (street) to green (vegetation).
#include <nav_msgs/OccupancyGrid.h>
#include <ros/time.h>
#include <sensor_msgs/PointCloud2.h>
#include <visualization_msgs/MarkerArray.h>

#include <string>
#include <vector>

#include "vegetation_nav/core/map/vegetation_map.hpp"

namespace vegetation_nav {

/// An int8 layer (vegetation 0..100 / -1, cost 0..100 / -1) as an OccupancyGrid (same cells,
/// origin = the grid's lower-left corner, identity orientation, z = 0).
void toOccupancyGrid(const Grid2D<int8_t>& grid, const std::string& frame_id,
                     const ros::Time& stamp, nav_msgs::OccupancyGrid* msg);

/// The elevation layer [m] as an OccupancyGrid: 0..100 spans [z_min, z_max] linearly (values
/// outside are clamped), NaN (unknown) is -1. z_max must exceed z_min.
void elevationToOccupancyGrid(const Grid2D<float>& grid, double z_min, double z_max,
                              const std::string& frame_id, const ros::Time& stamp,
                              nav_msgs::OccupancyGrid* msg);

/// Reads an OccupancyGrid back into an int8 layer (fill -1). False + *why if its data size
/// does not match width x height, the resolution is not positive or it is rotated.
bool fromOccupancyGrid(const nav_msgs::OccupancyGrid& msg, Grid2D<int8_t>* grid,
                       std::string* why = nullptr);

/// Surface patches as an unorganized cloud (height 1).
void surfacesToMsg(const std::vector<SurfacePatch>& patches, const std::string& frame_id,
                   const ros::Time& stamp, sensor_msgs::PointCloud2* msg);
/// Reads a cloud written by surfacesToMsg (kx/ky are not carried: 0). False + *why otherwise.
bool surfacesFromMsg(const sensor_msgs::PointCloud2& msg, std::vector<SurfacePatch>* patches,
                     std::string* why = nullptr);

/// One CUBE_LIST marker (namespace "vegetation", id 0) with a cube per drivable surface cell
/// that has evidence (vegetation layer >= 0) at its elevation, coloured blue (P(v) = 0) to
/// green (P(v) = 1), as the paper's Fig. 1 / 7; at most `max_cubes` (an even subsample beyond).
/// An empty map gives a DELETEALL marker so rviz clears what it showed.
void surfaceMarkers(const MapLayers& layers, const std::string& frame_id, const ros::Time& stamp,
                    std::size_t max_cubes, visualization_msgs::MarkerArray* msg);

}  // namespace vegetation_nav
