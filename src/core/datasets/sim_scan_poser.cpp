#include "vegetation_nav/core/datasets/sim_scan_poser.hpp"

#include <algorithm>

namespace vegetation_nav {
namespace {

double scanEnd(const sim::SimScan& s) {
  return s.scan.stamp +
         (s.scan.ranges.empty() ? 0.0 : (s.scan.ranges.size() - 1) * s.scan.time_increment);
}

}  // namespace

Eigen::Isometry3d interpolatePose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b,
                                  double f) {
  Eigen::Isometry3d r = Eigen::Isometry3d::Identity();
  r.translation() = (1 - f) * a.translation() + f * b.translation();
  r.linear() = Eigen::Quaterniond(a.linear()).slerp(f, Eigen::Quaterniond(b.linear())).toRotationMatrix();
  return r;
}

void SimScanPoser::onOdom(const sim::SimOdom& o) {
  odom_.push_back(o);
  while (odom_.size() > 2 && odom_[1].stamp < odom_.back().stamp - 2.0) odom_.pop_front();
  drain(false);
}

void SimScanPoser::onJoint(const sim::SimJoint& j) {
  joints_.push_back(j);
  while (joints_.size() > 2 && joints_[1].stamp < joints_.back().stamp - 2.0) joints_.pop_front();
  drain(false);
}

void SimScanPoser::onScan(const sim::SimScan& s) { pending_.push_back(s); }

bool SimScanPoser::odomAt(double t, Eigen::Isometry3d* out) const {
  if (odom_.empty() || t > odom_.back().stamp + 1e-9 || t < odom_.front().stamp - 0.1) return false;
  std::size_t k = 1;
  while (k < odom_.size() && odom_[k].stamp < t) ++k;
  if (k >= odom_.size()) {
    *out = odom_.back().odom_T_base;
    return true;
  }
  const sim::SimOdom& a = odom_[k - 1];
  const sim::SimOdom& b = odom_[k];
  const double span = b.stamp - a.stamp;
  const double w = span > 0 ? std::min(1.0, std::max(0.0, (t - a.stamp) / span)) : 1.0;
  *out = interpolatePose(a.odom_T_base, b.odom_T_base, w);
  return true;
}

double SimScanPoser::tiltAt(double t, double fallback) const {
  if (joints_.empty()) return fallback;
  std::size_t k = 1;
  while (k < joints_.size() && joints_[k].stamp < t) ++k;
  if (k >= joints_.size()) return joints_.back().tilt;
  const sim::SimJoint& a = joints_[k - 1];
  const sim::SimJoint& b = joints_[k];
  const double span = b.stamp - a.stamp;
  const double w = span > 0 ? std::min(1.0, std::max(0.0, (t - a.stamp) / span)) : 1.0;
  return (1 - w) * a.tilt + w * b.tilt;
}

void SimScanPoser::drain(bool all) {
  while (!pending_.empty()) {
    const sim::SimScan& s = pending_.front();
    const double t1 = scanEnd(s);
    // Wait until odometry and the tilt joint cover the last beam (as tf would: the laser's
    // pose at the end of the line needs both).
    if (!all && (odom_.empty() || t1 > odom_.back().stamp ||
                 (!joints_.empty() && t1 > joints_.back().stamp)))
      break;
    Eigen::Isometry3d ob, oe;
    if (odomAt(s.scan.stamp, &ob) && odomAt(t1, &oe)) {
      // The scan's own tilt is the joint's value at its stamp (what tf would give).
      const Eigen::Isometry3d laser_begin = base_T_tilt_ * sim::tiltToLaser(s.tilt);
      line_.scan = s.scan;
      line_.fixed_T_laser_begin = ob * laser_begin;
      line_.fixed_T_laser_end = oe * base_T_tilt_ * sim::tiltToLaser(tiltAt(t1, s.tilt));
      line_.have_end = true;
      line_.base_T_laser = laser_begin;
      line_.have_base = true;
      out_(line_, s);
    } else {
      ++unposed_;
    }
    pending_.pop_front();
  }
}

}  // namespace vegetation_nav
