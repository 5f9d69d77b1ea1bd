#include "vegetation_nav/core/sweep/scan_front_end.hpp"

#include <cmath>
#include <stdexcept>

namespace vegetation_nav {

void ScanFrontEndConfig::visit(ConfigVisitor& v) {
  assembler.visit(v);
  v.field("base_frame", &base_frame, {}, "tilt_source tf: the tilt is the pitch of the laser here");
  v.field("tilt_source", &tilt_source, {"tf", "joint"},
          "tf: laser pitch in base_frame; joint: tilt_joint from joint_states");
  v.field("tilt_joint", &tilt_joint, {}, "joint name for tilt_source joint");
  v.field("joint_max_gap_s", &joint_max_gap_s, 0.0, 10.0,
          "[s] joint samples must lie this close to a scan");
  v.field("tf_wait_s", &tf_wait_s, 0.0, 60.0,
          "[s] of scan time a scan may wait for tf before it is dropped");
  v.field("tf_queue_size", &tf_queue_size, 1, 100000,
          "scans held while waiting for tf (oldest dropped and counted beyond)");
  v.field("tf_cache_s", &tf_cache_s, 1.0, 3600.0, "[s] tf buffer length");
}

bool ScanFrontEndConfig::validate(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!assembler.validate(why)) return false;
  if (tilt_source != "tf" && tilt_source != "joint")
    return fail("tilt_source must be \"tf\" or \"joint\", got \"" + tilt_source + "\"");
  if (tilt_source == "tf" && base_frame.empty()) return fail("base_frame must not be empty");
  if (tilt_source == "joint" && tilt_joint.empty()) return fail("tilt_joint must not be empty");
  if (!(joint_max_gap_s >= 0.0 && joint_max_gap_s < 10.0))
    return fail("joint_max_gap_s must be in [0, 10) s");
  if (!(tf_wait_s >= 0.0 && tf_wait_s < 60.0)) return fail("tf_wait_s must be in [0, 60) s");
  if (tf_queue_size < 1) return fail("tf_queue_size must be >= 1");
  if (!(tf_cache_s >= 1.0 && tf_cache_s <= 3600.0))
    return fail("tf_cache_s must be in [1, 3600] s");
  return true;
}

namespace {
const ScanFrontEndConfig& checked(const ScanFrontEndConfig& c) {
  std::string why;
  if (!c.validate(&why)) throw std::invalid_argument("ScanFrontEndConfig: " + why);
  return c;
}
}  // namespace

ScanFrontEnd::ScanFrontEnd(const ScanFrontEndConfig& config)
    : config_(checked(config)), assembler_(config.assembler) {}

double ScanFrontEnd::tiltFromPose(const Eigen::Isometry3d& base_T_laser) {
  const Eigen::Vector3d x = base_T_laser.linear().col(0);
  return std::atan2(x.z(), std::hypot(x.x(), x.y()));
}

void ScanFrontEnd::addJointTilt(double stamp, double position) {
  if (config_.tilt_source != "joint") return;
  ++stats_.joint_samples;
  if (!std::isfinite(stamp) || !std::isfinite(position) ||
      (!joints_.empty() && stamp < joints_.back().first)) {
    ++stats_.joint_rejected;
    return;
  }
  joints_.emplace_back(stamp, position);
  // A few seconds of history: scans wait for tf at most tf_wait_s.
  while (joints_.size() > 2 && joints_.front().first < stamp - (config_.tf_wait_s + 2.0))
    joints_.pop_front();
}

bool ScanFrontEnd::jointTiltAt(double t, double* tilt) const {
  if (joints_.empty()) return false;
  const double gap = config_.joint_max_gap_s;
  if (t <= joints_.front().first) {
    *tilt = joints_.front().second;
    return joints_.front().first - t <= gap;
  }
  if (t >= joints_.back().first) {
    *tilt = joints_.back().second;
    return t - joints_.back().first <= gap;
  }
  std::size_t k = 1;
  while (joints_[k].first < t) ++k;
  const auto& a = joints_[k - 1];
  const auto& b = joints_[k];
  if (b.first - a.first > 2.0 * gap) return false;
  const double w = b.first > a.first ? (t - a.first) / (b.first - a.first) : 1.0;
  *tilt = a.second + w * (b.second - a.second);
  return true;
}

bool ScanFrontEnd::addScan(const PosedScan& line, Sweep* out) {
  const LaserScan& scan = line.scan;
  ++stats_.scans;
  if (have_last_stamp_ && scan.stamp < last_stamp_) {
    // A bag loop or a restarted simulation: what was assembled belongs to another time.
    ++stats_.time_jumps;
    reset();
  }
  have_last_stamp_ = true;
  last_stamp_ = scan.stamp;
  double tilt = 0.0;
  if (config_.needsTilt()) {
    if (config_.tilt_source == "tf") {
      tilt = line.have_base ? tiltFromPose(line.base_T_laser) : std::nan("");
    } else if (!jointTiltAt(scan.stamp, &tilt)) {
      ++stats_.scans_no_tilt;
      return false;
    }
  }
  return line.have_end ? assembler_.addScan(scan, line.fixed_T_laser_begin,
                                            line.fixed_T_laser_end, tilt, out)
                       : assembler_.addScan(scan, line.fixed_T_laser_begin, tilt, out);
}

void ScanFrontEnd::reset() {
  assembler_.reset();
  joints_.clear();
  have_last_stamp_ = false;
}

}  // namespace vegetation_nav
