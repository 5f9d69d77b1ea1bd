#include "vegetation_nav/core/sweep/sweep_assembler.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace vegetation_nav {

namespace {
constexpr double kStampEpsilon = 1e-9;  // [s] stamps closer than this are duplicates

bool finitePose(const Eigen::Isometry3d& t) { return t.matrix().allFinite(); }
}  // namespace

void SweepAssemblerConfig::visit(ConfigVisitor& v) {
  v.field("mode", &mode, {"nodding", "fixed"},
          "nodding: a sweep per tilt reversal; fixed: every N lines / D metres");
  v.field("fixed_frame", &fixed_frame, {}, "frame of the output points");
  v.field("scans_per_sweep", &scans_per_sweep, 0, 100000, "fixed mode: lines per sweep (0 = off)");
  v.field("distance_per_sweep", &distance_per_sweep, 0.0, 1e4,
          "[m] fixed mode: laser travel per sweep (0 = off)");
  v.field("tilt_hysteresis", &tilt_hysteresis, 0.0, 1.0, "[rad] a reversal must exceed this");
  v.field("min_scans_per_sweep", &min_scans_per_sweep, 1, 100000,
          "shorter sweeps are discarded (counted)");
  v.field("max_scans_per_sweep", &max_scans_per_sweep, 1, 100000, "a sweep is cut at this length");
  v.field("min_range", &min_range, 0.0, 1e4, "[m] drop closer returns (and below range_min)");
  v.field("max_range", &max_range, 0.0, 1e4, "[m] drop farther returns; 0 = the scan's range_max");
  v.field("max_scan_gap", &max_scan_gap, 0.0, 1e4,
          "[s] a larger gap between lines ends the sweep (0 = off)");
  v.field("require_intensities", &require_intensities,
          "false: accept scans without intensities (remission NaN)");
  v.field("compute_normals", &compute_normals, "false: incidence stays NaN");
  v.nested("normals", &normals);
}

bool SweepAssemblerConfig::validate(std::string* why) const {
  auto fail = [why](const std::string& msg) {
    if (why) *why = msg;
    return false;
  };
  if (mode != "nodding" && mode != "fixed")
    return fail("mode must be \"nodding\" or \"fixed\", got \"" + mode + "\"");
  if (fixed_frame.empty()) return fail("fixed_frame must not be empty");
  if (scans_per_sweep < 0) return fail("scans_per_sweep must be >= 0");
  if (!(distance_per_sweep >= 0.0) || !std::isfinite(distance_per_sweep))
    return fail("distance_per_sweep must be >= 0");
  if (mode == "fixed" && scans_per_sweep == 0 && distance_per_sweep == 0.0)
    return fail("fixed mode needs scans_per_sweep > 0 or distance_per_sweep > 0");
  if (!(tilt_hysteresis >= 0.0) || !std::isfinite(tilt_hysteresis))
    return fail("tilt_hysteresis must be >= 0");
  if (min_scans_per_sweep < 1) return fail("min_scans_per_sweep must be >= 1");
  if (max_scans_per_sweep < min_scans_per_sweep)
    return fail("max_scans_per_sweep must be >= min_scans_per_sweep");
  if (!(min_range >= 0.0) || !std::isfinite(min_range)) return fail("min_range must be >= 0");
  if (!(max_range >= 0.0) || !std::isfinite(max_range))
    return fail("max_range must be >= 0 (0 = the scan's range_max)");
  if (max_range > 0.0 && max_range <= min_range) return fail("max_range must be > min_range");
  if (!(max_scan_gap >= 0.0) || !std::isfinite(max_scan_gap))
    return fail("max_scan_gap must be >= 0 (0 = off)");
  std::string normals_why;
  if (!normals.validate(&normals_why)) return fail(normals_why);
  return true;
}

SweepAssembler::SweepAssembler(const SweepAssemblerConfig& config) : config_(config) {
  std::string why;
  if (!config_.validate(&why)) throw std::invalid_argument("SweepAssemblerConfig: " + why);
  nodding_ = config_.mode == "nodding";
}

