// evaluate_navigation: the paper's Sec. VI-D / Fig. 8 experiment headless, in closed loop, as
// fast as the CPU allows. The Powerbot starts with no map; the goal is 80 m ahead and the
// shortest obstacle-free path crosses a lawn (scenario `navigation` of --seed). Every stage is
// the core class its nodelet constructs:
//   LiveSimulator -> SimScanPoser (tf in memory) -> ScanFrontEnd (SweepAssembler)
//   -> RemissionClassifier -> VegetationMap (eq. 12) -> cost layer -> CostGrid::fromOccupancy
//   (extended by unknown cells to hold the goal: optimistic exploration)
//   -> Replanner (GlobalPlanner: OMPL + grid fallback) -> PathFollower -> cmd_vel -> LiveSimulator.
// The robot's pose for planning and following is what tf would give (localization map -> odom
// times wheel odometry), never the truth. The truth only scores the run: the driven path's
// length and its share over grass, against the shortest path with vegetation ignored. Then the
// same run with vegetation weight 0 (the foil, figures prefixed foil_), which must cross the lawn.
//
// Timing: the simulation pauses while the map is fused and the planner solves (the nodelets run
// them concurrently with the robot), so a solve is instantaneous in sim time; the OMPL budget
// (time_budget_s, wall time) and the map/plan cadences (--map-period, replan_period_s) are the
// nodelets'.
//
// Settings: the nodelets' defaults (config/*.yaml). The map measures the lawn's 12 cm kerb from
// the point heights (sub-voxel column heights, docs/map.md), not from voxel centres (a 0.1 or
// 0.2 m step, a face column >= 0.25 m), so the kerb is drivable (max_step 0.15) and the foil
// can cross the lawn; only the vegetation cost keeps the weighted run on the street, with the
// planner's unknown_vegetation_reach_m carrying a seen lawn edge into the unseen (the fixed
// laser sees ~2 m ahead). Every sweep line is mapped with map -> odom at its own stamp, once
// the localization covers the sweep's last line (as the nodelet's tf wait queue holds a
// cloud): odom is planar, and the attitude a kerb gives the robot changes within a sweep.
// Lines whose map -> odom tilts faster than --max-attitude-rate (a wheel on a kerb between two
// 10 Hz localization samples) are not mapped.
//
// The remission model (never trained on the navigation world): by default the navigation
// robot's own self-supervised model (the Powerbot's; vibration classifier on `vibration` seeds
// N+200, N+201, its labels on `training` drives N+100, N+101, both driven by that platform; the
// paper's Sec. V chain, no simulator truth in the labels); --train-platform pioneer2at trains
// the Pioneer's as evaluate_map --model-from pioneer does (its coverage in range x incidence
// leaves half of the Powerbot's points unclassified); or --model PREFIX.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "tool_args.hpp"
#include "vegetation_nav/core/datasets/pose_history.hpp"
#include "vegetation_nav/core/datasets/remission_model.hpp"
#include "vegetation_nav/core/datasets/sim_scan_poser.hpp"
#include "vegetation_nav/core/evaluation/driven_path.hpp"
#include "vegetation_nav/core/map/grid_files.hpp"
#include "vegetation_nav/core/map/vegetation_map.hpp"
#include "vegetation_nav/core/planning/grid_planner.hpp"
#include "vegetation_nav/core/planning/path_follower.hpp"
#include "vegetation_nav/core/planning/replanner.hpp"
#include "vegetation_nav/core/planning/truth_cost_grid.hpp"
#include "vegetation_nav/core/remission/remission_classifier.hpp"
#include "vegetation_nav/core/sim/live_simulator.hpp"
#include "vegetation_nav/core/sim/scenarios.hpp"
#include "vegetation_nav/core/sweep/scan_front_end.hpp"

using namespace vegetation_nav;
using namespace vegetation_nav::planning;
namespace tools = vegetation_nav::tools;

