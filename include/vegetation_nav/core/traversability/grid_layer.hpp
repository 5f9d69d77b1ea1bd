#pragma once
/// @file What the TraversabilityGrid nodelet publishes, ROS-free: int8 layers of the window in
/// the nav_msgs/OccupancyGrid convention (0..100, -1 unknown) and an RGB image coloured as the
/// paper's legend. ros/grid_conversions.hpp turns a GridLayer into an OccupancyGrid.
#include <cstdint>
#include <string>
#include <vector>

#include "vegetation_nav/core/traversability/terrain_mlp.hpp"
#include "vegetation_nav/core/traversability/traversability_grid.hpp"

namespace vegetation_nav {

/// A row-major (x fastest) grid of int8 values; row 0 starts at origin_y, column 0 at origin_x.
struct GridLayer {
  std::string frame_id;
  double stamp = 0.0;        ///< [s]
  double resolution = 0.05;  ///< [m] cell edge
  double origin_x = 0.0, origin_y = 0.0;  ///< [m] lower-left corner of cell (0, 0)
  uint32_t width = 0, height = 0;
  std::vector<int8_t> cells;  ///< width * height values
  /// Consistent sizes, finite positive resolution, finite origin.
  bool valid(std::string* why = nullptr) const;
};

/// Occupancy values of the class layer.
constexpr int8_t kLayerUnknown = -1;
constexpr int8_t kClassNavigable = 0;
constexpr int8_t kClassPartiallyNavigable = 50;
constexpr int8_t kClassNonNavigable = 100;

/// Traversability index as occupancy: round(100 * (1 - index)) (free ground 0, above phi 100),
/// -1 where unobserved (and, for method 2, where no neighbour is observed).
/// `method`: TraversabilityLayer::IndexAbs (method 1) or IndexRel (method 2).
void indexLayer(const TraversabilityGrid& grid, TraversabilityLayer method,
                const std::string& frame_id, double stamp, GridLayer* out);

/// The MLP's classes: navigable 0, partially navigable (grass) 50, non-navigable 100, -1 where
/// unobserved or where the 402040 rule says unknown. *counts (optional) gets the cells per
/// TerrainClass (index 3 = unknown among the observed).
void classLayer(const TraversabilityGrid& grid, const TerrainMlp& mlp, const std::string& frame_id,
                double stamp, GridLayer* out, uint64_t counts[kTerrainClasses + 1] = nullptr);

/// An 8-bit RGB image of the window, north (+y) up, one pixel per cell, in the paper's legend.
/// With `classes` (a classLayer): green navigable, blue partially navigable, red
/// non-navigable, black unknown class. Without: the method-1 index in tones from red (0) to
/// green (1), negative obstacles blue. Unobserved cells are grey.
void legendImage(const TraversabilityGrid& grid, const GridLayer* classes,
                 std::vector<uint8_t>* rgb, uint32_t* width, uint32_t* height);

}  // namespace vegetation_nav
