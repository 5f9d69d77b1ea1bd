#include "vegetation_nav/core/datasets/remission_dataset.hpp"

#include <cmath>
#include <deque>
#include <memory>

#include "vegetation_nav/core/remission/baselines.hpp"
#include "vegetation_nav/core/sim/simulator.hpp"

namespace vegetation_nav {
namespace {

struct TruthRow {
  std::vector<Material> material;
  std::vector<float> range;  ///< reported ranges, to verify the row alignment
};

class SweepSink : public sim::SimSink {
 public:
  SweepSink(const SimSweepConfig& c, const SimSweepCallback& cb, SimSweepInfo* info)
      : config_(c), cb_(cb), info_(info) {}

  void onPlatform(const sim::SimPlatformInfo& p) override {
    base_T_tilt_ = p.base_T_tilt;
    info_->platform = p.name;
    info_->tilt_mode = p.tilt_mode;
    info_->wheel_track = p.wheel_track;
    info_->wheelbase = p.wheelbase;
    SweepAssemblerConfig ac = config_.assembler;
    ac.mode = p.tilt_mode == "fixed" ? "fixed" : "nodding";
    assembler_.reset(new SweepAssembler(ac));
    if (config_.on_platform) config_.on_platform(p);
  }
  void onImu(const sim::SimImu& m) override {
    if (config_.on_imu) config_.on_imu(m);
  }
  void onOdom(const sim::SimOdom& o) override {
    if (config_.on_odom) config_.on_odom(o);
    odom_.push_back(o);
    while (odom_.size() > 2 && odom_[1].stamp < odom_.back().stamp - 2.0) odom_.pop_front();
    drain(false);
  }
  void onLocalization(const sim::SimLocalization& l) override {
    if (config_.on_localization) config_.on_localization(l);
  }
  void onJoint(const sim::SimJoint& j) override {
    joints_.push_back(j);
    while (joints_.size() > 2 && joints_[1].stamp < joints_.back().stamp - 2.0) joints_.pop_front();
  }
  void onScan(const sim::SimScan& s) override {
    pending_.push_back(s);
    ++info_->scans;
    if (info_->angle_increment == 0.0) {
      info_->angle_min = s.scan.angle_min;
      info_->angle_increment = s.scan.angle_increment;
    }
  }
  void finish() {
    drain(true);
    Sweep sw;
    if (assembler_ && assembler_->flush(&sw)) deliver(sw);
  }

