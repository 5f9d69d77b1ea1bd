#include "vegetation_nav/core/vibration/labeller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vegetation_nav {

void VibrationLabellerConfig::visit(ConfigVisitor& v) {
  v.field("cell_size", &cell_size, 0.01, 10.0, "[m] hash-grid cell of recent sweep points");
  v.field("max_points", &max_points, 1, 100000000, "index bound (oldest sweeps evicted first)");
  v.field("max_age", &max_age, 0.1, 1e5, "[s] sweeps older than the newest by this are evicted");
  v.field("wheel_track", &wheel_track, 0.01, 10.0, "[m] left-right wheel centre distance");
  v.field("wheelbase", &wheelbase, 0.0, 10.0, "[m] front-rear axle distance (0 = one axle)");
  v.field("wheel_width", &wheel_width, 0.005, 2.0, "[m] contact patch width");
  v.field("contact_length", &contact_length, 0.005, 2.0, "[m] contact patch length");
  v.field("min_height", &min_height, -10.0, 10.0, "[m] lowest accepted point above the ground plane");
  v.field("max_height", &max_height, -10.0, 10.0, "[m] highest accepted point above the ground plane");
  v.field("min_probability", &min_probability, 0.5, 1.0,
          "windows with max(p, 1-p) below give no samples");
  v.field("border_distance", &border_distance, 0.0, 100.0,
          "[m] along the path from a change of window class: no samples");
  v.field("path_step", &path_step, 0.001, 1.0, "[m] path sampling of the footprint sweep");
  v.field("max_pose_gap", &max_pose_gap, 0.01, 60.0, "[s] odometry must be this dense");
  v.field("max_range", &max_range, 0.0, 1000.0, "[m] label only points measured within (0 = all)");
}

bool VibrationLabellerConfig::validate(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = "vibration labeller: " + m;
    return false;
  };
  auto pos = [](double v) { return std::isfinite(v) && v > 0.0; };
  auto nonneg = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (!pos(cell_size)) return fail("cell_size must be > 0");
  if (max_points < 1) return fail("max_points must be >= 1");
  if (!pos(max_age)) return fail("max_age must be > 0");
  if (!pos(wheel_track)) return fail("wheel_track must be > 0");
  if (!nonneg(wheelbase)) return fail("wheelbase must be >= 0");
  if (!pos(wheel_width) || !pos(contact_length)) return fail("wheel_width, contact_length > 0");
  if (!std::isfinite(min_height) || !std::isfinite(max_height) || min_height >= max_height)
    return fail("min_height must be < max_height");
  if (!(min_probability >= 0.5 && min_probability <= 1.0))
    return fail("min_probability must be in [0.5, 1]");
  if (!nonneg(border_distance)) return fail("border_distance must be >= 0");
  if (!pos(path_step)) return fail("path_step must be > 0");
  if (!pos(max_pose_gap)) return fail("max_pose_gap must be > 0");
  if (!nonneg(max_range)) return fail("max_range must be >= 0");
  return true;
}

VibrationLabeller::VibrationLabeller(const VibrationLabellerConfig& config) : config_(config) {
  std::string why;
  if (!config_.validate(&why)) throw std::invalid_argument(why);
}

std::int64_t VibrationLabeller::key(float x, float y) const {
  const std::int64_t ix = std::int64_t(std::floor(double(x) / config_.cell_size));
  const std::int64_t iy = std::int64_t(std::floor(double(y) / config_.cell_size));
  return (ix << 32) ^ (iy & 0xffffffffLL);
}

void VibrationLabeller::addPose(double stamp, const Eigen::Isometry3d& T) {
  if (!std::isfinite(stamp) || !T.matrix().allFinite()) {
    ++stats_.odom_rejected;
    return;
  }
  double s = 0.0;
  if (!poses_.empty()) {
    if (stamp <= poses_.back().stamp) {
      if (stamp < poses_.back().stamp - 1.0) {
        poses_.clear();  // time jumped back (bag loop): start a new path
        pending_.clear();
        changes_.clear();
        have_last_ = false;
      } else {
        ++stats_.odom_rejected;
        return;
      }
    }
  }
  if (!poses_.empty())
    s = poses_.back().s + (T.translation() - poses_.back().T.translation()).norm();
  poses_.push_back({stamp, T, s});
  const double keep = pending_.empty() ? stamp - 30.0 : std::min(pending_.front().t_begin,
                                                                 stamp - 30.0);
  while (poses_.size() > 2 && poses_[1].stamp < keep) poses_.pop_front();
  while (poses_.size() > 200000) poses_.pop_front();
}

