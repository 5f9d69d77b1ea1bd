// process_bag: the nodelets' pipeline offline, without a master, as fast as the CPU allows, on
// the very same classes the nodelets construct:
//   bag (/scan, /joint_states, /tf, /tf_static) -> BagReader -> TfScanFrontEnd (the ordered tf
//   wait queue + ScanFrontEnd/SweepAssembler) -> RemissionClassifier -> VegetationMap (map
//   frame by the bag's tf map <- odom, else odom) -> MapLayers -> (--goal) GlobalPlanner from
//   the robot's last pose
// writing into --out-dir the map (VegetationMap::save), the grids vegetation / elevation / cost
// as PNG + map_server YAML, a colourised vegetation picture (paper Fig. 7), the path (CSV) and
// its picture over the map (Fig. 8), and the figures; optionally /sweep and /classified (with
// p_vegetation) plus the input tf to OUT.bag for rviz. Evaluation only (core/evaluation, never
// fed back into the pipeline): the simulator's /truth/material gives per-point precision/recall
// with a per-material breakdown, or a truth-labelled training set (--truth-training-set: the
// paper's hand-chosen areas); a truth raster beside the bag (<scenario>_truth.grid) scores the
// map as evaluate_map does (map_precision, map_recall, ...).
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/PointCloud2.h>
#include <sys/resource.h>
#include <sys/stat.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <deque>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "tool_args.hpp"
#include "tool_progress.hpp"
#include "vegetation_nav/core/evaluation/confusion.hpp"
#include "vegetation_nav/core/evaluation/truth_rows.hpp"
#include "vegetation_nav/core/io/atomic_file.hpp"
#include "vegetation_nav/core/io/training_set.hpp"
#include "vegetation_nav/core/map/grid_files.hpp"
#include "vegetation_nav/core/map/map_score.hpp"
#include "vegetation_nav/core/map/vegetation_map.hpp"
#include "vegetation_nav/core/planning/global_planner.hpp"
#include "vegetation_nav/core/remission/remission_classifier.hpp"
#include "vegetation_nav/core/sim/material.hpp"
#include "vegetation_nav/core/sim/sim_events.hpp"
#include "vegetation_nav/ros/bag_reader.hpp"
#include "vegetation_nav/ros/bag_writer.hpp"
#include "vegetation_nav/ros/conversions.hpp"
#include "vegetation_nav/ros/map_conversions.hpp"
#include "vegetation_nav/ros/nodelet_configs.hpp"
#include "vegetation_nav/ros/sweep_conversions.hpp"
#include "vegetation_nav/ros/tf_scan_front_end.hpp"

using namespace vegetation_nav;
namespace tools = vegetation_nav::tools;

namespace {

void usage(FILE* f) {
  std::fprintf(
      f,
      "usage: process_bag --bag B [--model PREFIX] [options]\n"
      "  --model PREFIX          remission model (train_remission); absent = sweeps only\n"
      "  --out-dir DIR           map, grids, path, figures (default: B without .bag + _map)\n"
      "                          map.vmap, {vegetation,elevation,cost}.{png,yaml} (map_server),\n"
      "                          vegetation_map.png (Fig. 7), path.csv + path_over_map.png\n"
      "                          (Fig. 8, with --goal), figures.txt, metrics.txt (with truth)\n"
      "  --goal X,Y              plan from the robot's last pose to (X, Y) [m, map frame]\n"
      "  --no-map                classify only (no VegetationMap, nothing in --out-dir)\n"
      "  --truth FILE            truth raster for the map metrics (default: the bag's\n"
      "                          <stem>_truth.grid beside it, if present; 'none' = skip)\n"
      "  --output OUT.bag        write /sweep, /classified, /tf, /tf_static (for rviz)\n"
      "  --config FILE           parameters as in config/pipeline.yaml: sections\n"
      "                          sweep_assembler:, remission_classifier:, vegetation_map:,\n"
      "                          global_planner: (nodelet names)\n"
      "  --set NAME=VALUE        one parameter, e.g. --set sweep_assembler/normals/min_gate=0.2,\n"
      "                          --set vegetation_map/ray_casting=true,\n"
      "                          --set global_planner/time_budget_s=2 (see the README tables)\n"
      "  shortcuts: --mode nodding|fixed  --scans-per-sweep N  --distance-per-sweep M\n"
      "             --max-range M  --fixed-frame F  --base-frame F  --tilt-source tf|joint\n"
      "             --tilt-joint NAME  --tf-wait S\n"
      "  --scan T --joint-states T   topics (default scan, joint_states)\n"
      "  --no-truth              skip the evaluation against /truth/material\n"
      "  --truth-training-set F  write a training CSV labelled by /truth/material\n"
      "                          (street/vegetation points within max_range; no model needed)\n"
      "  --truth-stride N        keep every N-th such point (default 5)\n"
      "  --quiet                 no progress bar\n");
}

// ---------------------------------------------------------------------------------------
// Evaluation only: the simulator's per-beam truth, matched to sweep rows by line stamp.
class TruthEvaluation {
 public:
  TruthEvaluation(double max_range, std::string training_path, int stride)
      : truth_(4000, 0.5f, 0.9), max_range_(max_range), training_path_(std::move(training_path)),
        stride_(std::max(1, stride)) {}

