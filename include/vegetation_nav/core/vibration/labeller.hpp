#pragma once
/// @file Self-supervised labels (Wurm et al. 2009, Sec. V / VI-B): sweep points seen earlier
/// are labelled with the vibration class of the window during which the robot's wheels rolled
/// over them. The robot scans the ground ~1-4 m ahead and drives over it seconds later, so the
/// labeller keeps a bounded hash grid of recent sweep points in the fixed frame and, per
/// classified IMU window, collects the points under the wheel contact patches along the path
/// driven during that window. Border handling as in the paper: samples within
/// `border_distance` (along the path) of a change of window class, and all samples of windows
/// whose class probability is below `min_probability`, are ignored.
#include <Eigen/Geometry>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "vegetation_nav/core/sweep/sweep.hpp"
#include "vegetation_nav/core/io/config_fields.hpp"
#include "vegetation_nav/core/io/training_set.hpp"
#include "vegetation_nav/core/vibration/vibration_classifier.hpp"
#include "vegetation_nav/core/vibration/vibration_features.hpp"

namespace vegetation_nav {

struct VibrationLabellerConfig {
  double cell_size = 0.1;            ///< [m] hash-grid cell
  std::size_t max_points = 2000000;  ///< index bound (oldest sweeps evicted first)
  double max_age = 120.0;            ///< [s] sweeps older than the newest by this are evicted
  /// Skid-steer footprint: four wheels at (+-wheelbase/2, +-wheel_track/2) in base_link,
  /// each touching a contact_length x wheel_width patch. Defaults: Pioneer 2AT.
  double wheel_track = 0.40;    ///< [m] left-right wheel centre distance
  double wheelbase = 0.30;      ///< [m] front-rear axle distance (0 = two wheels, one axle)
  double wheel_width = 0.10;    ///< [m]
  double contact_length = 0.10; ///< [m] along-track length of one contact patch
  /// [m] accepted point heights relative to the ground plane of base_link (grass tops are
  /// above the contact plane, so max_height > 0).
  double min_height = -0.15, max_height = 0.25;
  double min_probability = 0.8;  ///< windows with max(p, 1-p) below give no samples
  double border_distance = 1.0;  ///< [m] along the path from a change of window class
  double path_step = 0.02;       ///< [m] path sampling for the footprint sweep
  double max_pose_gap = 0.5;     ///< [s] odometry poses must be this dense to interpolate
  double max_range = 0.0;        ///< [m] only points measured at range <= this (0 = all)
  bool validate(std::string* why) const;
  void visit(ConfigVisitor& v);  ///< names, ranges and docs (nodelet params, --set)
};

/// A labelled sweep point plus the caller's per-point tag (ground truth in the simulator).
struct LabelledSample {
  TrainingSample sample;  ///< label 1 = vegetation; probability = max(p, 1-p) of the window
  uint32_t tag = 0;
};

struct VibrationLabellerStats {
  std::uint64_t sweeps = 0, points_indexed = 0, points_evicted = 0;
  std::uint64_t odom_rejected = 0;     ///< non-finite or out-of-order poses
  std::uint64_t windows = 0;           ///< classified windows received
  std::uint64_t windows_no_pose = 0;   ///< odometry poses missing for the window
  std::uint64_t windows_low_probability = 0;
  std::uint64_t windows_vegetation = 0, windows_street = 0;
  std::uint64_t class_changes = 0;
  std::uint64_t candidates = 0;          ///< distinct points found under the wheels
  std::uint64_t dropped_border = 0;      ///< near a change of class
  std::uint64_t dropped_low_probability = 0;
  std::uint64_t kept = 0, kept_vegetation = 0, kept_street = 0;
  double shareKept() const { return candidates ? double(kept) / double(candidates) : 0.0; }
};

class VibrationLabeller {
 public:
  using Output = std::function<void(const LabelledSample&)>;
  /// @throws std::invalid_argument if !config.validate().
  explicit VibrationLabeller(const VibrationLabellerConfig& config);

  /// Robot pose in the fixed frame of the sweeps (odom), in stamp order.
  void addPose(double stamp, const Eigen::Isometry3d& fixed_T_base);
  /// Indexes the valid points of a sweep. `tags`, if given, has one entry per sweep point
  /// and is passed through to the samples.
  void addSweep(const Sweep& sweep, const std::vector<uint32_t>* tags = nullptr);
  /// One classified window: p_vegetation = the vibration classifier's P(vegetation).
  /// Samples are emitted (to `out`) once the path has moved border_distance beyond the window.
  void addWindow(double t_begin, double t_end, double p_vegetation, const Output& out);
  /// Decides every pending window (end of a log).
  void flush(const Output& out);

  const VibrationLabellerStats& stats() const { return stats_; }
  const VibrationLabellerConfig& config() const { return config_; }
  std::size_t indexedPoints() const { return points_.size(); }

 private:
  struct Entry {
    float x, y, z, remission, range, incidence;
    double stamp;
    uint32_t tag;
    bool claimed;
  };
  struct SweepRecord {
    double stamp;
    std::uint64_t end_id;  ///< one past its last point id
  };
  struct PoseRecord {
    double stamp;
    Eigen::Isometry3d T;
    double s;  ///< cumulative path length [m]
  };
  struct Window {
    double t_begin, t_end, p, s_begin, s_end;
    int label;
  };

  bool poseAt(double t, Eigen::Isometry3d* T, double* s) const;
  std::int64_t key(float x, float y) const;
  void evict(double newest_stamp);
  void decide(const Window& w, const Output& out);
  void process(const Output& out, bool all);

  VibrationLabellerConfig config_;
  VibrationLabellerStats stats_;
  std::deque<Entry> points_;
  std::uint64_t first_id_ = 0;
  std::unordered_map<std::int64_t, std::vector<std::uint64_t>> cells_;
  std::deque<SweepRecord> sweeps_;
  std::deque<PoseRecord> poses_;
  std::deque<Window> pending_;
  std::deque<double> changes_;  ///< path positions of class changes, ascending
  bool have_last_ = false;
  Window last_{};
};

/// Everything between raw streams and labels: IMU/odometry -> vibration windows -> classifier
/// -> VibrationLabeller. Shared by the VibrationLabeller nodelet and label_bag.
class LabellingPipeline {
 public:
  LabellingPipeline(std::shared_ptr<const VibrationClassifier> classifier,
                    const VibrationLabellerConfig& config);
  void addImu(const VibrationImuSample& s, const VibrationLabeller::Output& out);
  /// Odometry: pose in the fixed frame plus measured forward speed and yaw rate.
  void addOdom(double stamp, const Eigen::Isometry3d& fixed_T_base, double v, double w,
               const VibrationLabeller::Output& out);
  void addSweep(const Sweep& sweep, const std::vector<uint32_t>* tags = nullptr) {
    labeller_.addSweep(sweep, tags);
  }
  void flush(const VibrationLabeller::Output& out);

  const VibrationStreamStats& windowStats() const { return stream_.stats(); }
  const VibrationLabellerStats& labellerStats() const { return labeller_.stats(); }
  const VibrationLabeller& labeller() const { return labeller_; }

 private:
  VibrationFeatureStream::Callback windowSink(const VibrationLabeller::Output& out);
  std::shared_ptr<const VibrationClassifier> classifier_;
  VibrationFeatureStream stream_;
  VibrationLabeller labeller_;
};

}  // namespace vegetation_nav
