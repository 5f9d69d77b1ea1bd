#pragma once
/// @file TraversabilityGrid: the Hata-Wolf 2D traversability grid (CERMA 2009, Sec. III) filled
/// from 3D points in the fixed frame (sweeps of the SweepAssembler, or any cloud). Per cell:
///   method 1: the largest absolute height of the cell's points above/below the robot's plane;
///   method 2: the largest height difference between the cell and its 8 adjacent cells;
/// and the traversability index of each, 1 - value / phi on [0, phi] and 0 above phi (1 = free,
/// as the paper's "high values denote facility"). Points more than phi below the robot's plane
/// flag a negative obstacle. ROS-free.
///
/// The grid is a robot-centred window of size_cells x size_cells that scrolls with the robot
/// (a ring buffer: memory is fixed at construction, whatever the length of the drive). A cell
/// is final when it leaves the window's interior (all its neighbours are still known then):
/// the eviction callback sees it once, with both methods' values, before it is dropped.
#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "vegetation_nav/core/io/config_fields.hpp"
#include "vegetation_nav/core/sweep/sweep.hpp"

namespace vegetation_nav {

struct TraversabilityGridConfig {
  double resolution_m = 0.05;  ///< [m] cell edge (paper: 5 cm, from the Pioneer AT's size)
  int size_cells = 400;        ///< window edge in cells (400 x 5 cm = 20 m)
  double phi_m = 0.10;         ///< [m] threshold: index 0 above it (paper: phi = 0.10)
  /// [m] points higher than this above the robot's plane are ignored: overhangs the robot
  /// passes under (tree crowns), not ground. 0 = keep everything.
  double max_height_m = 1.5;
  /// [m] points farther than this (horizontally) from the robot are ignored; 0 = the window.
  /// 5 m: beyond, a tilted scanner's residual attitude error lifts far ground by several cm,
  /// and dark asphalt at grazing angles is no longer seen (docs/traversability.md).
  double max_range_m = 5.0;
  /// [m] the window scrolls (in whole cells) when the robot is farther than this from its
  /// centre, along x or y. Must leave the robot inside the window.
  double recenter_distance_m = 0.5;
  int min_points = 1;  ///< a cell with fewer points is unknown (and no neighbour)
  /// Organized sweeps only: per scan line, heights are taken relative to the ground that line
  /// crosses in the corridor ahead of the robot (a robust line fit dz = a + b * lateral over
  /// the points within corridor_half_width_m of the robot's path) instead of relative to the
  /// odometry plane alone. A tilted 2D scanner's line lies at one distance ahead, so an
  /// unmodelled pitch of the platform lifts the whole line (a) and a roll tilts it (b): at
  /// -10 deg, 0.3 deg of pitch is 1.5 cm at 3 m, as large as low grass. Lines with fewer than
  /// min_reference_points corridor points, or whose fit is implausible (an offset above
  /// max_reference_offset_m, a slope above max_reference_slope: a wall or box filling the
  /// corridor must stay an obstacle), keep the odometry plane.
  bool line_ground_reference = true;
  double corridor_half_width_m = 0.75;  ///< [m] either side of the robot's heading
  int min_reference_points = 10;
  double reference_inlier_m = 0.03;      ///< [m] corridor points this close to the fit are ground
  double max_reference_offset_m = 0.06;  ///< [m] |a| (1 deg of pitch at 3.4 m)
  double max_reference_slope = 0.05;     ///< |b| (about 3 deg of roll)
  /// [deg] Organized sweeps: a point whose segments to its adjacent beams' points lie within
  /// this angle of its own ray (all that are tested, at least one) is a mixed pixel (veil) and
  /// is left out. A beam whose footprint straddles a depth edge (a curb's rim, a box's side)
  /// returns a range in between, a point on the ray hanging in the air in front of the far
  /// surface: over the path it reads as an obstacle up to the edge's height, tens of cm from
  /// the edge. Ground seen within max_range_m of a -10 deg scan line makes angles above 35 deg.
  /// 0 = off.
  double veil_angle_deg = 10.0;
  /// [m] adjacent points closer than this are not tested (range noise, not an edge).
  double veil_min_gap_m = 0.05;
  bool validate(std::string* why) const;
  void visit(ConfigVisitor& v);  ///< names, ranges and docs (nodelet params, --set)
};

/// Counters since construction (reset() keeps them).
struct TraversabilityGridStats {
  uint64_t updates = 0;              ///< update() calls accepted
  uint64_t updates_bad_pose = 0;     ///< rejected: non-finite robot pose (nothing inserted)
  uint64_t points_received = 0;
  uint64_t points_inserted = 0;
  uint64_t points_invalid = 0;       ///< NaN / inf coordinates
  uint64_t points_too_high = 0;      ///< > max_height_m above the robot's plane
  uint64_t points_beyond_range = 0;  ///< > max_range_m from the robot
  uint64_t points_veiled = 0;        ///< mixed pixels at depth edges (veil_angle_deg)
  uint64_t points_outside = 0;       ///< outside the window
  uint64_t scrolls = 0;              ///< window moves
  uint64_t jumps = 0;                ///< moves by a whole window or more (pose jump): all cleared
  uint64_t cells_evicted = 0;        ///< observed cells handed to the eviction callback
  uint64_t lines_referenced = 0;     ///< scan lines re-referenced to their corridor ground
  uint64_t lines_unreferenced = 0;   ///< too few corridor points: odometry plane kept
  uint64_t lines_implausible = 0;    ///< fit beyond the offset / slope limits: odometry plane kept
};

/// One cell as the grid sees it. Heights in metres; *_dz relative to the robot's plane at the
/// time each point was inserted (positive up). With line_ground_reference, z_max / z_min are
/// corrected by the same per-line offset as the dz values.
struct TraversabilityCell {
  int64_t gx = 0, gy = 0;  ///< global cell index: floor(x / resolution), floor(y / resolution)
  double x = 0.0, y = 0.0;  ///< [m] cell centre, fixed frame
  uint32_t points = 0;
  float z_max = 0.f, z_min = 0.f;  ///< [m] fixed frame
  float max_dz = 0.f, min_dz = 0.f;  ///< [m] highest / lowest point above the robot's plane
  /// Method 1 [m]: max |dz| of the cell's points (the paper's "absolute height").
  float abs_height = 0.f;
  /// Method 2 [m]: max |z_max(cell) - z_max(neighbour)| over the observed 8 neighbours
  /// (the paper's "relative height"); NaN when no neighbour is observed.
  float rel_height = 0.f;
  int neighbours = 0;              ///< observed neighbours used by method 2
  bool negative_obstacle = false;  ///< min_dz < -phi: the ground drops below the robot's plane
  float index_abs = 0.f;           ///< method-1 index in [0, 1], 1 = free
  float index_rel = 0.f;           ///< method-2 index in [0, 1]; NaN with rel_height
  bool observed() const { return points > 0; }
};

/// Layers of the window for export (row-major, x fastest, row 0 at originY()).
enum class TraversabilityLayer : uint8_t {
  AbsHeight,         ///< method 1 value [m]
  RelHeight,         ///< method 2 value [m]
  IndexAbs,          ///< method 1 index [0, 1]
  IndexRel,          ///< method 2 index [0, 1]
  NegativeObstacle,  ///< 1 / 0
  Points,            ///< point count
};

/// The paper's index: 1 - value / phi for value in [0, phi], 0 above phi (NaN stays NaN).
float traversabilityIndex(float value, double phi);

class TraversabilityGrid {
 public:
  using CellCallback = std::function<void(const TraversabilityCell&)>;

