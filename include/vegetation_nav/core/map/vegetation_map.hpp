#pragma once
/// @file VegetationMap: the map stage (Wurm et al. 2009, Sec. V-B). Classified sweeps go into
/// a VegetationOcTree (occupancy by OctoMap's sensor model, vegetation by the paper's eq. 12 in
/// log-odds form); per x/y column the occupied voxels form multi-level surface patches
/// (Triebel et al. 2006); the drivable patch of every column feeds three 2D layers on one
/// geometry (vegetation, elevation, cost), recomputed only where a sweep changed something.
/// Save/load: the tree with its vegetation data plus metadata in one atomically written file.
/// The nodelet and the offline tools (evaluate_map, bench_map) construct this same class.
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "vegetation_nav/core/io/config_fields.hpp"
#include "vegetation_nav/core/map/grid2d.hpp"
#include "vegetation_nav/core/map/vegetation_octree.hpp"
#include "vegetation_nav/core/sweep/sweep.hpp"

namespace vegetation_nav {

struct VegetationMapConfig {
  double resolution_m = 0.1;  ///< [m] voxel edge (the paper's cell size)
  std::string frame_id = "map";

  // --- vegetation (eq. 12)
  /// P(v): the prior of eq. 12. A point whose p equals it exactly carries no evidence (the
  /// classifier gives exactly its prior beyond max_range and outside its coverage).
  double prior = 0.5;
  /// Clamp of P(v | z_1:t) [probability]: keeps the map adaptive (a voxel that turned from
  /// grass to paving is relearnt after a few views instead of never).
  double vegetation_clamp_min = 0.001;
  double vegetation_clamp_max = 0.999;

  // --- occupancy (OctoMap's sensor model)
  double prob_hit = 0.7;
  double prob_miss = 0.4;
  double occupancy_clamp_min = 0.1192;
  double occupancy_clamp_max = 0.971;
  /// A voxel is occupied (part of a surface) above this occupancy probability.
  double occupied_threshold = 0.5;

  // --- insertion
  /// Free space along every beam from its scan line's laser origin (Sweep::rows). Costs one
  /// voxel traversal per 0.1 m of range (~20-100 per beam) and their updates: see bench_map.
  bool ray_casting = false;
  /// [m] points measured farther than this (SweepPoint::range, else distance to the origin)
  /// are not inserted as hits (with ray casting their beam still clears free space).
  double max_range_m = 30.0;
  /// [m] free space is cleared at most this far from the laser along a beam.
  double max_ray_length_m = 30.0;
  /// Organized sweeps: the two points on either side of a class change along a scan line
  /// (P(v) >= 0.5 next to < 0.5, points without evidence skipped) are inserted as hits without
  /// vegetation evidence. Their footprint or their place in the map straddles the border (a
  /// 10 cm cell beside a 15 cm curb strip gets lawn returns that 2 cm of localization error put
  /// across it; a footprint across a lawn edge returns a mixed echo), and an isolated flip has
  /// a change on both sides. Campus seed 3: map precision 0.99575 -> 0.99882 (docs/map.md).
  bool transition_guard = true;

