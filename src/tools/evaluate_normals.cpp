// evaluate_normals: accuracy of the SweepAssembler's normals and incidence angles against the
// simulator's ground truth. Runs scenario `test` (--seed N) in memory, feeds the assembler
// exactly what tf would give the nodelet (drifting planar odometry, static mount, tilt joint),
// and compares per point:
//   - the incidence angle with SimScan::truth_incidence (what the classifier consumes);
//   - the 3D normal with the true surface normal, found by re-casting the beam in the true
//     world from the true pose (points whose re-cast range differs by > 3 cm are skipped). The
//     re-cast sees the grass canopy as its envelope (the surface whose normal the assembler
//     estimates): a canopy return may lie behind it by its blade depth, never in front.
// Flat ground = paved materials (asphalt, tiles, paint) where the height field is level
// (normal within 1 deg of vertical). Nothing is trained, so there is no training seed.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "tool_args.hpp"
#include "vegetation_nav/core/datasets/sim_scan_poser.hpp"
#include "vegetation_nav/core/sweep/normals.hpp"
#include "vegetation_nav/core/sweep/scan_front_end.hpp"
#include "vegetation_nav/core/sim/simulator.hpp"
#include "vegetation_nav/core/sweep/sweep_assembler.hpp"

using namespace vegetation_nav;