  /// @throws std::invalid_argument if !config.validate().
  explicit TraversabilityGrid(const TraversabilityGridConfig& config);

  /// Inserts the valid points of `sweep` (fixed frame). `fixed_T_base` is the robot pose in
  /// the same frame: its origin and z axis define the robot's plane (base_link sits on the
  /// ground). The window follows the robot first. False (and nothing inserted) for a
  /// non-finite pose.
  bool update(const Sweep& sweep, const Eigen::Isometry3d& fixed_T_base);
  /// Same for any cloud (fixed frame).
  bool update(const std::vector<Eigen::Vector3f>& points, const Eigen::Isometry3d& fixed_T_base);

  /// Moves the window so the robot at (x, y) is near its centre (update() does this).
  void follow(double x, double y);
  /// Hands every observed interior cell to the eviction callback (end of a drive), then
  /// clears the grid. The window position is kept.
  void flush();
  /// Drops all cells and the window position (bag loop, time jump). Stats are kept.
  void reset();
  /// Run-time change of phi (dynamic_reconfigure): the cells are kept, since phi only maps
  /// their heights to indices. False + *why (phi unchanged) if the config would not validate.
  bool setPhi(double phi_m, std::string* why);

  /// Called once per observed cell when it leaves the window's interior (and by flush()).
  void setEvictionCallback(CellCallback cb) { on_evict_ = std::move(cb); }