  // --- surfaces and 2D layers
  /// [m] occupied runs in a column separated by at least this much unoccupied space are
  /// separate surface patches (a table over grass); smaller gaps merge.
  double surface_min_gap_m = 0.2;
  /// Track per column the mean z of the points in the lowest run's top and bottom voxel
  /// (ColumnHeight, 8 bytes per 2D cell) and use them for the step and obstacle tests instead
  /// of voxel centres (a 12 cm kerb then reads ~12 cm, not 0.2 m, and is drivable at
  /// max_step_m 0.15). Off: the voxel-centre map of before (kerbs fence streets in).
  bool sub_voxel_heights = true;
  /// [m] a patch whose vertical extent is at least this is an obstacle (wall, trunk, bush).
  /// The extent is measured from the point heights where the column tracks them
  /// (SurfacePatch::height), else counted in voxels.
  double obstacle_min_height_m = 0.25;
  /// [m] another surface less than this above the drivable one is an overhang: lethal.
  double robot_height_m = 1.0;
  /// [m] a larger height difference to any of the 8 neighbours is a lethal step (between the
  /// measured surface heights, SurfacePatch::topZ: sub-voxel, so a 12 cm kerb reads ~12 cm).
  double max_step_m = 0.15;
  /// Cost of a surface with P(v) = 1 (linear in P(v) from 0; lethal is 100).
  int vegetation_cost_max = 80;
  /// P(v) at or above this is lethal (a robot that must not drive on grass); > 1 = never.
  double vegetation_lethal_probability = 2.0;
  /// Cost of a drivable surface never classified (points beyond the classifier's 5 m, or
  /// outside its coverage). -1: unknown, as an unseen cell, so the planner's unknown_cost and
  /// unknown_vegetation_reach_m apply (its vegetation is as unknown as an unseen cell's, and
  /// the prior's 40 made such far street dearer than unseen ground); 0..99: that cost.
  int unclassified_cost = -1;

  bool validate(std::string* why) const;
  void visit(ConfigVisitor& v);  ///< names, ranges and docs (parameters, --set, docs tables)
};

/// Counters since construction (they feed the nodelet's diagnostics).
struct VegetationMapStats {
  uint64_t sweeps = 0;                 ///< inserted
  uint64_t sweeps_rejected = 0;        ///< p size != points, non-finite transform
  uint64_t sweeps_without_origins = 0; ///< ray casting on, but no per-line origins: hits only
  uint64_t points = 0;                 ///< all points of inserted sweeps
  uint64_t points_invalid = 0;         ///< NaN/inf xyz (no return) -> skipped
  uint64_t points_bad_probability = 0; ///< p NaN or outside [0, 1] -> skipped
  uint64_t points_beyond_range = 0;    ///< beyond max_range_m -> no hit
  uint64_t points_outside_map = 0;     ///< outside the octree's addressable cube
  uint64_t points_inserted = 0;        ///< hits
  uint64_t points_no_evidence = 0;     ///< hits with p == prior: occupancy only
  uint64_t points_at_transition = 0;   ///< hits next to a class change (transition_guard)
  uint64_t voxel_hit_updates = 0;      ///< one per hit voxel per sweep
  uint64_t voxel_free_updates = 0;     ///< one per cleared voxel per sweep
  uint64_t ray_voxels = 0;             ///< voxels traversed by ray casting (before dedup)
  uint64_t layer_updates = 0;
  uint64_t layer_cells = 0;            ///< columns recomputed
  uint64_t loads = 0, load_failures = 0, saves = 0, save_failures = 0;
};

/// A multi-level surface patch: one vertical run of occupied voxels in an x/y column.
/// Plain floats so the nodelet can publish a list of them as a PointCloud2 (x y z fields).
struct SurfacePatch {
  float x = 0.f, y = 0.f;  ///< [m] column centre
  float z = 0.f;           ///< [m] top of the patch: centre of its highest voxel
  float depth = 0.f;       ///< [m] vertical extent (voxels * resolution)
  /// [m] measured top surface: mean z of the points that fell into the top voxel (sub-voxel,
  /// see ColumnHeight); NaN if not measured (then z is the best estimate).
  float surface_z = std::numeric_limits<float>::quiet_NaN();
  /// [m] measured vertical extent: surface_z minus the mean z of the points in the bottom
  /// voxel (a voxel face stands in for an unmeasured end); NaN if neither end is measured.
  float height = std::numeric_limits<float>::quiet_NaN();
  float p_vegetation = 0.5f;  ///< P(v) of the patch (eq. 12 over all its voxels' evidence)
  uint32_t count = 0;      ///< observations with vegetation evidence (0 = never classified)
  uint16_t kx = 0, ky = 0; ///< column as octree keys (x, y)