namespace {

constexpr double kDeg = M_PI / 180.0;

void usage() {
  std::fprintf(stderr,
               "usage: evaluate_normals [--seed N] [--scenario test] [--duration S]\n"
               "                        [--platform NAME] [--half-window-beams K]\n"
               "                        [--half-window-scans K] [--scan-stride S]\n"
               "                        [--no-beam-interpolation] [--canopy FILE]\n"
               "                        [--max-residual M] [--max-residual-far M]\n");
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

double yawOf(const Eigen::Isometry3d& t) { return std::atan2(t.linear()(1, 0), t.linear()(0, 0)); }

bool isPaved(Material m) {
  return m == Material::Asphalt || m == Material::ConcreteTile || m == Material::Paint;
}

/// A posed line and the simulator's scan (with its truth), kept until its sweep is evaluated.
struct Line {
  PosedScan posed;
  sim::SimScan scan;
};

struct Evaluator : public sim::SimSink {
  Evaluator(const sim::Simulator& sim, const ScanFrontEndConfig& config, bool interpolate)
      : sim_(sim),
        config_(config),
        front_(config),
        interpolate_(interpolate),
        poser_([this](const PosedScan& p, const sim::SimScan& s) { onPosed(p, s); }) {}

  void onPlatform(const sim::SimPlatformInfo& p) override { poser_.onPlatform(p); }
  void onScan(const sim::SimScan& s) override { poser_.onScan(s); }
  void onLocalization(const sim::SimLocalization& l) override {
    loc_.push_back(l);
    evaluateReady(false);
  }
  void onJoint(const sim::SimJoint& j) override {
    joints_.push_back(j);
    poser_.onJoint(j);
  }
  void onOdom(const sim::SimOdom& o) override {
    odom_all_.push_back(o);
    poser_.onOdom(o);
  }
  double odomYawAt(double t) const {
    auto it = std::lower_bound(odom_all_.begin(), odom_all_.end(), t,
                               [](const sim::SimOdom& o, double v) { return o.stamp < v; });
    if (it == odom_all_.end()) return yawOf(odom_all_.back().odom_T_base);
    if (it == odom_all_.begin()) return yawOf(it->odom_T_base);
    const auto& a = *(it - 1);
    const double f = (t - a.stamp) / (it->stamp - a.stamp);
    return yawOf(interpolatePose(a.odom_T_base, it->odom_T_base, f));
  }

  void done() {
    poser_.finish();
    Sweep sweep;
    if (front_.flush(&sweep)) take(sweep);
    evaluateReady(true);
  }

  void onPosed(const PosedScan& p, const sim::SimScan& s) {
    Line line{p, s};
    line.posed.have_end = interpolate_;
    Sweep sweep;
    const bool done = front_.addScan(line.posed, &sweep);
    lines_[s.scan.stamp] = std::move(line);
    if (done) take(sweep);
  }

  void take(const Sweep& sweep) {
    // The sweep's lines by their stamps; older lines (of discarded sweeps) are dropped.
    Pending p;
    p.sweep = sweep;
    for (const SweepRow& row : sweep.rows) {
      auto it = lines_.find(row.stamp);
      if (it == lines_.end()) return;  // cannot happen: every accepted line was kept
      p.lines.push_back(it->second);
    }
    lines_.erase(lines_.begin(), lines_.upper_bound(sweep.rows.back().stamp));
    queue_.push_back(std::move(p));
    evaluateReady(false);
  }

  struct Pending {
    Sweep sweep;
    std::vector<Line> lines;
  };

  Eigen::Isometry3d trueBaseAt(double t) const {
    if (t <= loc_.front().stamp) return loc_.front().map_T_base_true;
    auto it = std::lower_bound(loc_.begin(), loc_.end(), t,
                               [](const sim::SimLocalization& l, double v) { return l.stamp < v; });
    if (it == loc_.end()) return loc_.back().map_T_base_true;
    const auto& b = *it;
    const auto& a = *(it - 1);
    return interpolatePose(a.map_T_base_true, b.map_T_base_true,
                                  (t - a.stamp) / (b.stamp - a.stamp));
  }
  double tiltAt(double t) const {
    auto it = std::lower_bound(joints_.begin(), joints_.end(), t,
                               [](const sim::SimJoint& j, double v) { return j.stamp < v; });
    if (it == joints_.begin()) return joints_.front().tilt;
    if (it == joints_.end()) return joints_.back().tilt;
    const auto& a = *(it - 1);
    return a.tilt + (t - a.stamp) / (it->stamp - a.stamp) * (it->tilt - a.tilt);
  }

  void evaluateReady(bool all) {
    while (!queue_.empty() && !loc_.empty()) {
      const Pending& p = queue_.front();
      const double t_last = p.lines.back().scan.scan.stamp + 0.02;
      if (!all && (loc_.back().stamp < t_last || joints_.back().stamp < t_last)) return;
      evaluate(p);
      queue_.pop_front();
    }
  }

  void evaluate(const Pending& p) {
    const Sweep& s = p.sweep;
    ++sweeps;
    std::vector<Eigen::Vector3f> origins(s.scans), axes(s.scans), normals;
    for (uint32_t i = 0; i < s.scans; ++i) {
      origins[i] = p.lines[i].posed.fixed_T_laser_begin.translation().cast<float>();
      axes[i] = p.lines[i].posed.fixed_T_laser_begin.linear().col(2).cast<float>();
    }
    estimateNormals(s, origins, axes, config_.assembler.normals, &normals);
    if (!envelope_) {
      envelope_ = std::make_unique<sim::World>(sim_.world());
      sim::CanopyConfig opaque = envelope_->canopy();
      opaque.volume = false;
      envelope_->setCanopy(opaque);
    }
    const sim::World& world = *envelope_;
    const bool turbid = sim_.world().canopy().volume;
    const Eigen::Isometry3d& base_T_tilt = poser_.baseTtilt();
    for (uint32_t i = 0; i < s.scans; ++i) {
      const sim::SimScan& truth = p.lines[i].scan;
      const double ts = truth.scan.stamp;
      // Odom and map differ by the (true) odometry drift, a rotation about z.
      const double dyaw = yawOf(trueBaseAt(ts)) - odomYawAt(ts);
      const Eigen::Matrix3d map_R_odom =
          Eigen::AngleAxisd(dyaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      for (uint32_t b = 0; b < s.beams; ++b) {
        const SweepPoint& q = s.at(i, b);
        if (!q.valid()) continue;
        const float ti = truth.truth_incidence[b];
        if (std::isnan(ti)) continue;
        ++points_with_truth;
        const Material m = truth.truth_material[b];
        if (std::isnan(q.incidence)) {
          ++points_without_estimate;
          continue;
        }
        const double inc_err = std::fabs(q.incidence - ti) / kDeg;
        // True normal: the same beam re-cast in the true world at its own time.
        const double tb = ts + b * truth.scan.time_increment;
        const Eigen::Isometry3d map_T_laser =
            trueBaseAt(tb) * base_T_tilt * sim::tiltToLaser(tiltAt(tb));
        const double a = truth.scan.angle_min + b * truth.scan.angle_increment;
        const Eigen::Vector3d dir =
            map_T_laser.linear() * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
        double range = 0;
        Eigen::Vector3d n_true;
        Material hit_m;
        const bool hit =
            world.raycast(map_T_laser.translation(), dir, 100.0, &range, &n_true, &hit_m);
        // a canopy return lies up to its blade depth behind the envelope
        const double behind = truth.truth_range[b] - range;
        const bool same_surface =
            hit && behind > -0.03 &&
            behind < 0.03 + (turbid && isVegetation(m) && hit_m == m ? kMaxBladeDepth : 0.0);
        double n_err = std::nan("");
        if (same_surface) {
          const Eigen::Vector3d n_est = map_R_odom * normals[i * s.beams + b].cast<double>();
          n_err = std::acos(std::min(1.0, std::fabs(n_est.dot(n_true)))) / kDeg;
        }
        inc_scene.push_back(inc_err);
        if (same_surface) normal_scene.push_back(n_err);
        const Eigen::Vector3d pm = map_T_laser.translation() + truth.truth_range[b] * dir;
        const bool flat = isPaved(m) && world.normalAt(pm.x(), pm.y()).z() > std::cos(1 * kDeg);
        if (flat) {
          inc_flat.push_back(inc_err);
          if (same_surface) normal_flat.push_back(n_err);
        }
        if (isVegetation(m)) inc_veg.push_back(inc_err);
      }
    }
  }

  static constexpr double kMaxBladeDepth = 0.5;  ///< [m] along the beam, grazing 10 cm canopy

  const sim::Simulator& sim_;
  std::unique_ptr<sim::World> envelope_;  ///< the true world, canopy opaque
  ScanFrontEndConfig config_;
  ScanFrontEnd front_;
  bool interpolate_;
  SimScanPoser poser_;
  std::map<double, Line> lines_;  ///< by stamp, until their sweep is evaluated
  std::deque<Pending> queue_;
  std::vector<sim::SimLocalization> loc_;
  std::vector<sim::SimJoint> joints_;
  std::vector<sim::SimOdom> odom_all_;
  uint64_t sweeps = 0, points_with_truth = 0, points_without_estimate = 0;
  std::vector<double> inc_scene, inc_flat, inc_veg, normal_scene, normal_flat;
};

}  // namespace

int main(int argc, char** argv) {
  sim::SimConfig sim_config;
  sim_config.scenario = "test";
  ScanFrontEndConfig config;
  bool interpolate = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] { return vegetation_nav::tools::argValue(argc, argv, &i, a); };
    if (a == "--seed")
      sim_config.seed = vegetation_nav::tools::argUint(next());
    else if (a == "--scenario")
      sim_config.scenario = next();
    else if (a == "--duration")
      sim_config.duration = vegetation_nav::tools::argDouble(next());
    else if (a == "--platform")
      sim_config.platform = next();
    else if (a == "--half-window-beams")
      config.assembler.normals.half_window_beams = vegetation_nav::tools::argInt(next());
    else if (a == "--half-window-scans")
      config.assembler.normals.half_window_scans = vegetation_nav::tools::argInt(next());
    else if (a == "--scan-stride")
      config.assembler.normals.scan_stride = vegetation_nav::tools::argInt(next());
    else if (a == "--no-beam-interpolation")
      interpolate = false;
    else if (a == "--canopy")
      sim_config.canopy_file = next();
    else if (a == "--max-residual")
      config.assembler.normals.max_residual = vegetation_nav::tools::argDouble(next());
    else if (a == "--max-residual-far")
      config.assembler.normals.max_residual_far = vegetation_nav::tools::argDouble(next());
    else if (a == "-h" || a == "--help") {
      usage();
      return 0;
    } else {
      std::fprintf(stderr, "evaluate_normals: unknown argument '%s'\n", a.c_str());
      usage();
      return 2;
    }
  }
  sim::Simulator sim(sim_config);
  std::string err;
  if (!sim.init(&err)) {
    std::fprintf(stderr, "evaluate_normals: %s\n", err.c_str());
    return 1;
  }
  const sim::PlatformConfig& platform = sim.platform();
  config.assembler.mode = platform.tilt_mode;
  std::string why;
  if (!config.validate(&why)) {
    std::fprintf(stderr, "evaluate_normals: %s\n", why.c_str());
    return 1;
  }
  Evaluator eval(sim, config, interpolate);
  const auto t0 = std::chrono::steady_clock::now();
  if (!sim.run(eval, nullptr, &err)) {
    std::fprintf(stderr, "evaluate_normals: simulation failed: %s\n", err.c_str());
    return 1;
  }
  eval.done();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto& st = eval.front_.assembler().stats();
  std::printf("scenario: %s\nseed: %llu\nplatform: %s\nmode: %s\n", sim_config.scenario.c_str(),
              static_cast<unsigned long long>(sim_config.seed), platform.name.c_str(),
              config.assembler.mode.c_str());
  std::printf("beam_interpolation: %s\n", interpolate ? "true" : "false");
  std::printf("sweeps: %llu\n", static_cast<unsigned long long>(eval.sweeps));
  std::printf("points_with_truth: %llu\n", static_cast<unsigned long long>(eval.points_with_truth));
  std::printf("points_flat: %zu\npoints_scene: %zu\n", eval.inc_flat.size(), eval.inc_scene.size());
  std::printf("normal_coverage: %.4f\n",
              eval.points_with_truth
                  ? 1.0 - static_cast<double>(eval.points_without_estimate) / eval.points_with_truth
                  : 0.0);
  std::printf("normal_error_median_flat_deg: %.3f\n", quantile(eval.normal_flat, 0.5));
  std::printf("normal_error_median_scene_deg: %.3f\n", quantile(eval.normal_scene, 0.5));
  std::printf("normal_error_p90_scene_deg: %.3f\n", quantile(eval.normal_scene, 0.9));
  std::printf("incidence_error_median_flat_deg: %.3f\n", quantile(eval.inc_flat, 0.5));
  std::printf("incidence_error_median_scene_deg: %.3f\n", quantile(eval.inc_scene, 0.5));
  std::printf("incidence_error_p90_scene_deg: %.3f\n", quantile(eval.inc_scene, 0.9));
  std::printf("incidence_error_median_vegetation_deg: %.3f\n", quantile(eval.inc_veg, 0.5));
  std::printf("normal_points_recast: %zu\n", eval.normal_scene.size());
  std::printf("scan_stride_last_sweep: %d\n", st.normals.scan_stride_used);
  std::printf("normals_estimated: %llu\nnormals_rough: %llu\n",
              static_cast<unsigned long long>(st.normals.estimated),
              static_cast<unsigned long long>(st.normals.rough));
  std::printf("beams_invalid: %llu\nbeams_out_of_range: %llu\n",
              static_cast<unsigned long long>(st.beams_invalid),
              static_cast<unsigned long long>(st.beams_out_of_range));
  std::printf("wall_time_s: %.1f\n", wall);
  return 0;
}
