#pragma once
/// @file SweepAssembler: scan lines of a tilting (or fixed-tilt) 2D laser -> organized 3D
/// sweeps in a fixed frame, with incidence angles. ROS-free; the SweepAssembler nodelet and
/// the offline tools share it.
///
/// Usage: per scan line, pass the scan, the pose of the laser in the fixed frame at the
/// scan's stamp (the caller's tf lookup: this is the motion compensation) and the tilt
/// angle. addScan() returns true when that scan completed a sweep and fills *out.
#include <Eigen/Geometry>
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "vegetation_nav/core/sweep/laser_scan.hpp"
#include "vegetation_nav/core/sweep/normals.hpp"
#include "vegetation_nav/core/sweep/sweep.hpp"

namespace vegetation_nav {

/// Parameters of the assembler (nodelet private params carry the same names).
struct SweepAssemblerConfig {
  /// "nodding": a sweep ends when the tilt direction reverses (pan-tilt unit nodding
  /// +50 deg .. -30 deg). "fixed": a sweep every scans_per_sweep lines or every
  /// distance_per_sweep metres travelled by the laser, whichever comes first.
  std::string mode = "nodding";
  std::string fixed_frame = "odom";  ///< copied into Sweep::frame_id
  int scans_per_sweep = 75;          ///< fixed mode; 0 = off (needs distance_per_sweep)
  double distance_per_sweep = 0.0;   ///< [m] fixed mode; 0 = off
  /// [rad] nodding mode: the tilt must move this far back from its extreme before a
  /// reversal is accepted (tolerates encoder noise and a short dwell at the end stops).
  double tilt_hysteresis = 0.005;
  int min_scans_per_sweep = 3;     ///< shorter sweeps are discarded (counted)
  int max_scans_per_sweep = 2000;  ///< a sweep is emitted when this long (stalled unit)
  double min_range = 0.05;         ///< [m] drop returns below max(min_range, scan.range_min)
  /// [m] if > 0, drop returns beyond this instead of beyond scan.range_max.
  double max_range = 0.0;
  /// [s] a larger gap between consecutive scans ends the current sweep (emitted if long
  /// enough) and starts a new one; 0 = off.
  double max_scan_gap = 0.5;
  /// If false, scans without intensities are accepted with remission NaN (a scanner that
  /// reports none); with intensities of another size than ranges they are always rejected.
  bool require_intensities = true;
  bool compute_normals = true;  ///< false: incidence stays NaN (faster)
  NormalConfig normals;

  bool validate(std::string* why) const;
  void visit(ConfigVisitor& v);  ///< names, ranges and docs of the fields (params, --set)
};

/// Counters since construction (reset() keeps them; they feed the diagnostics).
struct SweepAssemblerStats {
  uint64_t scans_received = 0;
  uint64_t scans_accepted = 0;
  // Rejected scan lines (nothing of them enters a sweep).
  uint64_t scans_size_mismatch = 0;    ///< intensities.size() != ranges.size()
  uint64_t scans_empty = 0;            ///< no beams
  uint64_t scans_bad_increment = 0;    ///< angle_increment 0 / non-finite / bad angle_min
  uint64_t scans_bad_pose = 0;         ///< non-finite pose or tilt
  uint64_t scans_duplicate_stamp = 0;  ///< same stamp as the previous scan
  uint64_t time_backwards = 0;         ///< stamp older than the previous one: reset
  // Dropped beams of accepted lines (the point stays in the grid as NaN).
  uint64_t beams_invalid = 0;       ///< NaN / inf / <= 0
  uint64_t beams_out_of_range = 0;  ///< < min range or > max range
  uint64_t points_valid = 0;        ///< valid points in emitted sweeps
  // Sweeps.
  uint64_t sweeps_emitted = 0;
  uint64_t sweeps_discarded_short = 0;  ///< fewer than min_scans_per_sweep lines
  uint64_t sweeps_forced = 0;           ///< cut at max_scans_per_sweep
  uint64_t sweeps_cut_by_gap = 0;       ///< ended by a gap > max_scan_gap
  uint64_t beam_count_changes = 0;      ///< a line with another beam count ended a sweep
  uint64_t resets = 0;
  NormalStats normals;  ///< accumulated over all sweeps (scan_stride_used: last sweep)
};

class SweepAssembler {
 public:
  /// @throws std::invalid_argument if !config.validate().
  explicit SweepAssembler(const SweepAssemblerConfig& config);

