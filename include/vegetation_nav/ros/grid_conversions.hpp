#pragma once
/// @file GridLayer (core/traversability/grid_layer.hpp) <-> nav_msgs/OccupancyGrid, and the
/// legend image -> sensor_msgs/Image (rgb8). The layer's layout is the message's: row-major,
/// x fastest, cell (0, 0) at info.origin, no rotation.
#include <nav_msgs/OccupancyGrid.h>
#include <sensor_msgs/Image.h>

#include <cstdint>
#include <string>
#include <vector>

#include "vegetation_nav/core/traversability/grid_layer.hpp"

namespace vegetation_nav {

/// Fills *msg (header from frame_id / stamp, map_load_time = stamp). False + *why if the layer
/// is inconsistent (GridLayer::valid).
bool toMsg(const GridLayer& layer, nav_msgs::OccupancyGrid* msg, std::string* why = nullptr);

/// Reads an OccupancyGrid; false + *why when data does not match width * height, the
/// resolution is not positive, or the origin is rotated (not supported) or not finite.
/// The resolution is the message's float32 value.
bool fromMsg(const nav_msgs::OccupancyGrid& msg, GridLayer* layer, std::string* why = nullptr);

/// An rgb8 image (row 0 = top), e.g. from legendImage(). False if rgb.size() != w * h * 3.
bool toImageMsg(const std::vector<uint8_t>& rgb, uint32_t width, uint32_t height,
                const std::string& frame_id, double stamp, sensor_msgs::Image* msg,
                std::string* why = nullptr);

}  // namespace vegetation_nav