bool VibrationLabeller::poseAt(double t, Eigen::Isometry3d* T, double* s) const {
  if (poses_.empty() || t < poses_.front().stamp - 1e-6 || t > poses_.back().stamp + 1e-6)
    return false;
  auto it = std::lower_bound(poses_.begin(), poses_.end(), t,
                             [](const PoseRecord& p, double v) { return p.stamp < v; });
  if (it == poses_.end()) it = poses_.end() - 1;
  if (it == poses_.begin()) {
    *T = it->T;
    *s = it->s;
    return true;
  }
  const PoseRecord& b = *it;
  const PoseRecord& a = *(it - 1);
  if (b.stamp - a.stamp > config_.max_pose_gap) return false;
  const double f = std::min(1.0, std::max(0.0, (t - a.stamp) / (b.stamp - a.stamp)));
  const Eigen::Quaterniond qa(a.T.linear()), qb(b.T.linear());
  T->setIdentity();
  T->linear() = qa.slerp(f, qb).toRotationMatrix();
  T->translation() = a.T.translation() + f * (b.T.translation() - a.T.translation());
  *s = a.s + f * (b.s - a.s);
  return true;
}

void VibrationLabeller::addSweep(const Sweep& sweep, const std::vector<uint32_t>* tags) {
  ++stats_.sweeps;
  if (tags && tags->size() != sweep.points.size()) tags = nullptr;
  const double stamp = 0.5 * (sweep.stamp_begin + sweep.stamp_end);
  const double rmax = config_.max_range > 0.0 ? config_.max_range : 1e300;
  std::uint64_t id = first_id_ + points_.size();
  for (std::size_t i = 0; i < sweep.points.size(); ++i) {
    const SweepPoint& p = sweep.points[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) ||
        !std::isfinite(p.range) || !std::isfinite(p.incidence) || !std::isfinite(p.remission))
      continue;  // not usable as a training sample
    if (p.range > rmax) continue;
    points_.push_back({p.x, p.y, p.z, p.remission, p.range, p.incidence, stamp,
                       tags ? (*tags)[i] : 0u, false});
    cells_[key(p.x, p.y)].push_back(id++);
    ++stats_.points_indexed;
  }
  sweeps_.push_back({sweep.stamp_end, id});
  evict(sweep.stamp_end);
}

void VibrationLabeller::evict(double newest) {
  while (sweeps_.size() > 1 &&
         (points_.size() > config_.max_points || sweeps_.front().stamp < newest - config_.max_age)) {
    const std::uint64_t end = sweeps_.front().end_id;
    while (first_id_ < end && !points_.empty()) {
      const Entry& e = points_.front();
      auto it = cells_.find(key(e.x, e.y));
      if (it != cells_.end()) {
        auto& v = it->second;
        if (!v.empty() && v.front() < end)
          v.erase(v.begin(), std::lower_bound(v.begin(), v.end(), end));
        if (v.empty()) cells_.erase(it);
      }
      points_.pop_front();
      ++first_id_;
      ++stats_.points_evicted;
    }
    sweeps_.pop_front();
  }
}

void VibrationLabeller::addWindow(double t_begin, double t_end, double p, const Output& out) {
  ++stats_.windows;
  Window w;
  Eigen::Isometry3d T;
  if (!std::isfinite(p) || !(t_end >= t_begin) || !poseAt(t_begin, &T, &w.s_begin) ||
      !poseAt(t_end, &T, &w.s_end)) {
    ++stats_.windows_no_pose;
    return;
  }
  w.t_begin = t_begin;
  w.t_end = t_end;
  w.p = p;
  w.label = p >= 0.5 ? 1 : 0;
  (w.label ? stats_.windows_vegetation : stats_.windows_street)++;
  if (have_last_ && last_.label != w.label) {
    // The border lies somewhere between the two windows' centres along the path.
    const double c = 0.25 * (last_.s_begin + last_.s_end + w.s_begin + w.s_end);
    if (changes_.empty() || c >= changes_.back()) changes_.push_back(c);
    ++stats_.class_changes;
  }
  last_ = w;
  have_last_ = true;
  pending_.push_back(w);
  process(out, false);
}

void VibrationLabeller::process(const Output& out, bool all) {
  while (!pending_.empty()) {
    const Window& w = pending_.front();
    // Wait until windows border_distance beyond this one have been seen (a change of class
    // there drops part of this window's samples), unless the queue is over-long (standing).
    if (!all && pending_.size() < 20000 && last_.s_begin < w.s_end + config_.border_distance)
      break;
    decide(w, out);
    pending_.pop_front();
  }
  const double oldest = pending_.empty() ? last_.s_begin : pending_.front().s_begin;
  while (!changes_.empty() && changes_.front() < oldest - 2.0 * config_.border_distance -
                                                     config_.wheelbase)
    changes_.pop_front();
}

