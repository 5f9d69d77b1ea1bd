#include "vegetation_nav/core/datasets/vibration_dataset.hpp"

#include <algorithm>
#include <cmath>
#include <deque>

#include "vegetation_nav/core/sim/material.hpp"
#include "vegetation_nav/core/sim/simulator.hpp"

namespace vegetation_nav {

namespace {

class DatasetSink : public sim::SimSink {
 public:
  DatasetSink(const VibrationFeatureConfig& f, std::uint64_t seed, VibrationDataset* out)
      : stream_(f), seed_(seed), out_(out) {
    cb_ = [this](const VibrationWindow& w, const std::vector<double>& x) { onWindow(w, x); };
  }
  void onImu(const sim::SimImu& m) override {
    stream_.addImu(toImuSample(m), cb_);
  }
  void onOdom(const sim::SimOdom& o) override {
    VibrationOdomSample s;
    s.stamp = o.stamp;
    s.v = o.v;
    s.w = o.w;
    stream_.addOdom(s, cb_);
  }
  void onTruthTerrain(double stamp, Material m) override {
    truth_.push_back({stamp, isVegetation(m) ? 1 : isStreet(m) ? 0 : -1});
  }
  void finish() {
    // Truth for the last windows may arrive after them (same stamp): decide the rest now.
    stream_.flush(cb_);
    decideWaiting(true);
  }

 private:
  void onWindow(const VibrationWindow& w, const std::vector<double>& x) {
    waiting_.push_back({w.t_begin, w.t_end, std::fabs(w.v_t), x});
    decideWaiting(false);
  }
  void decideWaiting(bool all) {
    while (!waiting_.empty()) {
      const Pending& p = waiting_.front();
      if (!all && (truth_.empty() || truth_.back().first < p.t1)) break;
      int cls = -2;
      for (const auto& t : truth_) {
        if (t.first < p.t0 - 1e-9 || t.first > p.t1 + 1e-9) continue;
        if (cls == -2) cls = t.second;
        else if (cls != t.second) cls = -1;
      }
      if (cls < 0) {
        ++out_->mixed;
      } else {
        out_->X.push_back(p.x);
        out_->y.push_back(cls);
        out_->speed.push_back(p.speed);
        out_->seed.push_back(seed_);
      }
      waiting_.pop_front();
    }
    const double keep = waiting_.empty() ? (truth_.empty() ? 0.0 : truth_.back().first - 60.0)
                                         : waiting_.front().t0 - 1.0;
    while (!truth_.empty() && truth_.front().first < keep) truth_.pop_front();
  }
  struct Pending {
    double t0, t1, speed;
    std::vector<double> x;
  };
  VibrationFeatureStream stream_;
  VibrationFeatureStream::Callback cb_;
  std::uint64_t seed_;
  VibrationDataset* out_;
  std::deque<std::pair<double, int>> truth_;
  std::deque<Pending> waiting_;

 public:
  const VibrationStreamStats& stats() const { return stream_.stats(); }
};

}  // namespace

bool simulateVibrationDataset(const std::string& scenario, std::uint64_t seed,
                              const VibrationFeatureConfig& features, VibrationDataset* out,
                              const std::function<void(double, double)>& progress,
                              std::string* err, const std::string& platform) {
  if (!features.validate(err)) return false;
  sim::SimConfig cfg;
  cfg.scenario = scenario;
  cfg.seed = seed;
  cfg.platform = platform;
  cfg.laser = false;
  sim::Simulator simulator(cfg);
  DatasetSink sink(features, seed, out);
  if (!simulator.run(sink, progress, err)) return false;
  sink.finish();
  const VibrationStreamStats& s = sink.stats();
  VibrationStreamStats& t = out->stats;
  t.imu_samples += s.imu_samples;
  t.odom_samples += s.odom_samples;
  t.nan_samples += s.nan_samples;
  t.gaps += s.gaps;
  t.out_of_order += s.out_of_order;
  t.odom_rejected += s.odom_rejected;
  t.windows_complete += s.windows_complete;
  t.windows_broken += s.windows_broken;
  t.windows_no_odom += s.windows_no_odom;
  t.windows_slow += s.windows_slow;
  return true;
}

}  // namespace vegetation_nav