  void addTruth(const sensor_msgs::LaserScan& m) {
    // A mixed lawn-edge return is neither class (evaluate_remission leaves it out too).
    std::vector<Material> material(m.intensities.size());
    for (std::size_t i = 0; i < m.intensities.size(); ++i) {
      bool mixed = false;
      material[i] = sim::decodeTruthMaterial(m.intensities[i], &mixed);
      if (mixed) {
        material[i] = Material::None;
        ++mixed_returns_;
      }
    }
    truth_.add(m.header.stamp.toSec(), std::move(material), m.ranges);
    have_truth_ = true;
  }

  /// outcome/p may be empty (no model).
  void score(const Sweep& sw, const std::vector<float>& p,
             const std::vector<RemissionOutcome>& outcome) {
    if (!truth_.match(sw, &materials_)) ++sweeps_unmatched_;
    for (std::size_t k = 0; k < sw.points.size(); ++k) {
      const SweepPoint& pt = sw.points[k];
      const Material m = materials_[k];
      if (!pt.valid() || m == Material::None) continue;
      ++points_with_truth_;
      const bool veg = isVegetation(m), street = isStreet(m);
      if (!(veg || street) || !(pt.range <= max_range_)) continue;
      if (!training_path_.empty() && std::isfinite(pt.incidence) && std::isfinite(pt.remission) &&
          (counter_++ % stride_) == 0) {
        TrainingSample s;
        s.range = pt.range;
        s.incidence = pt.incidence;
        s.remission = pt.remission;
        s.label = veg ? 1 : 0;
        s.x = pt.x;
        s.y = pt.y;
        s.z = pt.z;
        s.stamp = sw.stamp_end;
        training_.push_back(s);
      }
      if (outcome.empty()) continue;
      if (outcome[k] != RemissionOutcome::Classified) {
        ++no_evidence_;
        continue;
      }
      materials_confusion_.add(m, p[k] >= 0.5f);
    }
  }

  bool haveTruth() const { return have_truth_; }
  std::string report(bool with_model) const {
    char b[1024];
    std::snprintf(b, sizeof(b),
                  "eval_points_with_truth: %llu\neval_rows_matched: %llu\n"
                  "eval_rows_without_truth: %llu\neval_rows_mismatched: %llu\n"
                  "eval_returns_mixed_footprint: %llu\n",
                  (unsigned long long)points_with_truth_, (unsigned long long)truth_.rowsMatched(),
                  (unsigned long long)truth_.rowsWithoutTruth(),
                  (unsigned long long)truth_.rowsMismatched(), (unsigned long long)mixed_returns_);
    std::string r = b;
    if (!with_model) return r;
    const BinaryConfusion c = materials_confusion_.binary();
    std::snprintf(b, sizeof(b),
                  "classified_points: %llu\npoints_no_evidence: %llu\npoint_precision: %.4f\n"
                  "point_recall: %.4f\npoint_accuracy: %.4f\nstreet_recall: %.4f\n",
                  (unsigned long long)c.total(), (unsigned long long)no_evidence_, c.precision(),
                  c.recall(), c.accuracy(), c.streetRecall());
    return r + b + c.report("point_") + materials_confusion_.report("point_material_");
  }
  bool writeTraining(std::string* report, std::string* err) const {
    if (training_path_.empty()) return true;
    if (!writeTrainingSetCsv(training_path_, training_, err)) return false;
    std::size_t veg = 0;
    for (const auto& s : training_) veg += s.label == 1;
    char b[1200];
    std::snprintf(b, sizeof(b),
                  "truth_training_set: %s\ntruth_training_vegetation: %zu\n"
                  "truth_training_street: %zu\n",
                  training_path_.c_str(), veg, training_.size() - veg);
    *report += b;
    return true;
  }