namespace {

double wallNow() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void usage(FILE* f) {
  std::fprintf(
      f,
      "usage: evaluate_navigation [--seed N] [options]\n"
      "  --seed N              navigation world (default 1)\n"
      "  --model PREFIX        remission model; default: train a self-supervised model on\n"
      "                        --train-seeds / --vibration-seeds\n"
      "  --train-seeds A,B     training-scenario drives labelled by vibration (default N+100,N+101)\n"
      "  --vibration-seeds A,B vibration tracks for the IMU classifier (default N+200,N+201)\n"
      "  --train-platform P    the robot of those tracks and drives (default: the navigation\n"
      "                        robot's, powerbot; pioneer2at = the paper's learning robot)\n"
      "  --save-model PREFIX   write the trained model\n"
      "  --weight W            vegetation weight of the run (default: the planner's, 10)\n"
      "  --no-foil             skip the foil run (vegetation weight 0)\n"
      "  --time-limit S        [s] sim time per run (default 400)\n"
      "  --map-period S        [s] sim time between cost grids handed to the planner\n"
      "                        (default 1: the VegetationMap nodelet's publish_period_s)\n"
      "  --window-margin M     [m] unknown cells around map, start and goal (default 15)\n"
      "  --goal-tolerance M    [m] reached = the true pose this close to the goal (default 1)\n"
      "  --set NAME=VALUE      global_planner/..., path_follower/..., vegetation_map/...,\n"
      "                        sweep_assembler/..., remission_classifier/...\n"
      "  --config FILE         the same as a key: value file\n"
      "  --canopy FILE         grass canopy of every simulated world\n"
      "                        (config/sim_canopy_opaque.yaml: opaque top)\n"
      "  --threads N           SVM training threads (default 2)\n"
      "  --max-attitude-rate R [deg/s] do not map scan lines while map -> odom tilts faster\n"
      "                        (default 10; 0 = map all)\n"
      "  --out-dir D           write D/run_map.png and D/foil_map.png (final map and paths)\n"
      "  --snapshot-period S   [s] with --out-dir: also the map 15 m around the robot every S\n"
      "  --quiet               less progress on stderr\n");
}

std::vector<uint64_t> seedList(const std::string& v) {
  std::vector<uint64_t> out;
  std::stringstream ss(v);
  std::string tok;
  while (std::getline(ss, tok, ',')) out.push_back(tools::argUint(tok));
  return out;
}

Pose2 toPose2(const Eigen::Isometry3d& T) {
  const Eigen::Vector3d x = T.linear().col(0);
  return {T.translation().x(), T.translation().y(), std::atan2(x.y(), x.x())};
}

/// The perception half of the pipeline on the simulator's streams, as the nodelets see them:
/// scans posed from odometry and the tilt joint (SimScanPoser: tf in memory), sweeps from the
/// ScanFrontEnd, classified and inserted into the map in the map frame (localization map ->
/// odom interpolated at each line's stamp, as tf would, once it covers the sweep). Runs on the
/// simulator's thread inside runUntil().
class PerceptionSink : public sim::SimSink {
 public:
  PerceptionSink(const ScanFrontEndConfig& front, const RemissionClassifier& clf, VegetationMap& map,
                 double max_attitude_rate_deg_s)
      : max_attitude_rate_(max_attitude_rate_deg_s),
        front_config_(front),
        clf_(clf),
        map_(map),
        poser_([this](const PosedScan& line, const sim::SimScan&) { addLine(line); }) {}

  void onPlatform(const sim::SimPlatformInfo& p) override {
    poser_.onPlatform(p);
    ScanFrontEndConfig fc = front_config_;
    fc.assembler.mode = p.tilt_mode == "fixed" ? "fixed" : "nodding";
    front_.reset(new ScanFrontEnd(fc));
  }
  void onOdom(const sim::SimOdom& o) override {
    poser_.onOdom(o);
    odom_ = o;
    have_odom_ = true;
  }
  void onJoint(const sim::SimJoint& j) override { poser_.onJoint(j); }
  void onScan(const sim::SimScan& s) override { poser_.onScan(s); }
  void onLocalization(const sim::SimLocalization& l) override {
    loc_.add(l.stamp, l.map_T_odom);
    drainPending();
  }

  /// map <- base_link now (latest localization times latest odometry), as a tf lookup at the
  /// latest time gives it.
  bool robotPose(Pose2* out) const {
    if (!have_odom_ || loc_.empty()) return false;
    *out = toPose2(loc_.newest() * odom_.odom_T_base);
    return true;
  }
  uint64_t sweeps() const { return sweeps_; }
  uint64_t linesGated() const { return lines_gated_; }
  bool takeChanged() {
    const bool c = changed_;
    changed_ = false;
    return c;
  }
  const RemissionStats& remissionStats() const { return rstats_; }
  double mapSeconds() const { return map_s_; }

 private:
  Sweep mapped_;  ///< the sweep in the map frame, line by line

