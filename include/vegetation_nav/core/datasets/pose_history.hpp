#pragma once
/// @file Stamped samples of one transform (map -> odom from the localization, at its ~10 Hz),
/// looked up as tf would interpolate them, plus how fast the attitude turns between the two
/// samples around a stamp. A wheel climbing a kerb tilts the robot by ~15 degrees within one
/// localization period; a scan line posed by interpolation then has a wrong attitude, and its
/// far points land decimetres above or below the ground (phantom steps and walls). The rate
/// lets the mapper leave such lines out (evaluate_navigation --max-attitude-rate).
#include <Eigen/Geometry>
#include <cstdint>
#include <deque>

namespace vegetation_nav {

/// One lookup: the interpolated pose and the attitude rate of its bracketing samples.
struct PoseLookup {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  double attitude_rate_deg_s = 0.0;  ///< [deg/s] rotation angle between them / their time step
};

class PoseHistory {
 public:
  /// keep_s [s]: samples older than this behind the newest are dropped;
  /// max_extrapolation_s [s]: lookups up to this far past the newest sample get the newest pose
  /// (0 = none, as tf: a stamp past the newest sample waits for the next one).
  explicit PoseHistory(double keep_s = 10.0, double max_extrapolation_s = 0.0)
      : keep_s_(keep_s), max_extrapolation_s_(max_extrapolation_s) {}

  /// Appends a sample. A stamp before the newest (a bag loop) clears the history first, as tf
  /// does on a time jump, and counts it.
  void add(double stamp, const Eigen::Isometry3d& pose);
  /// False when empty or t lies beyond the newest sample + max_extrapolation_s (tf would still
  /// wait). Before the oldest sample: the oldest pose.
  bool lookup(double t, PoseLookup* out) const;
  bool empty() const { return samples_.empty(); }
  std::size_t size() const { return samples_.size(); }
  double newestStamp() const { return samples_.empty() ? 0.0 : samples_.back().stamp; }
  const Eigen::Isometry3d& newest() const { return samples_.back().pose; }
  uint64_t timeJumps() const { return time_jumps_; }

 private:
  struct Sample {
    double stamp;
    Eigen::Isometry3d pose;
  };
  std::deque<Sample> samples_;
  double keep_s_, max_extrapolation_s_;
  uint64_t time_jumps_ = 0;
};

}  // namespace vegetation_nav