 private:
  // /truth/material carries noise-free ranges: a row matches when 90 % agree within 0.5 m.
  TruthRows truth_;
  double max_range_;
  std::string training_path_;
  std::size_t stride_, counter_ = 0;
  bool have_truth_ = false;
  std::vector<Material> materials_;
  std::vector<TrainingSample> training_;
  MaterialConfusion materials_confusion_;
  uint64_t points_with_truth_ = 0, no_evidence_ = 0, sweeps_unmatched_ = 0, mixed_returns_ = 0;
};
// ---------------------------------------------------------------------------------------


double peakRssMb() {
  struct rusage ru;
  if (getrusage(RUSAGE_SELF, &ru) != 0) return 0.0;
  return ru.ru_maxrss / 1024.0;  // Linux: kilobytes
}

bool makeDirs(const std::string& path) {
  std::string cur;
  std::stringstream ss(path);
  std::string part;
  if (!path.empty() && path[0] == '/') cur = "/";
  while (std::getline(ss, part, '/')) {
    if (part.empty()) continue;
    cur += part + "/";
    if (::mkdir(cur.c_str(), 0755) != 0 && errno != EEXIST) return false;
  }
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

bool fileExists(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

// ---------------------------------------------------------------------------------------
// The map stage: classified sweeps into the VegetationMap, in the map frame when the bag's tf
// has map <- odom (the localization), else in the sweeps' fixed frame. A sweep waits (bag time
// tf_wait_s) until tf covers its stamp, as the nodelet's tf wait queue does; when the bag has
// no map frame by then, the whole run maps in the fixed frame.
class MapStage {
 public:
  MapStage(const VegetationMapNodeletConfig& config, tf2::BufferCore* tf, double max_range,
           bool score)
      : config_(config), tf_(tf), max_range_(max_range), score_(score) {}

  void add(const Sweep& sw, const std::vector<float>& p, double now) {
    pending_.push_back({sw, p});
    drain(now, false);
  }
  /// `now` = bag time of the latest input; `final` = end of the bag.
  void drain(double now, bool final) {
    while (!pending_.empty()) {
      const Sweep& sw = pending_.front().sweep;
      const ros::Time t = toRosTime(sw.stamp_end);
      const bool timed_out = final || now > sw.stamp_end + config_.tf_wait_s;
      if (frame_.empty()) {
        if (tf_->_frameExists("map")) frame_ = "map";
        else if (timed_out) frame_ = sw.frame_id;
        else return;
        config_.map.frame_id = frame_;
        map_ = std::make_unique<VegetationMap>(config_.map);
      }
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      if (frame_ != sw.frame_id) {
        std::string why;
        if (tf_->canTransform(frame_, sw.frame_id, t, &why)) {
          T = fromMsg(tf_->lookupTransform(frame_, sw.frame_id, t).transform);
        } else if (!timed_out) {
          return;
        } else {
          try {  // the latest map <- odom: the correction changes slowly
            T = fromMsg(tf_->lookupTransform(frame_, sw.frame_id, ros::Time(0)).transform);
            ++sweeps_latest_pose_;
          } catch (const std::exception& e) {
            ++sweeps_without_pose_;
            last_error_ = e.what();
            pending_.pop_front();
            continue;
          }
        }
      }
      insert(pending_.front().sweep, pending_.front().p, T);
      pending_.pop_front();
    }
  }

  VegetationMap* map() { return map_.get(); }
  const std::string& frame() const { return frame_; }
  const SeenColumns& seen() const { return seen_; }
  const VegetationMapNodeletConfig& config() const { return config_; }
  uint64_t sweepsWithoutPose() const { return sweeps_without_pose_; }
  uint64_t sweepsLatestPose() const { return sweeps_latest_pose_; }
  const std::string& lastError() const { return last_error_; }
  double insertSeconds() const { return insert_s_; }
  double layerSeconds() const { return layers_s_; }

 private:
  struct Pending {
    Sweep sweep;
    std::vector<float> p;
  };
  void insert(const Sweep& sw, const std::vector<float>& p, const Eigen::Isometry3d& T) {
    const auto t0 = std::chrono::steady_clock::now();
    std::string why;
    if (!map_->insertSweep(sw, p, T, &why) && !why.empty())
      std::fprintf(stderr, "process_bag: sweep not mapped: %s\n", why.c_str());
    const auto t1 = std::chrono::steady_clock::now();
    map_->updateLayers();
    layers_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    insert_s_ += std::chrono::duration<double>(t1 - t0).count();
    if (!score_) return;
    for (const SweepPoint& pt : sw.points) {
      if (!pt.valid() || !(pt.range <= max_range_)) continue;
      const Eigen::Vector3d m = T * Eigen::Vector3d(pt.x, pt.y, pt.z);
      seen_.add(*map_, m.x(), m.y(), m.z());
    }
  }

  VegetationMapNodeletConfig config_;
  tf2::BufferCore* tf_;
  double max_range_;
  bool score_;
  std::string frame_;
  std::unique_ptr<VegetationMap> map_;
  std::deque<Pending> pending_;
  SeenColumns seen_;
  uint64_t sweeps_without_pose_ = 0, sweeps_latest_pose_ = 0;
  std::string last_error_;
  double insert_s_ = 0.0, layers_s_ = 0.0;
};

/// Figures: printed on stdout as they come and kept for figures.txt.
struct Figures {
  std::string all;
  void add(const std::string& lines) {
    std::fputs(lines.c_str(), stdout);
    all += lines;
  }
  template <class... A>
  void line(const char* fmt, A... a) {
    char b[1200];
    std::snprintf(b, sizeof(b), fmt, a...);
    add(std::string(b) + "\n");
  }
};

/// The final map as the VegetationMap nodelet publishes it (/vegetation, /elevation, /cost,
/// /markers), latched, so `rosbag play map.bag` shows it in rviz beside a classified bag. Stamp 0:
/// rviz then takes the latest transform, whatever the player's clock.
bool writeMapBag(const std::string& path, const MapLayers& layers, const MapStage& mapping,
                 double end_time, std::string* err) {
  try {
    rosbag::Bag bag(path + ".partial", rosbag::bagmode::Write);
    const ros::Time t(std::max(end_time, 1.0)), stamp(0);
    const std::string& frame = mapping.frame();
    const VegetationMapNodeletConfig& c = mapping.config();
    nav_msgs::OccupancyGrid g;
    toOccupancyGrid(layers.vegetation, frame, stamp, &g);
    writeLatched(&bag, "/vegetation", t, g);
    elevationToOccupancyGrid(layers.elevation, c.elevation_min_m, c.elevation_max_m, frame, stamp, &g);
    writeLatched(&bag, "/elevation", t, g);
    toOccupancyGrid(layers.cost, frame, stamp, &g);
    writeLatched(&bag, "/cost", t, g);
    visualization_msgs::MarkerArray m;
    surfaceMarkers(layers, frame, stamp, c.max_markers, &m);
    writeLatched(&bag, "/markers", t, m);
    bag.close();
  } catch (const std::exception& e) {
    *err = path + ": " + e.what();
    return false;
  }
  if (std::rename((path + ".partial").c_str(), path.c_str()) != 0) {
    *err = path + ": cannot rename the finished bag";
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::string bag_path, model_path, output, training_path, out_dir, truth_path, goal_arg;
  std::string scan_topic = "scan", joint_topic = "joint_states";
  tools::ConfigValues values;
  bool quiet = false, use_truth = true, with_map = true;
  int stride = 5;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] { return tools::argValue(argc, argv, &i, a); };
    auto shortcut = [&](const char* name) { values.emplace_back(name, next()); };
    if (tools::configArg(argc, argv, &i, &values)) continue;
    if (a == "--bag") bag_path = next();
    else if (a == "--model") model_path = next();
    else if (a == "--output") output = next();
    else if (a == "--out-dir") out_dir = next();
    else if (a == "--goal") goal_arg = next();
    else if (a == "--no-map") with_map = false;
    else if (a == "--truth") truth_path = next();
    else if (a == "--mode") shortcut("sweep_assembler/mode");
    else if (a == "--scans-per-sweep") shortcut("sweep_assembler/scans_per_sweep");
    else if (a == "--distance-per-sweep") shortcut("sweep_assembler/distance_per_sweep");
    else if (a == "--fixed-frame") shortcut("sweep_assembler/fixed_frame");
    else if (a == "--base-frame") shortcut("sweep_assembler/base_frame");
    else if (a == "--tilt-source") shortcut("sweep_assembler/tilt_source");
    else if (a == "--tilt-joint") shortcut("sweep_assembler/tilt_joint");
    else if (a == "--tf-wait") shortcut("sweep_assembler/tf_wait_s");
    else if (a == "--max-range") shortcut("remission_classifier/max_range");
    else if (a == "--scan") scan_topic = next();
    else if (a == "--joint-states") joint_topic = next();
    else if (a == "--no-truth") use_truth = false;
    else if (a == "--truth-training-set") training_path = next();
    else if (a == "--truth-stride") stride = tools::argInt(next());
    else if (a == "--quiet") quiet = true;
    else if (a == "--help" || a == "-h") {
      usage(stdout);
      return 0;
    } else {
      std::fprintf(stderr, "process_bag: unknown argument %s\n", a.c_str());
      usage(stderr);
      return 2;
    }
  }
  if (bag_path.empty()) {
    std::fprintf(stderr, "process_bag: --bag is required\n");
    usage(stderr);
    return 2;
  }
  // Every parameter belongs to a stage, by its nodelet's name.
  ScanFrontEndConfig fc;
  RemissionClassifierConfig rc;
  VegetationMapNodeletConfig mc;
  planning::GlobalPlannerConfig pc;
  pc.seed = 1;  // repeatable offline plans
  std::string errs;
  bool ok = true;
  const char* sections[] = {"sweep_assembler/", "remission_classifier/", "vegetation_map/",
                            "global_planner/"};
  for (const auto& kv : values) {
    bool known = false;
    for (const char* sec : sections) known = known || kv.first.rfind(sec, 0) == 0;
    if (!known) {
      std::fprintf(stderr, "process_bag: unknown parameter '%s' (sections: sweep_assembler/, "
                           "remission_classifier/, vegetation_map/, global_planner/)\n",
                   kv.first.c_str());
      ok = false;
    }
  }
  auto apply = [&](const char* sec, const char* name, auto* cfg) {
    std::string e;
    if (!applyConfigValues(tools::configSection(values, sec), name, cfg, &e)) {
      ok = false;
      errs += (errs.empty() ? "" : "\n") + e;
    }
  };
  apply("sweep_assembler/", "sweep_assembler", &fc);
  apply("remission_classifier/", "remission_classifier", &rc);
  apply("vegetation_map/", "vegetation_map", &mc);
  apply("global_planner/", "global_planner", &pc);
  planning::Pose2 goal;
  bool have_goal = false;
  if (!goal_arg.empty()) {
    char* end = nullptr;
    goal.x = std::strtod(goal_arg.c_str(), &end);
    if (end && *end == ',') goal.y = std::strtod(end + 1, &end);
    have_goal = end && *end == '\0' && std::isfinite(goal.x) && std::isfinite(goal.y) &&
                goal_arg.find(',') != std::string::npos;
    if (!have_goal) {
      errs += (errs.empty() ? "" : "\n") + std::string("--goal needs X,Y (metres), got '") +
              goal_arg + "'";
      ok = false;
    }
  }
  if (!ok || stride < 1) {
    std::fprintf(stderr, "process_bag: bad parameters:\n%s\n", errs.c_str());
    return 2;
  }
  std::string err;
  std::unique_ptr<RemissionClassifier> classifier;
  if (!model_path.empty()) {
    classifier = std::make_unique<RemissionClassifier>(rc);
    if (!classifier->load(model_path, &err)) {
      std::fprintf(stderr, "process_bag: %s\n", err.c_str());
      return 1;
    }
  }
  with_map = with_map && classifier != nullptr;
  if (have_goal && !with_map) {
    std::fprintf(stderr, "process_bag: --goal needs the map (--model, no --no-map)\n");
    return 2;
  }
  const std::string stem = bag_path.size() > 4 && bag_path.compare(bag_path.size() - 4, 4, ".bag") == 0
                               ? bag_path.substr(0, bag_path.size() - 4)
                               : bag_path;
  if (out_dir.empty()) out_dir = stem + "_map";
  if (with_map && !makeDirs(out_dir)) {
    std::fprintf(stderr, "process_bag: cannot create --out-dir %s\n", out_dir.c_str());
    return 1;
  }
  // Ground truth beside the bag (simulate writes DIR/<scenario>.bag and DIR/<scenario>_truth.grid).
  std::unique_ptr<sim::World> world;
  if (with_map && use_truth && truth_path != "none") {
    const std::string p = truth_path.empty() ? stem + "_truth.grid" : truth_path;
    if (fileExists(p)) {
      world = std::make_unique<sim::World>();
      if (!world->readTruth(p, &err)) {
        std::fprintf(stderr, "process_bag: truth %s: %s\n", p.c_str(), err.c_str());
        if (!truth_path.empty()) return 1;
        world.reset();
      } else {
        truth_path = p;
      }
    } else if (!truth_path.empty()) {
      std::fprintf(stderr, "process_bag: no truth file %s\n", p.c_str());
      return 1;
    }
  }
  BagReader reader;
  if (!reader.open(bag_path, 120.0, &err)) {
    std::fprintf(stderr, "process_bag: %s\n", err.c_str());
    return 1;
  }
  rosbag::Bag out;
  if (!output.empty()) {
    try {
      out.open(output + ".partial", rosbag::bagmode::Write);
      out.setCompression(rosbag::compression::LZ4);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "process_bag: cannot write %s: %s\n", output.c_str(), e.what());
      return 1;
    }
  }

  TfScanFrontEnd front(fc, &reader.tf());
  TruthEvaluation eval(rc.max_range, training_path, stride);
  std::unique_ptr<MapStage> mapping;
  if (with_map) mapping = std::make_unique<MapStage>(mc, &reader.tf(), rc.max_range, world != nullptr);
  RemissionStats rstats;
  std::vector<float> p;
  std::vector<RemissionOutcome> outcome;
  sensor_msgs::PointCloud2 cloud;
  uint64_t sweeps_written = 0, bad_clouds = 0;
  double bag_now = 0.0;
  const auto wall0 = std::chrono::steady_clock::now();
  std::clock_t cpu0 = std::clock();

  auto onSweep = [&](const Sweep& sw) {
    outcome.clear();
    if (classifier) {
      classifier->classify(sw, &p, &rstats);
      outcome.resize(sw.points.size());
      for (std::size_t k = 0; k < sw.points.size(); ++k) {
        const SweepPoint& pt = sw.points[k];
        classifier->probability(pt.range, pt.incidence, pt.remission, &outcome[k]);
      }
      if (mapping) mapping->add(sw, p, bag_now);
    }
    if (use_truth) eval.score(sw, p, outcome);
    if (output.empty()) return;
    const ros::Time t = toRosTime(sw.stamp_end);
    std::string why;
    if (!toMsg(sw, &cloud, {}, &why)) {
      ++bad_clouds;
      return;
    }
    out.write("/sweep", t, cloud);
    if (classifier) {
      if (!toMsg(sw, &cloud, {{"p_vegetation", &p}}, &why)) {
        ++bad_clouds;
        return;
      }
      out.write("/classified", t, cloud);
    }
    ++sweeps_written;
  };

  reader.on(scan_topic, [&](const rosbag::MessageInstance& mi) {
    if (auto m = mi.instantiate<sensor_msgs::LaserScan>()) {
      bag_now = std::max(bag_now, m->header.stamp.toSec());
      if (front.addScan(m, onSweep)) {
        std::fprintf(stderr, "process_bag: time went backwards at %.3f s: tf and sweep reset\n",
                     m->header.stamp.toSec());
        reader.tf().clear();
        bag_now = m->header.stamp.toSec();
      }
    }
  });
  reader.on(joint_topic, [&](const rosbag::MessageInstance& mi) {
    if (auto m = mi.instantiate<sensor_msgs::JointState>()) front.addJointState(*m);
  });
  if (use_truth)
    reader.on("truth/material", [&](const rosbag::MessageInstance& mi) {
      if (auto m = mi.instantiate<sensor_msgs::LaserScan>()) eval.addTruth(*m);
    });
  reader.afterEach([&] {
    front.drain(onSweep);
    if (mapping) mapping->drain(bag_now, false);
  });
  tools::ProgressBar bar("process_bag");
  const bool played = reader.play(
      [&](double done, double total) {
        if (quiet) return;
        std::string extra = "sweeps " + std::to_string(front.assemblerStats().sweeps_emitted);
        if (mapping && mapping->map())
          extra += ", map " + std::to_string(mapping->map()->stats().points_inserted / 1000000) + " M points";
        bar.update(done, total, extra);
      },
      &err);
  front.finish(onSweep);
  if (mapping) mapping->drain(bag_now, true);
  if (!quiet) bar.update(1.0, 1.0, "bag read");
  bar.done();
  if (!played) std::fprintf(stderr, "process_bag: %s (continuing with what was read)\n", err.c_str());
  if (!output.empty()) {
    // The input tf, for rviz (written after the clouds: rosbag sorts by time on play).
    for (const rosbag::MessageInstance& mi :
         rosbag::View(reader.bag(), rosbag::TopicQuery(std::vector<std::string>{"/tf", "/tf_static"})))
      out.write(mi.getTopic(), mi.getTime(), mi);
    out.close();
    if (std::rename((output + ".partial").c_str(), output.c_str()) != 0) {
      std::fprintf(stderr, "process_bag: cannot rename to %s\n", output.c_str());
      return 1;
    }
  }
  // Pipeline done: its speed is the bag's duration over this wall time (writing the files and
  // planning below are not part of it).
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const double cpu_secs = double(std::clock() - cpu0) / CLOCKS_PER_SEC;
  const double span = reader.endTime() - reader.beginTime();
  const SweepAssemblerStats& s = front.assemblerStats();
  const TfWaitQueueStats& q = front.queueStats();
  Figures fig;
  fig.line("bag: %s", bag_path.c_str());
  fig.line("bag_seconds: %.1f", span);
  fig.line("wall_seconds: %.2f", secs);
  fig.line("cpu_seconds: %.2f", cpu_secs);
  fig.line("realtime_factor: %.1f", secs > 0 ? span / secs : 0.0);
  fig.line("realtime_factor_cpu: %.1f", cpu_secs > 0 ? span / cpu_secs : 0.0);
  fig.line("scans: %llu", (unsigned long long)front.stats().scans);
  fig.line("scans_accepted: %llu", (unsigned long long)s.scans_accepted);
  fig.line("scans_without_tf: %llu", (unsigned long long)(q.dropped() + front.lookupFailures()));
  fig.line("sweeps: %llu", (unsigned long long)s.sweeps_emitted);
  fig.line("sweep_points_valid: %llu", (unsigned long long)s.points_valid);
  if (q.dropped() + front.lookupFailures() > 0)
    std::fprintf(stderr, "last tf problem: %s\n", front.lastError().c_str());
  if (classifier) {
    fig.line("points_classified_by_model: %llu", (unsigned long long)rstats.classified);
    fig.line("points_vegetation: %llu", (unsigned long long)rstats.vegetation);
    fig.line("points_outside_training_coverage: %llu", (unsigned long long)rstats.uncovered);
  }
  if (bad_clouds) fig.line("clouds_not_converted: %llu", (unsigned long long)bad_clouds);
  if (!output.empty()) {
    fig.line("output: %s", output.c_str());
    fig.line("sweeps_written: %llu", (unsigned long long)sweeps_written);
  }
  int rc_exit = played ? 0 : 1;
  if (use_truth && eval.haveTruth()) {
    std::string r = eval.report(classifier != nullptr);
    if (!eval.writeTraining(&r, &err)) {
      std::fprintf(stderr, "process_bag: %s\n", err.c_str());
      rc_exit = 1;
    }
    fig.add(r);
  } else if (!training_path.empty()) {
    std::fprintf(stderr, "process_bag: --truth-training-set needs /truth/material in the bag\n");
    return 1;
  }

  VegetationMap* map = mapping ? mapping->map() : nullptr;
  if (mapping && !map) {
    std::fprintf(stderr, "process_bag: no sweep reached the map (no scans?)\n");
    rc_exit = 1;
  }
  if (map) {
    const VegetationMapStats& ms = map->stats();
    const MapLayers& layers = map->layers();
    fig.line("map_frame: %s", mapping->frame().c_str());
    fig.line("map_sweeps: %llu", (unsigned long long)ms.sweeps);
    fig.line("map_sweeps_without_pose: %llu", (unsigned long long)mapping->sweepsWithoutPose());
    fig.line("map_sweeps_latest_pose: %llu", (unsigned long long)mapping->sweepsLatestPose());
    fig.line("map_points_inserted: %llu", (unsigned long long)ms.points_inserted);
    fig.line("map_points_no_evidence: %llu", (unsigned long long)ms.points_no_evidence);
    fig.line("map_points_at_transition: %llu", (unsigned long long)ms.points_at_transition);
    fig.line("map_leaves: %zu", map->tree().getNumLeafNodes());
    fig.line("map_bytes_per_voxel: %.2f", map->bytesPerVoxel());
    fig.line("map_grid_cells: %d x %d", layers.vegetation.sizeX(), layers.vegetation.sizeY());
    fig.line("time_map_insert_s: %.2f", mapping->insertSeconds());
    fig.line("time_map_layers_s: %.2f", mapping->layerSeconds());
    if (mapping->sweepsWithoutPose())
      std::fprintf(stderr, "process_bag: %llu sweeps without a %s pose: %s\n",
                   (unsigned long long)mapping->sweepsWithoutPose(), mapping->frame().c_str(),
                   mapping->lastError().c_str());
    // --- files
    const std::string d = out_dir + "/";
    auto wrote = [&](const char* key, const std::string& path, bool good) {
      if (good) {
        fig.line("%s: %s", key, path.c_str());
      } else {
        std::fprintf(stderr, "process_bag: %s\n", err.c_str());
        rc_exit = 1;
      }
    };
    wrote("map_file", d + "map.vmap", map->save(d + "map.vmap", &err));
    wrote("vegetation_yaml", d + "vegetation.yaml",
          writeMapServerGrid(d + "vegetation.yaml", layers.vegetation,
                             {{"layer", "vegetation"}, {"frame_id", mapping->frame()},
                              {"values", "\"0..100 = P(v) of the drivable surface [%], 255 = -1 unknown\""}},
                             &err));
    const double zmin = mapping->config().elevation_min_m, zmax = mapping->config().elevation_max_m;
    wrote("elevation_yaml", d + "elevation.yaml",
          writeMapServerGrid(d + "elevation.yaml", elevationToPercent(layers.elevation, zmin, zmax),
                             {{"layer", "elevation"}, {"frame_id", mapping->frame()},
                              {"elevation_min_m", std::to_string(zmin)},
                              {"elevation_max_m", std::to_string(zmax)},
                              {"values", "\"0..100 = elevation_min_m..elevation_max_m, 255 = -1 unknown\""}},
                             &err));
    wrote("cost_yaml", d + "cost.yaml",
          writeMapServerGrid(d + "cost.yaml", layers.cost,
                             {{"layer", "cost"}, {"frame_id", mapping->frame()},
                              {"vegetation_cost_max", std::to_string(map->config().vegetation_cost_max)},
                              {"values", "\"0..99 cost, 100 lethal, 255 = -1 unknown\""}},
                             &err));
    // Pictures: 2 pixels per cell for small maps, 1 for large ones.
    const int scale = layers.vegetation.sizeX() * layers.vegetation.sizeY() < 2000000 ? 2 : 1;
    Image picture = vegetationPicture(layers.vegetation, layers.cost, scale);
    wrote("vegetation_png", d + "vegetation_map.png", writePng(d + "vegetation_map.png", picture, &err));
    wrote("map_bag", d + "map.bag", writeMapBag(d + "map.bag", layers, *mapping, reader.endTime(), &err));

    // --- metrics against the truth raster
    if (world) {
      const MapScore score = scoreMap(*map, *world, mapping->seen());
      const std::string r = "truth_file: " + truth_path + "\n" + score.report();
      fig.add(r);
    }

    // --- the planner, from the robot's last pose
    if (have_goal) {
      planning::Pose2 start;
      bool have_start = false;
      try {
        const Eigen::Isometry3d T = fromMsg(
            reader.tf().lookupTransform(mapping->frame(), fc.base_frame, ros::Time(0)).transform);
        start.x = T.translation().x();
        start.y = T.translation().y();
        start.yaw = std::atan2(T.linear()(1, 0), T.linear()(0, 0));
        have_start = true;
      } catch (const std::exception& e) {
        std::fprintf(stderr, "process_bag: no robot pose (%s <- %s) for planning: %s\n",
                     mapping->frame().c_str(), fc.base_frame.c_str(), e.what());
        rc_exit = 1;
      }
      planning::CostGrid grid;
      std::string why;
      const Grid2D<int8_t>& c = layers.cost;
      if (have_start &&
          !planning::CostGrid::fromOccupancy(c.originX(), c.originY(), c.resolution(), c.sizeX(),
                                             c.sizeY(), c.data(), &grid, &why,
                                             map->config().vegetation_cost_max, 100)) {
        std::fprintf(stderr, "process_bag: cost grid: %s\n", why.c_str());
        rc_exit = 1;
        have_start = false;
      }
      if (have_start) {
        planning::GlobalPlanner planner(pc);
        if (!planner.setGrid(grid, &why)) {
          std::fprintf(stderr, "process_bag: planner: %s\n", why.c_str());
          rc_exit = 1;
        } else {
          std::fprintf(stderr, "process_bag: planning from (%.2f, %.2f) to (%.2f, %.2f)\n",
                       start.x, start.y, goal.x, goal.y);
          const planning::PlanResult r = planner.plan(start, goal);
          fig.line("plan_start: %.3f, %.3f", start.x, start.y);
          fig.line("plan_goal: %.3f, %.3f", goal.x, goal.y);
          fig.line("plan_status: %s", planning::statusName(r.status));
          fig.line("plan_source: %s", planning::sourceName(r.source));
          fig.line("plan_time_s: %.2f", r.time_s);
          if (!r.message.empty()) std::fprintf(stderr, "process_bag: planner: %s\n", r.message.c_str());
          if (!r.path.empty()) {
            fig.line("path_poses: %zu", r.path.size());
            fig.line("path_length_m: %.2f", r.cost.length_m);
            fig.line("path_cost: %.2f", r.cost.cost);
            fig.line("path_vegetation_m: %.2f", r.cost.vegetation_m);
            fig.line("path_unknown_m: %.2f", r.cost.unknown_m);
            std::string csv = "# frame " + mapping->frame() + "\nx,y,yaw\n";
            std::vector<std::pair<double, double>> pts;
            for (const planning::Pose2& q : r.path) {
              char b[96];
              std::snprintf(b, sizeof(b), "%.3f,%.3f,%.4f\n", q.x, q.y, q.yaw);
              csv += b;
              pts.emplace_back(q.x, q.y);
            }
            wrote("path_csv", d + "path.csv", writeFileAtomic(d + "path.csv", csv, &err));
            if (world) {  // metres on true vegetation (0.05 m steps): the path vs the straight line
              auto onGrass = [&](const std::vector<std::pair<double, double>>& line) {
                double m = 0.0;
                for (std::size_t i = 0; i + 1 < line.size(); ++i) {
                  const double dx = line[i + 1].first - line[i].first;
                  const double dy = line[i + 1].second - line[i].second;
                  const double len = std::hypot(dx, dy);
                  const int n = std::max(1, static_cast<int>(std::ceil(len / 0.05)));
                  for (int k = 0; k < n; ++k) {
                    const double f = (k + 0.5) / n;
                    if (isVegetation(world->materialAt(line[i].first + f * dx, line[i].second + f * dy)))
                      m += len / n;
                  }
                }
                return m;
              };
              fig.line("path_truth_vegetation_m: %.2f", onGrass(pts));
              fig.line("straight_line_length_m: %.2f", std::hypot(goal.x - start.x, goal.y - start.y));
              fig.line("straight_line_truth_vegetation_m: %.2f",
                       onGrass({{start.x, start.y}, {goal.x, goal.y}}));
            }
            const uint8_t red[3] = {230, 20, 20}, black[3] = {0, 0, 0};
            Image over = picture;
            drawPath(&over, layers.vegetation, scale, pts, red, 3);
            drawPath(&over, layers.vegetation, scale, {pts.front()}, black, 9);
            drawPath(&over, layers.vegetation, scale, {pts.back()}, black, 9);
            wrote("path_png", d + "path_over_map.png", writePng(d + "path_over_map.png", over, &err));
          }
          if (!r.ok()) rc_exit = rc_exit ? rc_exit : 3;
        }
      }
    }
  }
  fig.line("peak_rss_mb: %.1f", peakRssMb());
  if (map) {
    const std::string d = out_dir + "/";
    std::string metrics;
    std::stringstream ss(fig.all);
    for (std::string l; std::getline(ss, l);)
      if (l.rfind("map_", 0) == 0 || l.rfind("point_", 0) == 0 || l.rfind("path_", 0) == 0 ||
          l.rfind("plan_", 0) == 0 || l.rfind("straight_line_", 0) == 0 ||
          l.rfind("realtime_factor", 0) == 0 || l.rfind("peak_rss", 0) == 0)
        metrics += l + "\n";
    if (!writeFileAtomic(d + "figures.txt", fig.all, &err) ||
        (world && !writeFileAtomic(d + "metrics.txt", metrics, &err))) {
      std::fprintf(stderr, "process_bag: %s\n", err.c_str());
      rc_exit = 1;
    }
    if (world) std::printf("metrics_file: %s\n", (d + "metrics.txt").c_str());
    std::printf("figures_file: %s\n", (d + "figures.txt").c_str());
  }
  return rc_exit;
}