 private:
  static double scanEnd(const sim::SimScan& s) {
    return s.scan.stamp +
           (s.scan.ranges.empty() ? 0.0 : (s.scan.ranges.size() - 1) * s.scan.time_increment);
  }
  bool odomAt(double t, Eigen::Isometry3d* out) const {
    if (odom_.empty() || t > odom_.back().stamp + 1e-9 || t < odom_.front().stamp - 0.1)
      return false;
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
    Eigen::Isometry3d r = Eigen::Isometry3d::Identity();
    r.translation() = (1 - w) * a.odom_T_base.translation() + w * b.odom_T_base.translation();
    r.linear() = Eigen::Quaterniond(a.odom_T_base.linear())
                     .slerp(w, Eigen::Quaterniond(b.odom_T_base.linear()))
                     .toRotationMatrix();
    *out = r;
    return true;
  }
  double tiltAt(double t, double fallback) const {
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
  void drain(bool all) {
    while (!pending_.empty()) {
      const sim::SimScan& s = pending_.front();
      if (!all && (odom_.empty() || scanEnd(s) > odom_.back().stamp)) break;
      process(s);
      pending_.pop_front();
    }
  }
  void process(const sim::SimScan& s) {
    if (!assembler_ || done()) return;
    Eigen::Isometry3d ob, oe;
    const double t1 = scanEnd(s);
    if (!odomAt(s.scan.stamp, &ob) || !odomAt(t1, &oe)) return;
    const Eigen::Isometry3d begin = ob * base_T_tilt_ * sim::tiltToLaser(s.tilt);
    const Eigen::Isometry3d end = oe * base_T_tilt_ * sim::tiltToLaser(tiltAt(t1, s.tilt));
    const uint64_t accepted = assembler_->stats().scans_accepted;
    Sweep sw;
    const bool emitted = assembler_->addScan(s.scan, begin, end, s.tilt, &sw);
    if (assembler_->stats().scans_accepted > accepted)
      rows_.push_back(TruthRow{s.truth_material, s.scan.ranges});
    if (emitted) {
      deliver(sw);
    } else {
      // Rows of discarded sweeps / resets leave the assembler without a sweep.
      while (rows_.size() > assembler_->pendingScans()) rows_.pop_front();
    }
  }
  void deliver(const Sweep& sw) {
    const std::size_t pending = assembler_->pendingScans();
    if (rows_.size() < pending + sw.scans) {
      ++info_->sweeps_misaligned;
      while (rows_.size() > pending) rows_.pop_front();
      return;
    }
    while (rows_.size() > pending + sw.scans) rows_.pop_front();
    std::vector<Material> truth(sw.points.size(), Material::None);
    bool aligned = true;
    for (uint32_t r = 0; r < sw.scans && aligned; ++r) {
      const TruthRow& row = rows_[r];
      if (row.material.size() != sw.beams) {
        aligned = false;
        break;
      }
      for (uint32_t b = 0; b < sw.beams; ++b) {
        const SweepPoint& p = sw.at(r, b);
        if (p.valid() && p.range != row.range[b]) {
          aligned = false;
          break;
        }
        truth[static_cast<std::size_t>(r) * sw.beams + b] = row.material[b];
      }
    }
    for (uint32_t r = 0; r < sw.scans; ++r) rows_.pop_front();
    if (!aligned) {
      ++info_->sweeps_misaligned;
      return;
    }
    ++info_->sweeps;
    if (cb_) cb_(sw, truth);
  }
  bool done() const { return config_.max_sweeps > 0 && info_->sweeps >= config_.max_sweeps; }

  SimSweepConfig config_;
  SimSweepCallback cb_;
  SimSweepInfo* info_;
  Eigen::Isometry3d base_T_tilt_ = Eigen::Isometry3d::Identity();
  std::unique_ptr<SweepAssembler> assembler_;
  std::deque<sim::SimOdom> odom_;
  std::deque<sim::SimJoint> joints_;
  std::deque<sim::SimScan> pending_;
  std::deque<TruthRow> rows_;
};

}  // namespace

bool simulateSweeps(const SimSweepConfig& config, const SimSweepCallback& on_sweep,
                    SimSweepInfo* info, std::string* err) {
  SimSweepInfo local;
  SimSweepInfo* out = info ? info : &local;
  *out = SimSweepInfo();
  std::string why;
  if (!config.assembler.validate(&why)) {
    if (err) *err = "sweep assembler config: " + why;
    return false;
  }
  sim::SimConfig sc;
  sc.scenario = config.scenario;
  sc.seed = config.seed;
  sc.duration = config.duration;
  sim::Simulator simulator(sc);
  if (!simulator.init(err)) return false;
  out->sensor = simulator.sensor().name;
  if (config.on_world) config.on_world(simulator.world());
  SweepSink sink(config, on_sweep, out);
  if (!simulator.run(sink, config.progress, err)) return false;
  sink.finish();
  return true;
}

void collectLabelledPoints(const Sweep& sweep, const std::vector<Material>& truth, double angle_min,
                           double angle_increment, double max_range,
                           std::vector<LabelledPoint>* out) {
  if (truth.size() != sweep.points.size()) return;
  std::vector<RangeDifferenceFeature> rough;
  rangeDifferenceFeatures(sweep, angle_min, angle_increment, &rough);
  for (std::size_t k = 0; k < sweep.points.size(); ++k) {
    const SweepPoint& p = sweep.points[k];
    if (!p.valid() || !(p.range <= max_range) || !std::isfinite(p.incidence) ||
        !std::isfinite(p.remission))
      continue;
    const Material m = truth[k];
    const bool veg = isVegetation(m), street = isStreet(m);
    if (!veg && !street) continue;
    LabelledPoint lp;
    lp.range = p.range;
    lp.incidence = p.incidence;
    lp.remission = p.remission;
    lp.roughness = rough[k].roughness;
    lp.roughness_valid = rough[k].valid;
    lp.label = veg ? 1 : 0;
    lp.material = m;
    out->push_back(lp);
  }
}

}  // namespace vegetation_nav