  void addLine(const PosedScan& line) {
    if (front_ && front_->addScan(line, &sweep_)) {
      pending_.push_back(sweep_);
      drainPending();
    }
  }
  /// A sweep waits until map -> odom covers its last line, as the nodelet's tf wait queue
  /// holds it: the newest localization sample is up to 0.1 s old, and posing the last lines
  /// with it while a wheel climbs a kerb lifted whole lines by ~0.2 m (phantom walls).
  void drainPending() {
    while (!pending_.empty()) {
      const Sweep& sw = pending_.front();
      const double last = sw.rows.empty() ? sw.stamp_end : std::max(sw.stamp_end, sw.rows.back().stamp);
      if (loc_.empty() || loc_.newestStamp() < last) return;
      addSweep(sw);
      pending_.pop_front();
    }
  }
  bool mapTodom(double t, Eigen::Isometry3d* out, double* rate_deg_s = nullptr) const {
    PoseLookup l;
    if (!loc_.lookup(t, &l)) return false;  // tf would wait: not yet
    *out = l.pose;
    if (rate_deg_s) *rate_deg_s = l.attitude_rate_deg_s;
    return true;
  }
  void addSweep(const Sweep& sw) {
    Eigen::Isometry3d map_T_odom;
    // drainPending() hands over only sweeps the localization covers: this cannot wait
    if (!mapTodom(0.5 * (sw.stamp_begin + sw.stamp_end), &map_T_odom)) return;
    const double t0 = wallNow();
    clf_.classify(sw, &p_, &rstats_);
    // odom is planar (wheel odometry): the robot's height, pitch and roll live in map -> odom,
    // which changes within a 1 s sweep when a wheel climbs a kerb. One transform at the middle
    // stamp puts the lines before and after it up to pitch x range too high or low (phantom
    // steps around the robot); each line is therefore posed at its own stamp.
    const bool organized = sw.beams > 0 && sw.rows.size() == sw.scans &&
                           static_cast<std::size_t>(sw.scans) * sw.beams == sw.points.size();
    if (organized) {
      mapped_ = sw;
      mapped_.frame_id = "map";
      for (uint32_t r = 0; r < sw.scans; ++r) {
        Eigen::Isometry3d T;
        double rate = 0.0;
        if (!mapTodom(sw.rows[r].stamp, &T, &rate)) T = map_T_odom;
        // A wheel on a kerb tilts the robot within one localization period: the line's
        // interpolated attitude is then off by degrees, its far points by decimetres.
        const bool gated = max_attitude_rate_ > 0 && rate > max_attitude_rate_;
        if (gated) ++lines_gated_;
        const Eigen::Vector3f o = (T * Eigen::Vector3d(sw.rows[r].origin[0], sw.rows[r].origin[1],
                                                       sw.rows[r].origin[2])).cast<float>();
        for (int i = 0; i < 3; ++i) mapped_.rows[r].origin[i] = o[i];
        for (uint32_t b = 0; b < sw.beams; ++b) {
          SweepPoint& q = mapped_.at(r, b);
          if (gated) q.x = q.y = q.z = std::numeric_limits<float>::quiet_NaN();
          if (!std::isfinite(q.x)) continue;
          const Eigen::Vector3d m = T * Eigen::Vector3d(q.x, q.y, q.z);
          q.x = static_cast<float>(m.x());
          q.y = static_cast<float>(m.y());
          q.z = static_cast<float>(m.z());
        }
      }
    }
    if (organized ? map_.insertSweep(mapped_, p_, Eigen::Isometry3d::Identity())
                  : map_.insertSweep(sw, p_, map_T_odom)) {
      map_.updateLayers();
      changed_ = true;
      ++sweeps_;
    }
    map_s_ += wallNow() - t0;
  }

