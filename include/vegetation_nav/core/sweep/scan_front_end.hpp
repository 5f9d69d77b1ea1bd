#pragma once
/// @file The scan front end every consumer of a tilting laser shares — the SweepAssembler
/// nodelet, process_bag, label_bag, bench_sweep and the simulator's in-memory datasets: scan
/// lines with the laser pose at their first (and last) beam and the tilt angle go in, sweeps
/// come out. The tilt comes from the pose (the laser's pitch in base_link, "tf") or from a
/// named joint of the pan-tilt unit ("joint", interpolated at the scan's stamp). Time going
/// backwards (a bag loop) resets the sweep in progress. ROS-free: where the poses come from
/// (tf, simulator odometry) is the caller's business (ros/tf_scan_front_end.hpp for tf).
#include <Eigen/Geometry>
#include <cstdint>
#include <deque>
#include <string>

#include "vegetation_nav/core/io/config_fields.hpp"
#include "vegetation_nav/core/sweep/sweep_assembler.hpp"

namespace vegetation_nav {

struct ScanFrontEndConfig {
  SweepAssemblerConfig assembler;        ///< segmentation, ranges, normals (top-level params)
  std::string base_frame = "base_link";  ///< tilt "tf": the laser's pitch in this frame
  /// "tf": tilt = elevation of the laser's x axis in base_frame (needs the full tf chain, e.g.
  /// robot_state_publisher from joint_states); "joint": the position of `tilt_joint` in
  /// sensor_msgs/JointState, interpolated at each scan's stamp.
  std::string tilt_source = "tf";
  std::string tilt_joint = "tilt_joint";  ///< joint name for tilt_source "joint"
  double joint_max_gap_s = 0.25;  ///< [s] joint samples must lie this close to a scan's stamp
  double tf_wait_s = 0.5;         ///< [s] of scan time a scan may wait for tf (then dropped)
  int tf_queue_size = 100;        ///< scans waiting for tf (beyond: oldest dropped, counted)
  double tf_cache_s = 30.0;       ///< [s] tf buffer length (nodelet)

  bool validate(std::string* why) const;
  void visit(ConfigVisitor& v);
  /// Nodding segmentation needs the tilt; fixed mode ignores it.
  bool needsTilt() const { return assembler.mode == "nodding"; }
};

/// A scan line with the laser poses the front end needs (from tf, or from the simulator).
struct PosedScan {
  LaserScan scan;
  Eigen::Isometry3d fixed_T_laser_begin = Eigen::Isometry3d::Identity();  ///< at scan.stamp
  Eigen::Isometry3d fixed_T_laser_end = Eigen::Isometry3d::Identity();    ///< at the last beam
  bool have_end = false;  ///< false: no per-beam motion compensation for this line
  /// For tilt_source "tf": the laser in base_link at scan.stamp.
  Eigen::Isometry3d base_T_laser = Eigen::Isometry3d::Identity();
  bool have_base = false;
};

struct ScanFrontEndStats {
  uint64_t scans = 0;            ///< lines given to addScan
  uint64_t scans_no_tilt = 0;    ///< nodding, tilt "joint", no joint sample near the stamp
  uint64_t time_jumps = 0;       ///< stamps went backwards: the sweep in progress was dropped
  uint64_t joint_samples = 0;    ///< tilt_joint samples received
  uint64_t joint_rejected = 0;   ///< non-finite or out of order joint samples
};

class ScanFrontEnd {
 public:
  /// @throws std::invalid_argument if !config.validate().
  explicit ScanFrontEnd(const ScanFrontEndConfig& config);

  /// One tilt_joint sample [s, rad] (tilt_source "joint"; ignored otherwise).
  void addJointTilt(double stamp, double position);

  /// One scan line with its poses. Returns true and fills *out when this line completed a
  /// sweep (the line that ends a sweep starts, or belongs to, the next one).
  bool addScan(const PosedScan& line, Sweep* out);

  /// End of input: emits the sweep in progress if long enough.
  bool flush(Sweep* out) { return assembler_.flush(out); }
  /// Drops the sweep in progress and the joint history (time jumped, tf reset).
  void reset();

  /// Tilt [rad, positive up] = elevation of the laser's x axis in base_link.
  static double tiltFromPose(const Eigen::Isometry3d& base_T_laser);

  const ScanFrontEndConfig& config() const { return config_; }
  const ScanFrontEndStats& stats() const { return stats_; }
  const SweepAssembler& assembler() const { return assembler_; }

 private:
  /// Tilt at `t` from the joint history; false when no sample is close enough.
  bool jointTiltAt(double t, double* tilt) const;

  ScanFrontEndConfig config_;
  SweepAssembler assembler_;
  ScanFrontEndStats stats_;
  std::deque<std::pair<double, double>> joints_;  ///< (stamp, position), oldest first
  bool have_last_stamp_ = false;
  double last_stamp_ = 0.0;
};

}  // namespace vegetation_nav