void SweepAssembler::clearSegmentation() {
  direction_ = 0;
  extreme_tilt_ = rows_.empty() ? 0.0 : rows_.front().tilt;
  extreme_index_ = 0;
  distance_ = 0.0;
}

void SweepAssembler::reset() {
  while (!rows_.empty()) {
    spare_rows_.push_back(std::move(rows_.front()));
    rows_.pop_front();
  }
  have_last_stamp_ = false;
  clearSegmentation();
  ++stats_.resets;
}

bool SweepAssembler::checkScan(const LaserScan& scan, const Eigen::Isometry3d& a,
                               const Eigen::Isometry3d& b, double tilt) {
  if (scan.ranges.empty()) {
    ++stats_.scans_empty;
    return false;
  }
  const bool no_intensities = scan.intensities.empty() && !config_.require_intensities;
  if (!no_intensities && scan.intensities.size() != scan.ranges.size()) {
    ++stats_.scans_size_mismatch;
    return false;
  }
  if (!(scan.angle_increment != 0.0) || !std::isfinite(scan.angle_increment) ||
      !std::isfinite(scan.angle_min) ||
      std::fabs(scan.angle_increment) * static_cast<double>(scan.ranges.size() - 1) >
          2.0 * M_PI + 1e-6) {
    ++stats_.scans_bad_increment;
    return false;
  }
  if (!finitePose(a) || !finitePose(b) || !std::isfinite(tilt) || !std::isfinite(scan.stamp)) {
    ++stats_.scans_bad_pose;
    return false;
  }
  if (have_last_stamp_) {
    if (std::fabs(scan.stamp - last_stamp_) <= kStampEpsilon) {
      ++stats_.scans_duplicate_stamp;
      return false;
    }
    if (scan.stamp < last_stamp_) {
      // Bag loop or restarted clock: what is buffered belongs to another timeline.
      ++stats_.time_backwards;
      reset();
    }
  }
  return true;
}

void SweepAssembler::makeRow(const LaserScan& scan, const Eigen::Isometry3d& begin,
                             const Eigen::Isometry3d& end, bool interpolate, double tilt,
                             Row* row) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const size_t n = scan.ranges.size();
  row->stamp = scan.stamp;
  row->tilt = tilt;
  row->origin = begin.translation().cast<float>();
  row->axis = begin.linear().col(2).cast<float>();
  row->points.resize(n);
  const double r_min = std::max(config_.min_range, static_cast<double>(scan.range_min));
  const double r_max = config_.max_range > 0.0 ? config_.max_range : scan.range_max;
  const bool check_max = r_max > 0.0 && std::isfinite(r_max);
  const bool have_intensities = scan.intensities.size() == n;
  const Eigen::Matrix3d Ra = begin.linear(), Rb = end.linear();
  const Eigen::Vector3d ta = begin.translation(), tb = end.translation();
  const double inv_n1 = n > 1 ? 1.0 / static_cast<double>(n - 1) : 0.0;
  if (cos_.size() != n || table_angle_min_ != scan.angle_min ||
      table_increment_ != scan.angle_increment) {
    cos_.resize(n);
    sin_.resize(n);
    for (size_t i = 0; i < n; ++i) {
      const double a = scan.angle_min + static_cast<double>(i) * scan.angle_increment;
      cos_[i] = std::cos(a);
      sin_[i] = std::sin(a);
    }
    table_angle_min_ = scan.angle_min;
    table_increment_ = scan.angle_increment;
  }
  for (size_t i = 0; i < n; ++i) {
    SweepPoint& p = row->points[i];
    p.beam = static_cast<uint32_t>(i);
    const float r = scan.ranges[i];
    if (!std::isfinite(r) || !(r > 0.f)) {
      ++stats_.beams_invalid;
      p.x = p.y = p.z = p.range = p.remission = p.incidence = nan;
      continue;
    }
    if (r < r_min || (check_max && r > r_max)) {
      ++stats_.beams_out_of_range;
      p.x = p.y = p.z = p.range = p.remission = p.incidence = nan;
      continue;
    }
    const Eigen::Vector3d local(r * cos_[i], r * sin_[i], 0.0);
    Eigen::Vector3d w = Ra * local + ta;
    if (interpolate) {
      // Interpolating the two transformed points instead of the poses: exact for
      // translation, and the rotation during one 13 ms LMS sweep is well under a degree,
      // where the chord-vs-arc error is below 0.1 mm at 10 m.
      const double f = static_cast<double>(i) * inv_n1;
      w += f * ((Rb * local + tb) - w);
    }
    p.x = static_cast<float>(w.x());
    p.y = static_cast<float>(w.y());
    p.z = static_cast<float>(w.z());
    p.range = r;
    p.remission = have_intensities ? scan.intensities[i] : nan;
    p.incidence = nan;
  }
}