  double max_attitude_rate_;
  uint64_t lines_gated_ = 0;
  ScanFrontEndConfig front_config_;
  const RemissionClassifier& clf_;
  VegetationMap& map_;
  SimScanPoser poser_;
  std::unique_ptr<ScanFrontEnd> front_;
  Sweep sweep_;
  std::deque<Sweep> pending_;  ///< sweeps waiting for localization past their last line
  std::vector<float> p_;
  RemissionStats rstats_;
  PoseHistory loc_;  ///< map -> odom
  sim::SimOdom odom_;
  bool have_odom_ = false, changed_ = false;
  uint64_t sweeps_ = 0;
  double map_s_ = 0.0;
};

struct RunOptions {
  uint64_t seed = 1;
  std::string canopy_file;  ///< grass canopy of the simulated worlds; empty = built-in
  ScanFrontEndConfig front;
  VegetationMapConfig map;
  ReplannerConfig replanner;
  PathFollowerConfig follower;
  double time_limit_s = 400.0;
  double map_period_s = 1.0;
  double window_margin_m = 15.0;
  double goal_tolerance_m = 1.0;
  /// [deg/s] scan lines whose map -> odom attitude changes faster are not mapped (0 = all)
  double max_attitude_rate_deg_s = 10.0;
  double control_dt_s = 0.05;  ///< the follower nodelet's control_rate_hz 20
  bool quiet = false;
  /// non-empty: each run writes <out_dir>/<file_tag>_map.png (the final vegetation layer,
  /// obstacles dark, the driven path red, the last plan yellow)
  std::string out_dir, file_tag = "run";
  /// [s] with out_dir: also <file_tag>_t<sim s>.png every this often, 30 m around the robot
  double snapshot_period_s = 0.0;
};

/// `g` cut to the cells within `r` of (x, y) (its fill outside it): snapshots around the robot.
Grid2D<int8_t> around(const Grid2D<int8_t>& g, double x, double y, double r) {
  const double res = g.resolution();
  const int n = static_cast<int>(std::ceil(2 * r / res));
  Grid2D<int8_t> out = g;
  out.reshape(static_cast<int>(std::floor((x - r - g.originX()) / res)),
              static_cast<int>(std::floor((y - r - g.originY()) / res)), n, n);
  return out;
}

void writeMapPicture(const std::string& png, const Grid2D<int8_t>& veg, const Grid2D<int8_t>& cost,
                     int scale, const std::vector<std::pair<double, double>>& plan,
                     const std::vector<std::pair<double, double>>& driven) {
  Image img = vegetationPicture(veg, cost, scale);
  const uint8_t red[3] = {220, 30, 30}, yellow[3] = {250, 210, 0};
  drawPath(&img, veg, scale, plan, yellow, 1);
  drawPath(&img, veg, scale, driven, red, 2);
  std::string why;
  if (!writePng(png, img, &why))
    std::fprintf(stderr, "evaluate_navigation: cannot write %s: %s\n", png.c_str(), why.c_str());
}

struct RunResult {
  bool reached = false;
  DrivenPathScore driven;
  double final_distance_m = 0.0;
  double sim_s = 0.0, wall_s = 0.0, map_wall_s = 0.0, plan_wall_s = 0.0, field_wall_s = 0.0;
  uint64_t lines_gated = 0;
  uint64_t sweeps = 0, maps = 0, plans = 0, path_changes = 0, failures = 0;
  ReplannerStats replanner;
  RemissionStats remission;
  uint64_t ompl_solutions = 0, grid_fallbacks = 0, blocked_commands = 0;
  std::string end;  ///< why the run ended
};

bool runClosedLoop(const RunOptions& opt, const RemissionClassifier& clf, const std::string& label,
                   RunResult* r, std::string* err) {
  const double w0 = wallNow();
  sim::SimConfig sc;
  sc.scenario = "navigation";
  sc.seed = opt.seed;
  sc.canopy_file = opt.canopy_file;
  VegetationMap map(opt.map);
  PerceptionSink sink(opt.front, clf, map, opt.max_attitude_rate_deg_s);
  sim::LiveSimulator live(sc, sink);
  if (!live.init(err)) return false;
  if (!live.scenario().has_goal) {
    *err = "the navigation scenario has no goal";
    return false;
  }
  const sim::Waypoint& s0 = live.path().front();
  const Pose2 goal{live.scenario().goal_x, live.scenario().goal_y, 0.0};
  Replanner replanner(opt.replanner);
  PathFollower follower(opt.follower);
  replanner.setGoal(goal);
  DrivenPath driven;
  std::vector<std::pair<double, double>> driven_xy, last_plan;
  CostGrid grid;  // the planner's current grid (also the follower's stop check)
  bool have_grid = false;
  double next_map = 0.0, next_snapshot = 0.0, last_progress_t = 0.0, last_report = -1e9;
  Eigen::Vector2d last_progress_xy(s0.x, s0.y);
  FollowState last_state = FollowState::Idle;
  std::string last_status;
  const double dt = opt.control_dt_s;
  for (double t = dt;; t += dt) {
    if (!live.runUntil(t)) {
      *err = "simulator: " + live.error();
      return false;
    }
    const sim::LiveState truth = live.truth();
    driven.add(truth.x, truth.y);
    if (!opt.out_dir.empty()) driven_xy.emplace_back(truth.x, truth.y);
    Pose2 robot;
    const bool have_pose = sink.robotPose(&robot);
    // the VegetationMap nodelet publishes its cost grid every publish_period_s
    if (t >= next_map) {
      next_map = t + opt.map_period_s;
      if (sink.takeChanged() && have_pose) {
        const double f0 = wallNow();
        const Grid2D<int8_t>& c = map.layers().cost;
        CostGrid g;
        std::string why;
        if (!c.empty() && CostGrid::fromOccupancy(c.originX(), c.originY(), c.resolution(),
                                                  c.sizeX(), c.sizeY(), c.data(), &g, &why,
                                                  opt.map.vegetation_cost_max)) {
          const double m = opt.window_margin_m;
          grid = g.extendedTo(std::min({robot.x, goal.x, g.origin_x}) - m,
                              std::min({robot.y, goal.y, g.origin_y}) - m,
                              std::max({robot.x, goal.x, g.maxX()}) + m,
                              std::max({robot.y, goal.y, g.maxY()}) + m);
          have_grid = true;
          auto field = std::make_shared<const CostField>(grid, opt.replanner.planner.cost);
          replanner.setField(field, &robot);
          ++r->maps;
        }
        r->field_wall_s += wallNow() - f0;
      }
    }
    if (have_pose && replanner.due(t) != ReplanReason::None) {
      const double p0 = wallNow();
      const ReplanOutcome o = replanner.plan(robot, t);
      r->plan_wall_s += wallNow() - p0;
      if (o.publish) follower.setPath(o.path);
      if (o.publish && !opt.out_dir.empty()) {
        last_plan.clear();
        for (const auto& q : o.path) last_plan.emplace_back(q.x, q.y);
      }
      if (o.path_changed && !o.path.empty()) ++r->path_changes;
      if (o.status != last_status && !opt.quiet)
        std::fprintf(stderr, "%s: t %.1f s: planner %s (%s): %s\n", label.c_str(), t,
                     o.status.c_str(), reasonName(o.reason), o.message.c_str());
      last_status = o.status;
    }
    FollowCommand k;
    if (have_pose)
      k = have_grid ? follower.compute(robot, dt, grid) : follower.compute(robot, dt);
    live.setCommand(k.v, k.w);
    if (k.state == FollowState::BlockedAhead) ++r->blocked_commands;
    if (k.state != last_state && !opt.quiet && k.state != FollowState::Following)
      std::fprintf(stderr, "%s: t %.1f s: follower %s\n", label.c_str(), t, followStateName(k.state));
    last_state = k.state;
    if (opt.snapshot_period_s > 0 && !opt.out_dir.empty() && t >= next_snapshot &&
        !map.layers().vegetation.empty()) {
      next_snapshot = t + opt.snapshot_period_s;
      char name[64];
      std::snprintf(name, sizeof name, "_t%05.1f.png", t);
      const MapLayers& L = map.layers();
      writeMapPicture(opt.out_dir + "/" + opt.file_tag + name, around(L.vegetation, truth.x, truth.y, 15),
                      around(L.cost, truth.x, truth.y, 15), 3, last_plan, driven_xy);
    }
    const double to_goal = std::hypot(truth.x - goal.x, truth.y - goal.y);
    if (t - last_report >= 10.0) {
      last_report = t;
      std::fprintf(stderr, "%s: t %5.0f s  at (%6.1f, %5.1f)  %5.1f m to go, %.0f m driven, %llu "
                   "sweeps, %llu plans, wall %.0f s\n", label.c_str(), t, truth.x, truth.y,
                   to_goal, driven.score(live.world(), 1.0).length_m,
                   static_cast<unsigned long long>(sink.sweeps()),
                   static_cast<unsigned long long>(replanner.stats().plans), wallNow() - w0);
    }
    if ((Eigen::Vector2d(truth.x, truth.y) - last_progress_xy).norm() > 0.5) {
      last_progress_xy = Eigen::Vector2d(truth.x, truth.y);
      last_progress_t = t;
    }
    const bool stopped_at_goal =
        (k.state == FollowState::GoalReached || replanner.stats().goals_reached > 0) &&
        std::abs(truth.v) < 0.02;
    if (stopped_at_goal) {
      r->end = "goal_reached";
      break;
    }
    if (t >= opt.time_limit_s) {
      r->end = "time_limit";
      break;
    }
    if (t - last_progress_t > 60.0) {
      r->end = "stuck (no progress for 60 s: planner " + last_status + ", follower " +
               followStateName(k.state) + ")";
      break;
    }
  }
  if (!opt.out_dir.empty() && !map.layers().vegetation.empty())
    writeMapPicture(opt.out_dir + "/" + opt.file_tag + "_map.png", map.layers().vegetation,
                    map.layers().cost, 2, last_plan, driven_xy);
  const sim::LiveState truth = live.truth();
  r->final_distance_m = std::hypot(truth.x - goal.x, truth.y - goal.y);
  r->reached = r->final_distance_m <= opt.goal_tolerance_m;
  r->driven = driven.score(live.world());
  r->sim_s = live.time();
  r->sweeps = sink.sweeps();
  r->lines_gated = sink.linesGated();
  r->map_wall_s = sink.mapSeconds();
  r->remission = sink.remissionStats();
  r->replanner = replanner.stats();
  r->plans = replanner.stats().plans;
  r->failures = replanner.stats().failures;
  r->ompl_solutions = replanner.plannerStats().solved_ompl;
  r->grid_fallbacks = replanner.plannerStats().solved_grid;
  r->wall_s = wallNow() - w0;
  return true;
}

void printRun(const std::string& p, const RunResult& r, double shortest) {
  std::printf("%sreached_goal: %d\n", p.c_str(), r.reached ? 1 : 0);
  std::printf("%spath_length_m: %.2f\n", p.c_str(), r.driven.length_m);
  std::printf("%slength_ratio: %.3f\n", p.c_str(), shortest > 0 ? r.driven.length_m / shortest : 0.0);
  std::printf("%sshare_on_vegetation: %.4f\n", p.c_str(), r.driven.vegetationShare());
  std::printf("%svegetation_m: %.2f\n", p.c_str(), r.driven.vegetation_m);
  // a replan = the followed path replaced by a new one after the first plan
  std::printf("%sreplans: %llu\n", p.c_str(),
              static_cast<unsigned long long>(r.path_changes > 0 ? r.path_changes - 1 : 0));
  std::printf("%splans: %llu\n", p.c_str(), static_cast<unsigned long long>(r.plans));
  std::printf("%sreplans_path_blocked: %llu\n%sreplans_path_worse: %llu\n%sreplans_periodic: %llu\n"
              "%speriodic_paths_replaced: %llu\n%splan_failures: %llu\n",
              p.c_str(), static_cast<unsigned long long>(r.replanner.replans_blocked), p.c_str(),
              static_cast<unsigned long long>(r.replanner.replans_worse), p.c_str(),
              static_cast<unsigned long long>(r.replanner.replans_periodic), p.c_str(),
              static_cast<unsigned long long>(r.replanner.paths_replaced), p.c_str(),
              static_cast<unsigned long long>(r.failures));
  std::printf("%ssolved_ompl: %llu\n%ssolved_grid_fallback: %llu\n", p.c_str(),
              static_cast<unsigned long long>(r.ompl_solutions), p.c_str(),
              static_cast<unsigned long long>(r.grid_fallbacks));
  std::printf("%sblocked_ahead_commands: %llu\n", p.c_str(),
              static_cast<unsigned long long>(r.blocked_commands));
  const RemissionStats& rs = r.remission;
  std::printf("%spoints: %llu\n%spoints_classified: %llu\n%spoints_vegetation: %llu\n"
              "%spoints_beyond_range: %llu\n%spoints_outside_box: %llu\n%spoints_uncovered: %llu\n",
              p.c_str(), (unsigned long long)rs.points, p.c_str(), (unsigned long long)rs.classified,
              p.c_str(), (unsigned long long)rs.vegetation, p.c_str(),
              (unsigned long long)rs.beyond_range, p.c_str(), (unsigned long long)rs.outside_box,
              p.c_str(), (unsigned long long)rs.uncovered);
  std::printf("%slines_gated: %llu\n", p.c_str(), static_cast<unsigned long long>(r.lines_gated));
  std::printf("%sfinal_distance_to_goal_m: %.2f\n", p.c_str(), r.final_distance_m);
  std::printf("%send: %s\n", p.c_str(), r.end.c_str());
  std::printf("%ssim_time_s: %.1f\n%ssweeps: %llu\n%scost_grids: %llu\n", p.c_str(), r.sim_s,
              p.c_str(), static_cast<unsigned long long>(r.sweeps), p.c_str(),
              static_cast<unsigned long long>(r.maps));
  std::printf("%swall_s: %.1f\n%swall_map_s: %.1f\n%swall_field_s: %.1f\n%swall_plan_s: %.1f\n",
              p.c_str(), r.wall_s, p.c_str(), r.map_wall_s, p.c_str(), r.field_wall_s, p.c_str(),
              r.plan_wall_s);
  std::printf("%srealtime_factor: %.2f\n", p.c_str(), r.wall_s > 0 ? r.sim_s / r.wall_s : 0.0);
}

}  // namespace

