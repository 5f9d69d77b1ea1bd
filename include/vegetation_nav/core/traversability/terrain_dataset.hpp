#pragma once
/// @file Ground truth for the traversability grid and the terrain MLP (evaluation and pattern
/// collection only; nothing here feeds the pipeline). A simulated drive's sweeps go through the
/// very TraversabilityGrid the nodelet runs (odom frame, wheel odometry as the robot's plane);
/// every cell it finalizes is paired with its true class, looked up in the simulator's world at
/// the cell's true position (the odom frame drifts: each cell is mapped with the true
/// map->odom of the moment it was first observed).
///
/// Truth classes, per sample point of a cell's footprint; the cell takes the most severe class
/// among its samples (TerrainTruthConfig::severest, the default), or their majority:
///   non-navigable: under a primitive whose bottom is below the robot's support + clearance
///     (boxes, walls, trunks, columns, bushes; tree crowns are above it), a curb, or a support
///     height more than phi above or below the robot's support (elevated sidewalks, ditches);
///   partially navigable: grass, dry grass, grass in tile joints (isVegetation) otherwise;
///   navigable: everything else at the robot's level (asphalt, tiles, paint, bare soil).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "vegetation_nav/core/datasets/remission_dataset.hpp"
#include "vegetation_nav/core/sim/world.hpp"
#include "vegetation_nav/core/traversability/terrain_mlp.hpp"
#include "vegetation_nav/core/traversability/traversability_grid.hpp"

namespace vegetation_nav {

class RemissionClassifier;

struct TerrainTruthConfig {
  double phi_m = 0.10;        ///< [m] support step to the robot's support that makes a cell non-navigable
  double clearance_m = 1.5;   ///< [m] primitives starting higher above the robot's support are overhangs
  /// Truth samples per cell edge (5 x 5 over the footprint: 1 cm apart, so the severest rule
  /// sees a curb reaching 5 mm into the cell; 3 x 3 missed the outer 8 mm).
  int samples_per_axis = 5;
  /// A cell's class is the most severe one any of its samples has: the grid's methods take
  /// the largest height in a cell, and a curb or a lawn anywhere in a cell is in the robot's
  /// way there (an obstacle anywhere in a cell blocks it, as in a costmap). false: the
  /// majority of the samples, ties to the more severe class. TerrainCellTruth has both.
  bool severest = true;
  bool validate(std::string* why) const;
};

/// The true class of one map point; *material = the primitive's or the ground's material.
TerrainClass truthClassAt(const sim::World& world, double x, double y, double robot_support_z,
                          const TerrainTruthConfig& config, Material* material = nullptr);

/// A cell's truth from samples over its footprint (centre cx, cy in the map frame, edge
/// `resolution`, rotated by `yaw` from the map axes).
struct TerrainCellTruth {
  TerrainClass cls = TerrainClass::Unknown;  ///< by the config's rule (severest or majority)
  /// The samples' majority, ties to the more severe class.
  TerrainClass majority = TerrainClass::Unknown;
  bool unanimous = false;  ///< every sample of the footprint agreed (then both rules agree)
  /// The centre of an adjacent cell has another class: the cell touches a class border, where
  /// a grid cell mixes both sides (obstacle faces spill into the next cell, range noise).
  bool border = true;
  bool interior() const { return unanimous && !border; }
  Material material = Material::None;  ///< the most frequent material among the samples
};
TerrainCellTruth cellTruth(const sim::World& world, double cx, double cy, double yaw,
                           double resolution, double robot_support_z,
                           const TerrainTruthConfig& config);

/// One finalized grid cell with its truth and (optionally) the remission classifier's view.
struct TerrainCellSample {
  TraversabilityCell cell;
  TerrainCellTruth truth;
  double map_x = 0.0, map_y = 0.0;  ///< [m] true map position of the cell centre
  float min_range = 0.f;            ///< [m] nearest laser range of a point in the cell
  uint32_t remission_points = 0;    ///< points the remission model classified (within its range)
  float p_vegetation = 0.f;         ///< their mean P(vegetation) (valid if remission_points > 0)
};

struct TerrainDriveConfig {
  SimSweepConfig sim;  ///< scenario (default hata), seed, duration, assembler
  TraversabilityGridConfig grid;
  TerrainTruthConfig truth;
  /// Optional: P(vegetation) per point, averaged per cell (not owned; may be null).
  const RemissionClassifier* remission = nullptr;
  /// Optional tap: every sweep with its per-point truth, after it entered the grid.
  std::function<void(const Sweep&, const std::vector<Material>&, const SimSweepInfo&)> on_sweep;
  TerrainDriveConfig() { sim.scenario = "hata"; }
  bool validate(std::string* why) const;
};

struct TerrainDriveInfo {
  SimSweepInfo sweeps;
  TraversabilityGridStats grid;
  uint64_t cells = 0;                 ///< cells handed to the callback
  uint64_t cells_without_truth = 0;   ///< finalized before any true pose was known (dropped)
  std::size_t max_side_records = 0;   ///< peak per-cell bookkeeping (bounded by the window)
  std::size_t grid_bytes = 0;
};

using TerrainCellCallback = std::function<void(const TerrainCellSample&)>;

/// Simulates config.sim, fills a TraversabilityGrid sweep by sweep (robot plane = the wheel
/// odometry pose at the sweep's end) and hands every finalized cell with its truth to `cb`.
bool simulateTerrainCells(const TerrainDriveConfig& config, const TerrainCellCallback& cb,
                          TerrainDriveInfo* info, std::string* err);

/// The training pattern of a cell with a method-2 value whose truth samples all agree
/// (TerrainCellTruth::unanimous): interior cells only (TerrainCellTruth::interior, like
/// hand-picked patterns), or with `include_borders` also the unanimous cells beside another
/// class (the street at a curb's foot, the curb's rim: a step's two sides). False otherwise.
bool patternOf(const TerrainCellSample& cell, TerrainPattern* out, bool include_borders = false);

/// The largest share of `cells` that any classifier of the MLP's two inputs could get right:
/// the inputs binned in asinh(h / scale_m) units (`bin_width` wide on both axes), every bin given
/// its most frequent label. Fitted on the very cells it scores, so an upper bound (up to splits
/// inside a bin), the more optimistic the finer the bins: a goal above it is out of reach for
/// any network of these inputs. Cells whose inputs are not finite count as wrong; 0 for no cells or
/// a bad parameter.
double twoInputAccuracyBound(const std::vector<TerrainPattern>& cells, double scale_m,
                             double bin_width);

/// Draws `count` patterns from `pool`, a third of each class (fewer if a class has fewer),
/// deterministic in `seed`, in random order; count % 3 extra patterns go to the first classes.
std::vector<TerrainPattern> drawBalancedPatterns(const std::vector<TerrainPattern>& pool,
                                                 std::size_t count, uint64_t seed);

}  // namespace vegetation_nav
