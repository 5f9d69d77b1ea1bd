#pragma once
// Shared by evaluate_normals and bench_sweep: turns the simulator's event stream into what the
// SweepAssembler nodelet would see through tf (odom -> base_link from the drifting odometry,
// base_link -> tilt_link static, tilt_link -> laser from the tilt joint), in memory.
#include <Eigen/Geometry>
#include <deque>
#include <functional>
#include <iterator>

#include "vegetation_nav/core/sim/sim_events.hpp"

namespace vegetation_nav {
namespace tools {

/// A scan line with the laser poses at its first and last beam (fixed frame = odom).
struct PosedScan {
  sim::SimScan scan;
  Eigen::Isometry3d odom_T_laser_begin = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d odom_T_laser_end = Eigen::Isometry3d::Identity();
  double tilt = 0.0;  ///< [rad] at scan.stamp (from the joint stream, as tf would give)
};

inline Eigen::Isometry3d interpolatePose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b,
                                         double f) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = a.translation() + f * (b.translation() - a.translation());
  t.linear() = Eigen::Quaterniond(a.linear())
                   .slerp(f, Eigen::Quaterniond(b.linear()))
                   .normalized()
                   .toRotationMatrix();
  return t;
}

/// Buffers scans until odometry and joint samples bracket them, then emits PosedScans in order.
class SimScanPoser : public sim::SimSink {
 public:
  explicit SimScanPoser(std::function<void(const PosedScan&)> out) : out_(std::move(out)) {}

  void onPlatform(const sim::SimPlatformInfo& p) override { base_T_tilt_ = p.base_T_tilt; }
  void onOdom(const sim::SimOdom& o) override {
    odom_.push_back(o);
    drain(false);
  }
  void onJoint(const sim::SimJoint& j) override {
    joints_.push_back(j);
    drain(false);
  }
  void onScan(const sim::SimScan& s) override {
    pending_.push_back(s);
    drain(false);
  }
  /// At the end of the stream: emit what is left, holding the last samples.
  void finish() { drain(true); }

  const Eigen::Isometry3d& baseTtilt() const { return base_T_tilt_; }

 private:
  static double endStamp(const sim::SimScan& s) {
    const size_t n = s.scan.ranges.size();
    return s.scan.stamp + (n > 1 ? s.scan.time_increment * static_cast<double>(n - 1) : 0.0);
  }

  Eigen::Isometry3d odomAt(double t) const {
    if (odom_.empty()) return Eigen::Isometry3d::Identity();
    if (t <= odom_.front().stamp) return odom_.front().odom_T_base;
    for (size_t i = 1; i < odom_.size(); ++i) {
      if (odom_[i].stamp >= t) {
        const double f = (t - odom_[i - 1].stamp) / (odom_[i].stamp - odom_[i - 1].stamp);
        return interpolatePose(odom_[i - 1].odom_T_base, odom_[i].odom_T_base, f);
      }
    }
    return odom_.back().odom_T_base;
  }

  double tiltAt(double t) const {
    if (joints_.empty()) return 0.0;
    if (t <= joints_.front().stamp) return joints_.front().tilt;
    for (size_t i = 1; i < joints_.size(); ++i) {
      if (joints_[i].stamp >= t) {
        const double f = (t - joints_[i - 1].stamp) / (joints_[i].stamp - joints_[i - 1].stamp);
        return joints_[i - 1].tilt + f * (joints_[i].tilt - joints_[i - 1].tilt);
      }
    }
    return joints_.back().tilt;
  }

  void drain(bool all) {
    while (!pending_.empty()) {
      const sim::SimScan& s = pending_.front();
      const double te = endStamp(s);
      const bool ready = !odom_.empty() && odom_.back().stamp >= te && !joints_.empty() &&
                         joints_.back().stamp >= te;
      if (!ready && !all) return;
      PosedScan p;
      p.scan = s;
      p.tilt = tiltAt(s.scan.stamp);
      p.odom_T_laser_begin = odomAt(s.scan.stamp) * base_T_tilt_ * sim::tiltToLaser(p.tilt);
      p.odom_T_laser_end = odomAt(te) * base_T_tilt_ * sim::tiltToLaser(tiltAt(te));
      out_(p);
      pending_.pop_front();
      // Keep only samples that can still bracket a pending scan.
      const double keep = pending_.empty() ? te : pending_.front().scan.stamp;
      while (odom_.size() > 2 && odom_[1].stamp < keep) odom_.pop_front();
      while (joints_.size() > 2 && joints_[1].stamp < keep) joints_.pop_front();
    }
  }

  std::function<void(const PosedScan&)> out_;
  Eigen::Isometry3d base_T_tilt_ = Eigen::Isometry3d::Identity();
  std::deque<sim::SimOdom> odom_;
  std::deque<sim::SimJoint> joints_;
  std::deque<sim::SimScan> pending_;
};

}  // namespace tools
}  // namespace vegetation_nav