int main(int argc, char** argv) {
  RunOptions opt;
  std::string model_in, save_model;
  std::vector<uint64_t> train_seeds, vibration_seeds;
  std::string train_platform;  // empty = the navigation robot's
  tools::ConfigValues config_values;
  double weight = -1.0;
  bool foil = true;
  int threads = 2;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] { return tools::argValue(argc, argv, &i, a); };
    if (a == "--seed")
      opt.seed = tools::argUint(next());
    else if (a == "--model")
      model_in = next();
    else if (a == "--save-model")
      save_model = next();
    else if (a == "--train-seeds")
      train_seeds = seedList(next());
    else if (a == "--vibration-seeds")
      vibration_seeds = seedList(next());
    else if (a == "--train-platform")
      train_platform = next();
    else if (a == "--weight")
      weight = tools::argDouble(next());
    else if (a == "--no-foil")
      foil = false;
    else if (a == "--time-limit")
      opt.time_limit_s = tools::argDouble(next());
    else if (a == "--map-period")
      opt.map_period_s = tools::argDouble(next());
    else if (a == "--window-margin")
      opt.window_margin_m = tools::argDouble(next());
    else if (a == "--goal-tolerance")
      opt.goal_tolerance_m = tools::argDouble(next());
    else if (a == "--threads")
      threads = tools::argInt(next());
    else if (a == "--max-attitude-rate")
      opt.max_attitude_rate_deg_s = tools::argDouble(next());
    else if (a == "--snapshot-period")
      opt.snapshot_period_s = tools::argDouble(next());
    else if (a == "--out-dir")
      opt.out_dir = next();
    else if (a == "--canopy")
      opt.canopy_file = next();
    else if (a == "--quiet")
      opt.quiet = true;
    else if (tools::configArg(argc, argv, &i, &config_values))
      continue;
    else if (a == "-h" || a == "--help") {
      usage(stdout);
      return 0;
    } else {
      std::fprintf(stderr, "evaluate_navigation: unknown argument '%s'\n", a.c_str());
      usage(stderr);
      return 2;
    }
  }
  if (!(opt.time_limit_s > 0 && opt.map_period_s > 0 && opt.window_margin_m >= 0 &&
        opt.goal_tolerance_m > 0 && threads >= 1)) {
    std::fprintf(stderr, "evaluate_navigation: bad --time-limit/--map-period/--window-margin/"
                 "--goal-tolerance/--threads\n");
    return 2;
  }
  RemissionClassifierConfig rc;
  {
    std::string why;
    for (const auto& kv : config_values) {
      const std::string& n = kv.first;
      if (n.rfind("global_planner/", 0) != 0 && n.rfind("path_follower/", 0) != 0 &&
          n.rfind("vegetation_map/", 0) != 0 && n.rfind("sweep_assembler/", 0) != 0 &&
          n.rfind("remission_classifier/", 0) != 0) {
        std::fprintf(stderr, "evaluate_navigation: --set %s: names start with global_planner/, "
                     "path_follower/, vegetation_map/, sweep_assembler/, remission_classifier/\n",
                     n.c_str());
        return 2;
      }
    }
    if (!applyConfigValues(tools::configSection(config_values, "global_planner/"), "global_planner",
                           &opt.replanner, &why) ||
        !applyConfigValues(tools::configSection(config_values, "path_follower/"), "path_follower",
                           &opt.follower, &why) ||
        !applyConfigValues(tools::configSection(config_values, "vegetation_map/"), "vegetation_map",
                           &opt.map, &why) ||
        !applyConfigValues(tools::configSection(config_values, "sweep_assembler/"),
                           "sweep_assembler", &opt.front.assembler, &why) ||
        !applyConfigValues(tools::configSection(config_values, "remission_classifier/"),
                           "remission_classifier", &rc, &why)) {
      std::fprintf(stderr, "evaluate_navigation: %s\n", why.c_str());
      return 2;
    }
  }
  if (weight >= 0) opt.replanner.planner.cost.vegetation_weight = weight;
  if (opt.replanner.planner.seed == 0)
    opt.replanner.planner.seed = static_cast<uint32_t>(opt.seed * 1000 + 1);
  if (train_seeds.empty()) train_seeds = {opt.seed + 100, opt.seed + 101};
  if (vibration_seeds.empty()) vibration_seeds = {opt.seed + 200, opt.seed + 201};
  std::string err;
  const double t0 = wallNow();

  // The navigation world: its robot learns on its own geometry by default; the truth is
  // kept for the yardsticks below (evaluation only).
  sim::Scenario scen;
  if (!sim::buildScenario("navigation", opt.seed, 0.05, 0.0, &scen, &err)) {
    std::fprintf(stderr, "evaluate_navigation: %s\n", err.c_str());
    return 1;
  }
  if (train_platform.empty()) train_platform = scen.info.platform;

  // ------------------------------------------------------------------ the remission model
  RemissionClassifier clf(rc);
  std::string model_desc;
  if (!model_in.empty()) {
    if (!clf.load(model_in, &err)) {
      std::fprintf(stderr, "evaluate_navigation: %s\n", err.c_str());
      return 1;
    }
    model_desc = "file " + model_in;
  } else {
    SelfSupervisedRemissionConfig ssc;
    ssc.vibration_seeds = vibration_seeds;
    ssc.training_seeds = train_seeds;
    ssc.platform = train_platform;
    ssc.assembler = opt.front.assembler;
    ssc.canopy_file = opt.canopy_file;
    ssc.max_range = rc.max_range;
    ssc.threads = threads;
    RemissionTrainingSet set;
    const auto log = [](const std::string& m) { std::fprintf(stderr, "evaluate_navigation: %s\n", m.c_str()); };
    if (!selfSupervisedRemissionSet(ssc, &set, &err, log)) {
      std::fprintf(stderr, "evaluate_navigation: %s\n", err.c_str());
      return 1;
    }
    RemissionModelTrainConfig tc;
    tc.svm.threads = threads;
    tc.svm.seed = opt.seed * 7919 + 17;
    std::fprintf(stderr, "evaluate_navigation: training the remission SVM on %zu samples "
                 "(label agreement with truth %.4f)\n", set.y.size(), set.label_agreement);
    RemissionModel model;
    const auto progress = [&](const SvmGridPoint& g, std::size_t done, std::size_t total) {
      if (!opt.quiet && (done % 10 == 0 || done == total))
        std::fprintf(stderr, "  svm grid %zu/%zu (log2_l %+.0f log2_c %+.0f cv %.4f)\n", done,
                     total, g.log2_l, g.log2_c, g.cv_accuracy);
    };
    if (!trainRemissionModel(set, tc, &model, &err, progress) ||
        !clf.setModel(model.svm, &err, &model.coverage)) {
      std::fprintf(stderr, "evaluate_navigation: %s\n", err.c_str());
      return 1;
    }
    model_desc = train_platform + "_self_supervised";
    if (!save_model.empty() &&
        !model.svm->save(save_model,
                         RemissionClassifier::modelMetadata("lms291", model_desc, rc.max_range,
                                                            &model.coverage),
                         &err)) {
      std::fprintf(stderr, "evaluate_navigation: %s\n", err.c_str());
      return 1;
    }
  }
  const double t_model = wallNow() - t0;

  // ----------------------------------------------- the yardsticks on the truth (evaluation)
  double shortest = 0.0, shortest_veg = 0.0, street_optimum = 0.0;
  {
    TruthCostConfig tcc;
    CostGrid truth;
    if (!truthCostGrid(scen.world, tcc, &truth, &err)) {
      std::fprintf(stderr, "evaluate_navigation: truth cost grid: %s\n", err.c_str());
      return 1;
    }
    const Eigen::Vector2d s(scen.path.front().x, scen.path.front().y);
    const Eigen::Vector2d g(scen.info.goal_x, scen.info.goal_y);
    for (const double w : {0.0, opt.replanner.planner.cost.vegetation_weight}) {
      CostModelConfig cm = opt.replanner.planner.cost;
      cm.vegetation_weight = w;
      const CostField f(truth, cm);
      GridPlannerConfig g16;
      g16.connectivity = 16;
      const GridPlanResult gr = GridPlanner(g16).plan(f, s, g);
      if (!gr.found) {
        std::fprintf(stderr, "evaluate_navigation: no path on the truth grid: %s\n", gr.message.c_str());
        return 1;
      }
      std::vector<Eigen::Vector2d> p = gr.path;
      simplifyPath(f, opt.replanner.planner.simplifier, &p);
      const DrivenPathScore sp = scorePolyline(p, scen.world);
      (w == 0.0 ? shortest : street_optimum) = sp.length_m;
      if (w == 0.0) shortest_veg = sp.vegetation_m;
    }
  }

  std::fprintf(stderr, "evaluate_navigation: navigation seed %llu, goal (%.1f, %.1f), shortest "
               "%.1f m (%.1f m on grass), grass-free optimum %.1f m; model %s\n",
               static_cast<unsigned long long>(opt.seed), scen.info.goal_x, scen.info.goal_y,
               shortest, shortest_veg, street_optimum, model_desc.c_str());
  RunResult run, foil_run;
  if (!runClosedLoop(opt, clf, "run w=" + std::to_string(int(opt.replanner.planner.cost.vegetation_weight)), &run, &err)) {
    std::fprintf(stderr, "evaluate_navigation: %s\n", err.c_str());
    return 1;
  }
  if (foil) {
    RunOptions f = opt;
    f.replanner.planner.cost.vegetation_weight = 0.0;
    f.file_tag = "foil";
    if (!runClosedLoop(f, clf, "foil w=0", &foil_run, &err)) {
      std::fprintf(stderr, "evaluate_navigation: foil: %s\n", err.c_str());
      return 1;
    }
  }

  std::printf("seed: %llu\n", static_cast<unsigned long long>(opt.seed));
  std::printf("model: %s\n", model_desc.c_str());
  std::printf("vegetation_weight: %.2f\n", opt.replanner.planner.cost.vegetation_weight);
  std::printf("planner: %s\n", opt.replanner.planner.planner.c_str());
  std::printf("map_max_step_m: %.2f\nmap_obstacle_min_height_m: %.2f\n", opt.map.max_step_m,
              opt.map.obstacle_min_height_m);
  std::printf("cost_increase_factor: %.2f\nstart_escape_m: %.2f\n",
              opt.replanner.cost_increase_factor, opt.replanner.planner.start_escape_m);
  std::printf("straight_line_m: %.2f\n", std::hypot(scen.info.goal_x - scen.path.front().x,
                                                    scen.info.goal_y - scen.path.front().y));
  std::printf("shortest_length_m: %.2f\n", shortest);
  std::printf("shortest_vegetation_m: %.2f\n", shortest_veg);
  std::printf("street_optimum_m: %.2f\n", street_optimum);
  printRun("", run, shortest);
  const bool goals = run.reached && run.driven.vegetationShare() <= 0.01 &&
                     run.driven.length_m <= 1.3 * shortest;
  std::printf("goals_met: %d\n", goals ? 1 : 0);
  if (foil) printRun("foil_", foil_run, shortest);
  std::printf("time_model_s: %.1f\n", t_model);
  std::printf("time_total_s: %.1f\n", wallNow() - t0);
  return 0;
}
