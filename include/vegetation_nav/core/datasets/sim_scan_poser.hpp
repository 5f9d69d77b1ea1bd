#pragma once
/// @file The simulator's stand-in for tf in memory: turns its event stream into the PosedScans
/// the scan front end takes, as the SweepAssembler nodelet would see them through tf — odom ->
/// base_link from the drifting wheel odometry (interpolated per beam), base_link -> tilt_link
/// from the platform, tilt_link -> laser from the tilt joint. Scans wait until odometry covers
/// their last beam. Used by every in-memory dataset and by bench_sweep / evaluate_normals.
#include <deque>
#include <functional>

#include "vegetation_nav/core/sim/sim_events.hpp"
#include "vegetation_nav/core/sweep/scan_front_end.hpp"

namespace vegetation_nav {

class SimScanPoser : public sim::SimSink {
 public:
  /// `out(line, sim_scan)`: a posed line in odom and the simulator's scan (with its truth).
  using Output = std::function<void(const PosedScan&, const sim::SimScan&)>;
  explicit SimScanPoser(Output out) : out_(std::move(out)) {}

  void onPlatform(const sim::SimPlatformInfo& p) override { base_T_tilt_ = p.base_T_tilt; }
  void onOdom(const sim::SimOdom& o) override;
  void onJoint(const sim::SimJoint& j) override;
  void onScan(const sim::SimScan& s) override;
  /// End of the stream: poses what is left with the last odometry.
  void finish() { drain(true); }

  const Eigen::Isometry3d& baseTtilt() const { return base_T_tilt_; }
  /// Odometry pose at t (interpolated); false outside the buffered samples.
  bool odomAt(double t, Eigen::Isometry3d* out) const;
  /// Tilt joint at t (interpolated); `fallback` without samples.
  double tiltAt(double t, double fallback) const;
  uint64_t scansUnposed() const { return unposed_; }

 private:
  void drain(bool all);
  Output out_;
  Eigen::Isometry3d base_T_tilt_ = Eigen::Isometry3d::Identity();
  std::deque<sim::SimOdom> odom_;
  std::deque<sim::SimJoint> joints_;
  std::deque<sim::SimScan> pending_;
  PosedScan line_;
  uint64_t unposed_ = 0;
};

/// Linear position, slerp rotation between a (f = 0) and b (f = 1).
Eigen::Isometry3d interpolatePose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double f);

}  // namespace vegetation_nav