  /// Adds one scan line. `fixed_T_laser` is the laser pose in the fixed frame at scan.stamp
  /// (beam 0), `tilt` [rad, positive up] the tilt joint at that stamp (only nodding mode
  /// uses it). Returns true and fills *out when this scan completed a sweep; the scan that
  /// triggers the end of a sweep starts (or belongs to) the next one.
  bool addScan(const LaserScan& scan, const Eigen::Isometry3d& fixed_T_laser, double tilt,
               Sweep* out);

  /// As above, with per-beam motion compensation: the pose of beam i is interpolated
  /// (linear position, slerp rotation) between `fixed_T_laser_begin` at scan.stamp and
  /// `fixed_T_laser_end` at scan.stamp + (n-1) * time_increment.
  bool addScan(const LaserScan& scan, const Eigen::Isometry3d& fixed_T_laser_begin,
               const Eigen::Isometry3d& fixed_T_laser_end, double tilt, Sweep* out);

  /// Emits whatever is buffered as a sweep (if >= min_scans_per_sweep lines), e.g. at the
  /// end of a bag. Returns true if *out was filled.
  bool flush(Sweep* out);

  /// Drops buffered lines and the time/tilt history (bag loop, tf reset). Stats are kept.
  void reset();

  const SweepAssemblerStats& stats() const { return stats_; }
  const SweepAssemblerConfig& config() const { return config_; }
  /// Number of scan lines buffered for the sweep in progress.
  size_t pendingScans() const { return rows_.size(); }

 private:
  struct Row {
    double stamp = 0.0;
    double tilt = 0.0;
    Eigen::Vector3f origin = Eigen::Vector3f::Zero();  ///< laser position, fixed frame
    Eigen::Vector3f axis = Eigen::Vector3f::UnitZ();   ///< scan-plane normal, fixed frame
    std::vector<SweepPoint> points;                    ///< one per beam
  };

  bool addScanImpl(const LaserScan& scan, const Eigen::Isometry3d& begin,
                   const Eigen::Isometry3d& end, bool interpolate, double tilt, Sweep* out);
  bool checkScan(const LaserScan& scan, const Eigen::Isometry3d& a, const Eigen::Isometry3d& b,
                 double tilt);
  void makeRow(const LaserScan& scan, const Eigen::Isometry3d& begin, const Eigen::Isometry3d& end,
               bool interpolate, double tilt, Row* row);
  /// Moves rows_[0, n) into *out (normals, incidence); false if too short (discarded).
  bool emit(size_t n, Sweep* out);
  /// Nodding-mode state update after rows_.back() was appended; returns the number of rows
  /// that form a finished sweep (0 = none yet).
  size_t noddingBoundary();
  void clearSegmentation();

  SweepAssemblerConfig config_;
  bool nodding_ = true;
  SweepAssemblerStats stats_;
  std::deque<Row> rows_;
  std::vector<Row> spare_rows_;  ///< recycled point buffers (no allocation per scan)
  bool have_last_stamp_ = false;
  double last_stamp_ = 0.0;
  // Nodding segmentation: direction (+1 up, -1 down, 0 unknown) and the running extreme.
  int direction_ = 0;
  double extreme_tilt_ = 0.0;
  size_t extreme_index_ = 0;  ///< index in rows_ of the extreme line
  double distance_ = 0.0;     ///< [m] travelled in this sweep (fixed mode)
  // Beam direction table, rebuilt when the scan geometry changes.
  std::vector<double> cos_, sin_;
  double table_angle_min_ = 0.0, table_increment_ = 0.0;
  std::vector<Eigen::Vector3f> origins_scratch_;
  std::vector<Eigen::Vector3f> axes_scratch_;
  std::vector<Eigen::Vector3f> normals_scratch_;
};

}  // namespace vegetation_nav