  /// The surface height the layers use: measured if available, else the top voxel's centre.
  float topZ() const { return std::isfinite(surface_z) ? surface_z : z; }
  /// The extent the obstacle test uses: measured if available, else the voxel extent.
  float extent() const { return std::isfinite(height) ? height : depth; }
};

/// Sub-voxel heights of one x/y column (8 bytes per 2D cell, not per voxel): the mean z of
/// the points that fell into the top and into the bottom voxel of the column's lowest run, as
/// tracked while sweeps are inserted. Voxel centres quantize a 12 cm kerb to 0.1 or 0.2 m
/// (and a face column to a 0.3 m run); these means read it as ~12 cm. Means are offsets from
/// the voxel centre in steps of resolution / 254; counts saturate at 255 (the mean then
/// weighs history as 255 points). Not saved in map files: a loaded map falls back to voxel
/// centres until a column is observed again.
struct ColumnHeight {
  uint16_t top_key = 0, bottom_key = 0;  ///< z keys of the tracked voxels
  int8_t top_mean = 0, bottom_mean = 0;  ///< offsets from the voxel centre [resolution / 254]
  uint8_t top_n = 0, bottom_n = 0;       ///< points behind the means (0 = nothing tracked)
};

/// What a column of the 2D layers holds (Grid2D<uint8_t> MapLayers::state).
enum class ColumnState : uint8_t {
  Unknown = 0,   ///< no occupied voxel
  Surface = 1,   ///< drivable patch (cost from P(v) and steps)
  Obstacle = 2,  ///< the drivable patch is an obstacle (tall) or overhung within robot height
};

/// The 2D layers, all on one geometry (resolution = map resolution, origin on the voxel grid).
struct MapLayers {
  Grid2D<int8_t> vegetation;  ///< 0..100 = P(v) of the drivable surface, -1 unknown / no evidence
  Grid2D<float> elevation;    ///< [m] top of the drivable surface (SurfacePatch::topZ), NaN unknown
  Grid2D<int8_t> cost;        ///< 0..99 vegetation cost, 100 lethal, -1 unknown
  Grid2D<uint8_t> state;      ///< ColumnState
};

class VegetationMap {
 public:
  /// @throws std::invalid_argument if !config.validate().
  explicit VegetationMap(const VegetationMapConfig& config);
  ~VegetationMap();
  VegetationMap(const VegetationMap&) = delete;
  VegetationMap& operator=(const VegetationMap&) = delete;

  /// Inserts one classified sweep: `p_vegetation` per point (same size as sweep.points),
  /// `map_T_sweep` = pose of the sweep's frame in the map frame. Every voxel is updated once
  /// per sweep: hits with the summed eq.-12 evidence of their points, cleared voxels (ray
  /// casting) once. Marks the changed columns for updateLayers(). False (+ *err, counted,
  /// nothing inserted) only for a sweep that cannot be used at all.
  bool insertSweep(const Sweep& sweep, const std::vector<float>& p_vegetation,
                   const Eigen::Isometry3d& map_T_sweep, std::string* err = nullptr);

  /// Recomputes the 2D layers in the region changed since the last call: the 16 x 16-column
  /// tiles holding a voxel whose vegetation data changed or whose occupancy crossed
  /// occupied_threshold (vegetation, elevation, state), and the cost one column beyond them
  /// (the step test reads the neighbours). Grows the layers to cover them. Returns the number
  /// of columns recomputed.
  std::size_t updateLayers();
  /// Recomputes the layers of the whole map (after load()).
  std::size_t rebuildLayers();
  const MapLayers& layers() const { return layers_; }

  /// Surface patches of every column whose centre lies in [min, max] (x, y in m, map frame),
  /// appended to *out column by column (x fastest within a row of columns), bottom-up.
  void extractSurfaces(double min_x, double min_y, double max_x, double max_y,
                       std::vector<SurfacePatch>* out) const;
  /// Same, for the columns with octree keys in [kx0, kx1] x [ky0, ky1].
  void extractSurfacesKeys(int kx0, int ky0, int kx1, int ky1,
                           std::vector<SurfacePatch>* out) const;
  /// The drivable patch among one column's patches (bottom-up, as extractSurfaces gives
  /// them): the lowest one (the ground a wheeled robot stands on; patches above it are
  /// overhangs or structures). -1 if none. *state says whether it is an obstacle.
  int drivablePatch(const SurfacePatch* patches, std::size_t n, ColumnState* state) const;

