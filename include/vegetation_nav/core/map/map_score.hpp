#pragma once
/// @file Scoring a VegetationMap against the simulator's truth raster (paper Sec. VI-C,
/// vegetation = positive), one definition for evaluate_map and process_bag: every map column
/// hit by a point within the classifier's range whose drivable patch is a surface on the ground
/// (within 0.2 m of the truth height) and has evidence; its truth is the class of at least 3
/// of the 4 truth-raster cells (0.05 m) it covers; cells split 2:2 by a class border are right
/// either way, reported apart (map_tied_*) and counted as vegetation in map_strict_*.
#include <cstdint>
#include <functional>
#include <string>
#include <unordered_set>

#include "vegetation_nav/core/evaluation/confusion.hpp"
#include "vegetation_nav/core/map/vegetation_map.hpp"
#include "vegetation_nav/core/sim/world.hpp"

namespace vegetation_nav {

/// Map columns hit by a point within range (packed octree keys x | y << 16).
class SeenColumns {
 public:
  /// Marks the column of the point (x, y, z) [m, map frame]; points off the tree are ignored.
  void add(const VegetationMap& map, double x, double y, double z);
  const std::unordered_set<uint32_t>& set() const { return seen_; }
  std::size_t size() const { return seen_.size(); }

 private:
  std::unordered_set<uint32_t> seen_;
};

/// Truth of a map column from the 2 x 2 raster cells it covers.
struct ColumnTruth {
  int veg = 0, street = 0, other = 0;  ///< raster cells of each class (sum 4)
  Material majority = Material::None;  ///< the most frequent material
  bool pure() const { return veg == 4 || street == 4; }
};

/// The column of edge `resolution_m` centred at (cx, cy) [m].
ColumnTruth columnTruth(const sim::World& world, double cx, double cy, double resolution_m);

struct MapScoreOptions {
  bool exclude_curb = false;  ///< leave columns whose majority is curb out (the border)
};

struct MapScore {
  BinaryConfusion cells, pure_cells, strict_cells;
  MaterialConfusion cell_materials;
  uint64_t tied_cells = 0, tied_as_vegetation = 0, surface_seen = 0, surface_no_evidence = 0;
  uint64_t obstacles_with_evidence = 0, off_ground = 0, other_cells = 0;
  /// The map_* figures as `key: value` lines (map_cells, map_precision, map_recall, ...).
  std::string report() const;
};

/// Called for every seen column with its drivable patch and state, before it is scored.
using ColumnVisitor = std::function<void(const SurfacePatch& patch, ColumnState state)>;
/// Called for every scored (non-tied) column with its truth and the map's prediction.
using ScoredVisitor = std::function<void(const SurfacePatch& patch, const ColumnTruth& truth,
                                         bool truth_vegetation, bool predicted_vegetation)>;

MapScore scoreMap(const VegetationMap& map, const sim::World& world, const SeenColumns& seen,
                  const MapScoreOptions& options = MapScoreOptions(),
                  const ColumnVisitor& on_column = nullptr, const ScoredVisitor& on_scored = nullptr);

}  // namespace vegetation_nav