void VibrationLabeller::decide(const Window& w, const Output& out) {
  const double conf = std::max(w.p, 1.0 - w.p);
  const double path = w.s_end - w.s_begin;
  const double dt = w.t_end - w.t_begin;
  int n = int(std::ceil(path / config_.path_step));
  n = std::max(n, int(std::ceil(dt / 0.05)));
  n = std::min(std::max(n, 1), 5000);
  const double half_l = 0.5 * config_.contact_length, half_w = 0.5 * config_.wheel_width;
  const double r = std::hypot(half_l, half_w);
  const int reach = int(std::ceil(r / config_.cell_size));
  std::vector<double> axle_x;
  if (config_.wheelbase > 0.0)
    axle_x = {0.5 * config_.wheelbase, -0.5 * config_.wheelbase};
  else
    axle_x = {0.0};
  const double wheel_y[2] = {0.5 * config_.wheel_track, -0.5 * config_.wheel_track};
  for (int k = 0; k <= n; ++k) {
    const double t = w.t_begin + dt * double(k) / double(n);
    Eigen::Isometry3d T;
    double s;
    if (!poseAt(t, &T, &s)) continue;
    const Eigen::Isometry3d Tinv = T.inverse();
    for (double fx : axle_x) {
      for (double fy : wheel_y) {
        const Eigen::Vector3d c = T * Eigen::Vector3d(fx, fy, 0.0);
        const double s_ground = s + fx;  // where along the path this wheel touches ground
        const std::int64_t cx = std::int64_t(std::floor(c.x() / config_.cell_size));
        const std::int64_t cy = std::int64_t(std::floor(c.y() / config_.cell_size));
        for (std::int64_t ix = cx - reach; ix <= cx + reach; ++ix) {
          for (std::int64_t iy = cy - reach; iy <= cy + reach; ++iy) {
            auto it = cells_.find((ix << 32) ^ (iy & 0xffffffffLL));
            if (it == cells_.end()) continue;
            for (std::uint64_t id : it->second) {
              Entry& e = points_[std::size_t(id - first_id_)];
              if (e.claimed) continue;
              const Eigen::Vector3d l = Tinv * Eigen::Vector3d(e.x, e.y, e.z);
              if (std::fabs(l.x() - fx) > half_l || std::fabs(l.y() - fy) > half_w ||
                  l.z() < config_.min_height || l.z() > config_.max_height)
                continue;
              e.claimed = true;  // a point's fate is decided once, by the first window
              ++stats_.candidates;
              if (conf < config_.min_probability) {
                ++stats_.dropped_low_probability;
                continue;
              }
              auto c_it = std::lower_bound(changes_.begin(), changes_.end(),
                                           s_ground - config_.border_distance);
              if (c_it != changes_.end() && *c_it <= s_ground + config_.border_distance) {
                ++stats_.dropped_border;
                continue;
              }
              LabelledSample ls;
              ls.sample.range = e.range;
              ls.sample.incidence = e.incidence;
              ls.sample.remission = e.remission;
              ls.sample.label = w.label;
              ls.sample.probability = float(conf);
              ls.sample.x = e.x;
              ls.sample.y = e.y;
              ls.sample.z = e.z;
              ls.sample.stamp = e.stamp;
              ls.tag = e.tag;
              ++stats_.kept;
              (w.label ? stats_.kept_vegetation : stats_.kept_street)++;
              if (out) out(ls);
            }
          }
        }
      }
    }
  }
  if (conf < config_.min_probability) ++stats_.windows_low_probability;
}

void VibrationLabeller::flush(const Output& out) { process(out, true); }

// ------------------------------------------------------------------------------------------

LabellingPipeline::LabellingPipeline(std::shared_ptr<const VibrationClassifier> classifier,
                                     const VibrationLabellerConfig& config)
    : classifier_(std::move(classifier)), stream_(classifier_->features()), labeller_(config) {}

VibrationFeatureStream::Callback LabellingPipeline::windowSink(
    const VibrationLabeller::Output& out) {
  return [this, &out](const VibrationWindow& w, const std::vector<double>& f) {
    labeller_.addWindow(w.t_begin, w.t_end, classifier_->probability(f), out);
  };
}

void LabellingPipeline::addImu(const VibrationImuSample& s, const VibrationLabeller::Output& out) {
  stream_.addImu(s, windowSink(out));
}

void LabellingPipeline::addOdom(double stamp, const Eigen::Isometry3d& T, double v, double w,
                                const VibrationLabeller::Output& out) {
  labeller_.addPose(stamp, T);  // first: the windows this odometry completes need the pose
  VibrationOdomSample o;
  o.stamp = stamp;
  o.v = v;
  o.w = w;
  stream_.addOdom(o, windowSink(out));
}

void LabellingPipeline::flush(const VibrationLabeller::Output& out) {
  stream_.flush(windowSink(out));
  labeller_.flush(out);
}

}  // namespace vegetation_nav