  /// The cell containing fixed-frame (x, y); false if outside the window or unobserved.
  bool cellAt(double x, double y, TraversabilityCell* out) const;
  bool cell(int64_t gx, int64_t gy, TraversabilityCell* out) const;
  /// Every observed cell in the window.
  void forEachCell(const CellCallback& cb) const;
  /// One layer over the whole window: size_cells^2 values, NaN where unobserved.
  void exportLayer(TraversabilityLayer layer, std::vector<float>* out) const;

  /// Global cell index of a fixed-frame coordinate.
  int64_t globalIndex(double v) const;
  bool hasWindow() const { return have_window_; }
  double originX() const { return static_cast<double>(ox_) * config_.resolution_m; }  ///< [m]
  double originY() const { return static_cast<double>(oy_) * config_.resolution_m; }  ///< [m]
  int64_t originCellX() const { return ox_; }
  int64_t originCellY() const { return oy_; }
  int sizeCells() const { return config_.size_cells; }
  /// Bytes held by the cell storage (fixed at construction).
  std::size_t memoryBytes() const { return cells_.capacity() * sizeof(Cell); }
  std::size_t observedCells() const;

  const TraversabilityGridConfig& config() const { return config_; }
  const TraversabilityGridStats& stats() const { return stats_; }

 private:
  struct Cell {
    uint32_t n = 0;
    float z_max = 0.f, z_min = 0.f, max_dz = 0.f, min_dz = 0.f;
  };
  bool begin(const Eigen::Isometry3d& fixed_T_base);
  /// `offset` [m] is subtracted from the point's height (line ground reference).
  void insert(float x, float y, float z, double offset = 0.0);
  /// Fits the corridor ground of points[first, first + n): dz = a + b * lateral, without the
  /// points markVeiled() flagged for that line. False if there are too few corridor points.
  bool fitLineGround(const std::vector<SweepPoint>& points, std::size_t first, std::size_t n,
                     double* a, double* b);
  /// veiled_[k] = 1 for the mixed pixels of line `r` (all 0 when the filter is off).
  void markVeiled(const Sweep& sweep, uint32_t r);
  bool inWindow(int64_t gx, int64_t gy) const;
  bool inInterior(int64_t gx, int64_t gy) const;
  std::size_t slot(int64_t gx, int64_t gy) const;
  void describe(int64_t gx, int64_t gy, const Cell& c, TraversabilityCell* out) const;
  void scrollTo(int64_t nx, int64_t ny);

  TraversabilityGridConfig config_;
  TraversabilityGridStats stats_;
  std::vector<Cell> cells_;
  CellCallback on_evict_;
  bool have_window_ = false;
  int64_t ox_ = 0, oy_ = 0;  ///< global index of the window's lower-left cell
  // The robot's plane of the current update: dz = normal . (p - origin).
  Eigen::Vector3d plane_origin_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d plane_normal_ = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d lateral_ = Eigen::Vector3d::UnitY();  ///< robot's left, in the plane
  Eigen::Vector3d forward_ = Eigen::Vector3d::UnitX();
  std::vector<double> fit_lat_, fit_dz_, fit_tmp_;
  std::vector<uint8_t> veiled_;
};

}  // namespace vegetation_nav