  /// Saves tree + metadata atomically (writeFileAtomic: a failure keeps the previous file).
  bool save(const std::string& path, std::string* err);
  /// The file content save() writes (the nodelet serializes under its lock and writes it off
  /// the callback thread with writeFileAtomic). `creator` goes into the metadata.
  std::string serialize(const std::string& creator = "") const;
  /// Loads a file written by save(). A corrupt, truncated or foreign file (a plain OctoMap
  /// .bt/.ot, random bytes, another format version) is refused with *err naming the file and
  /// the problem, and the map in memory is kept. On success the map takes the file's
  /// resolution, prior and clamps (they define the stored data) and rebuilds the layers.
  bool load(const std::string& path, std::string* err);
  /// load() from bytes already read (`name` is used in messages).
  bool deserialize(const std::string& data, const std::string& name, std::string* err);

  /// Forgets everything mapped (counters are kept).
  void reset();
  /// Run-time change of the vegetation clamps (dynamic_reconfigure). The map is kept; a voxel
  /// beyond a new clamp is clamped at its next update. False + *why (clamps unchanged) if the
  /// config would not validate. The clamps go into the next saved file.
  bool setVegetationClamp(double clamp_min, double clamp_max, std::string* why);

  const VegetationOcTree& tree() const { return *tree_; }
  VegetationOcTree& tree() { return *tree_; }
  const VegetationMapConfig& config() const { return config_; }
  const VegetationMapStats& stats() const { return stats_; }
  /// P(v) of a voxel with `evidence` (node->vegetationEvidence()).
  double probability(float evidence) const;
  /// [log-odds] logit(prior).
  double priorLogOdds() const { return prior_log_odds_; }
  /// Bytes of the tree (OctoMap's memoryUsage) per leaf voxel.
  double bytesPerVoxel() const;
  /// Bytes of the per-column sub-voxel heights (ColumnHeight grid over the mapped region).
  std::size_t columnHeightBytes() const {
    return heights_.data().size() * sizeof(ColumnHeight);
  }

  /// Format version save() writes and load() accepts.
  static constexpr int kFormatVersion = 1;
  /// First line of a map file.
  static const char* const kMagic;

 private:
  struct Buffers;
  void applyConfigToTree();
  void markDirty(int kx, int ky);
  void recomputeColumns(int kx0, int ky0, int kx1, int ky1);
  void recomputeCost(int kx0, int ky0, int kx1, int ky1);
  void ensureLayers(int kx0, int ky0, int kx1, int ky1);
  void ensureHeights(int kx0, int ky0, int kx1, int ky1);
  void updateHeights();
  const ColumnHeight* columnHeight(int kx, int ky) const;

  VegetationMapConfig config_;
  VegetationMapStats stats_;
  std::unique_ptr<VegetationOcTree> tree_;
  std::unique_ptr<Buffers> buf_;
  double prior_log_odds_ = 0.0;
  float prior_f_ = 0.5f;
  float occupied_log_odds_ = 0.0f;
  static constexpr int kTileBits = 4;  ///< dirty tiles of 16 x 16 columns
  // z range (keys) of the voxels that ever changed state: bounds the column queries.
  bool have_z_ = false;
  int z_key_min_ = 0, z_key_max_ = -1;
  // Layers: cell (ix, iy) is key (layer_kx0_ + ix, layer_ky0_ + iy).
  MapLayers layers_;
  int layer_kx0_ = 0, layer_ky0_ = 0;
  // Sub-voxel heights: cell (ix, iy) is key (height_kx0_ + ix, height_ky0_ + iy).
  Grid2D<ColumnHeight> heights_;
  int height_kx0_ = 0, height_ky0_ = 0;
};

}  // namespace vegetation_nav
