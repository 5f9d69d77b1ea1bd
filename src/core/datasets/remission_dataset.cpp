#include "vegetation_nav/core/datasets/remission_dataset.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include "vegetation_nav/core/datasets/sim_scan_poser.hpp"
#include "vegetation_nav/core/evaluation/truth_rows.hpp"
#include "vegetation_nav/core/remission/baselines.hpp"
#include "vegetation_nav/core/sim/simulator.hpp"

namespace vegetation_nav {
namespace {

/// The simulator -> SimScanPoser -> ScanFrontEnd (the nodelet's core path) -> sweeps with the
/// truth of every point, matched by line stamp.
class SweepSink : public sim::SimSink {
 public:
  SweepSink(const SimSweepConfig& c, const SimSweepCallback& cb, SimSweepInfo* info)
      : config_(c),
        cb_(cb),
        info_(info),
        poser_([this](const PosedScan& line, const sim::SimScan& s) { process(line, s); }) {}

  void onPlatform(const sim::SimPlatformInfo& p) override {
    poser_.onPlatform(p);
    info_->platform = p.name;
    info_->tilt_mode = p.tilt_mode;
    info_->wheel_track = p.wheel_track;
    info_->wheelbase = p.wheelbase;
    ScanFrontEndConfig fc;
    fc.assembler = config_.assembler;
    if (config_.mode_from_platform)
      fc.assembler.mode = p.tilt_mode == "fixed" ? "fixed" : "nodding";
    front_.reset(new ScanFrontEnd(fc));
    if (config_.on_platform) config_.on_platform(p);
  }
  void onImu(const sim::SimImu& m) override {
    if (config_.on_imu) config_.on_imu(m);
  }
  void onOdom(const sim::SimOdom& o) override {
    if (config_.on_odom) config_.on_odom(o);
    poser_.onOdom(o);
  }
  void onLocalization(const sim::SimLocalization& l) override {
    if (config_.on_localization) config_.on_localization(l);
  }
  void onJoint(const sim::SimJoint& j) override { poser_.onJoint(j); }
  void onScan(const sim::SimScan& s) override {
    poser_.onScan(s);
    ++info_->scans;
    if (info_->angle_increment == 0.0) {
      info_->angle_min = s.scan.angle_min;
      info_->angle_increment = s.scan.angle_increment;
    }
  }
  void finish() {
    poser_.finish();
    Sweep sw;
    if (front_ && front_->flush(&sw)) deliver(sw);
  }

 private:
  void process(const PosedScan& line, const sim::SimScan& s) {
    if (!front_ || done()) return;
    // A footprint across a lawn edge returns a mix of both materials: it has no single truth,
    // and scoring it as its centre's material would count the edge as the classifier's error.
    const std::vector<Material>* truth = &s.truth_material;
    if (std::find(s.truth_mixed_footprint.begin(), s.truth_mixed_footprint.end(), 1) !=
        s.truth_mixed_footprint.end()) {
      masked_ = s.truth_material;
      for (std::size_t i = 0; i < masked_.size() && i < s.truth_mixed_footprint.size(); ++i)
        if (s.truth_mixed_footprint[i] && masked_[i] != Material::None) {
          masked_[i] = Material::None;
          ++info_->returns_mixed_footprint;
        }
      truth = &masked_;
    }
    truth_.add(s.scan.stamp, *truth, s.scan.ranges);
    if (front_->addScan(line, &sweep_)) deliver(sweep_);
  }
  void deliver(const Sweep& sw) {
    if (!truth_.match(sw, &truth_points_)) {
      ++info_->sweeps_misaligned;
      return;
    }
    ++info_->sweeps;
    if (cb_) cb_(sw, truth_points_);
  }
  bool done() const { return config_.max_sweeps > 0 && info_->sweeps >= config_.max_sweeps; }

  SimSweepConfig config_;
  SimSweepCallback cb_;
  SimSweepInfo* info_;
  SimScanPoser poser_;
  std::unique_ptr<ScanFrontEnd> front_;
  TruthRows truth_;
  Sweep sweep_;
  std::vector<Material> truth_points_;
  std::vector<Material> masked_;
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
  sc.platform = config.platform;
  sc.duration = config.duration;
  sc.canopy_file = config.canopy_file;
  sc.sensor_file = config.sensor_file;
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