bool SweepAssembler::addScan(const LaserScan& scan, const Eigen::Isometry3d& fixed_T_laser,
                             double tilt, Sweep* out) {
  return addScanImpl(scan, fixed_T_laser, fixed_T_laser, false, tilt, out);
}

bool SweepAssembler::addScan(const LaserScan& scan, const Eigen::Isometry3d& begin,
                             const Eigen::Isometry3d& end, double tilt, Sweep* out) {
  const bool interpolate = scan.time_increment != 0.0 && std::isfinite(scan.time_increment) &&
                           !begin.isApprox(end, 1e-12);
  return addScanImpl(scan, begin, end, interpolate, tilt, out);
}

bool SweepAssembler::addScanImpl(const LaserScan& scan, const Eigen::Isometry3d& begin,
                                 const Eigen::Isometry3d& end, bool interpolate, double tilt,
                                 Sweep* out) {
  ++stats_.scans_received;
  if (!checkScan(scan, begin, end, tilt)) return false;
  have_last_stamp_ = true;
  last_stamp_ = scan.stamp;
  ++stats_.scans_accepted;

  bool emitted = false;
  // Conditions that end the sweep in progress before this line joins.
  if (!rows_.empty()) {
    bool cut = false;
    if (rows_.back().points.size() != scan.ranges.size()) {
      ++stats_.beam_count_changes;
      cut = true;
    } else if (config_.max_scan_gap > 0.0 &&
               scan.stamp - rows_.back().stamp > config_.max_scan_gap) {
      ++stats_.sweeps_cut_by_gap;
      cut = true;
    }
    if (cut) {
      emitted = emit(rows_.size(), out);
      clearSegmentation();
    }
  }

  Row row;
  if (!spare_rows_.empty()) {
    row = std::move(spare_rows_.back());
    spare_rows_.pop_back();
  }
  makeRow(scan, begin, end, interpolate, tilt, &row);
  const Eigen::Vector3f origin = row.origin;
  rows_.push_back(std::move(row));
  if (rows_.size() == 1) clearSegmentation();
  if (emitted) return true;  // at most one sweep per call; the rest waits for the next line

  size_t boundary = 0;
  if (nodding_) {
    boundary = noddingBoundary();
  } else {
    if (rows_.size() >= 2) distance_ += (origin - rows_[rows_.size() - 2].origin).norm();
    if (config_.scans_per_sweep > 0 &&
        rows_.size() >= static_cast<size_t>(config_.scans_per_sweep)) {
      boundary = static_cast<size_t>(config_.scans_per_sweep);
    } else if (config_.distance_per_sweep > 0.0 && distance_ >= config_.distance_per_sweep) {
      boundary = rows_.size();
    }
  }
  if (boundary == 0 && rows_.size() >= static_cast<size_t>(config_.max_scans_per_sweep)) {
    ++stats_.sweeps_forced;
    boundary = rows_.size();
  }
  if (boundary == 0) return false;
  const bool ok = emit(boundary, out);
  // Re-seed the segmentation from the lines that carry over into the next sweep.
  if (nodding_ && !rows_.empty()) {
    extreme_index_ = 0;
    extreme_tilt_ = rows_.front().tilt;
    for (size_t i = 1; i < rows_.size(); ++i) {
      const double t = rows_[i].tilt;
      if ((direction_ > 0 && t >= extreme_tilt_) || (direction_ < 0 && t <= extreme_tilt_) ||
          direction_ == 0) {
        extreme_tilt_ = t;
        extreme_index_ = i;
      }
    }
  } else {
    clearSegmentation();
  }
  return ok;
}

size_t SweepAssembler::noddingBoundary() {
  const size_t last = rows_.size() - 1;
  const double t = rows_[last].tilt;
  const double h = config_.tilt_hysteresis;
  if (direction_ == 0) {
    // Direction unknown: measured against the first line of the sweep.
    const double d = t - rows_.front().tilt;
    if (d > h) direction_ = 1;
    if (d < -h) direction_ = -1;
    if (direction_ != 0) {
      extreme_tilt_ = t;
      extreme_index_ = last;
    }
    return 0;
  }
  if ((direction_ > 0 && t >= extreme_tilt_) || (direction_ < 0 && t <= extreme_tilt_)) {
    extreme_tilt_ = t;
    extreme_index_ = last;
    return 0;
  }
  if (std::fabs(t - extreme_tilt_) <= h) return 0;
  // Reversed: the sweep ends at the extreme line; the lines after it start the next one.
  direction_ = -direction_;
  return extreme_index_ + 1;
}

bool SweepAssembler::flush(Sweep* out) {
  if (rows_.empty()) return false;
  const bool ok = emit(rows_.size(), out);
  clearSegmentation();
  return ok;
}

bool SweepAssembler::emit(size_t n, Sweep* out) {
  n = std::min(n, rows_.size());
  if (n == 0) return false;
  auto recycle = [this](size_t count) {
    for (size_t i = 0; i < count; ++i) {
      spare_rows_.push_back(std::move(rows_.front()));
      rows_.pop_front();
    }
    // More spares than one sweep's worth would only hold memory.
    if (spare_rows_.size() > static_cast<size_t>(config_.max_scans_per_sweep))
      spare_rows_.resize(static_cast<size_t>(config_.max_scans_per_sweep));
  };
  if (n < static_cast<size_t>(config_.min_scans_per_sweep) || out == nullptr) {
    ++stats_.sweeps_discarded_short;
    recycle(n);
    return false;
  }
  const uint32_t beams = static_cast<uint32_t>(rows_.front().points.size());
  out->scans = static_cast<uint32_t>(n);
  out->beams = beams;
  out->frame_id = config_.fixed_frame;
  out->stamp_begin = rows_.front().stamp;
  out->stamp_end = rows_[n - 1].stamp;
  out->points.resize(n * beams);
  out->rows.resize(n);
  origins_scratch_.resize(n);
  axes_scratch_.resize(n);
  uint64_t valid = 0;
  for (size_t s = 0; s < n; ++s) {
    const Row& row = rows_[s];
    SweepRow& info = out->rows[s];
    info.stamp = row.stamp;
    for (int k = 0; k < 3; ++k) info.origin[k] = row.origin[k];
    origins_scratch_[s] = row.origin;
    axes_scratch_[s] = row.axis;
    SweepPoint* dst = &out->points[s * beams];
    for (uint32_t b = 0; b < beams; ++b) {
      dst[b] = row.points[b];
      dst[b].scan = static_cast<uint32_t>(s);
      valid += dst[b].valid() ? 1 : 0;
    }
  }
  recycle(n);
  if (config_.compute_normals) {
    estimateNormals(*out, origins_scratch_, axes_scratch_, config_.normals, &normals_scratch_,
                    &stats_.normals);
    computeIncidence(origins_scratch_, normals_scratch_, out);
  }
  stats_.points_valid += valid;
  ++stats_.sweeps_emitted;
  return true;
}

}  // namespace vegetation_nav
