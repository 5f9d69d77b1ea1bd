// Evaluates the vegetation map the way the paper's Sec. VI-C does: the Powerbot (LMS291 fixed
// at -20 deg) drives the simulated campus loop of --seed (~490 m); sweeps (simulateSweeps) ->
// RemissionClassifier -> VegetationMap, all in memory; then the drivable surface of every map
// column that was seen within the classifier's range is compared with the simulator's truth
// raster (vegetation = positive), next to the same scores for single points (the lift the
// Bayes filter over many views gives).
//
// The remission model (never trained on --seed):
//   --model-from campus (default)  the campus platform's own model, trained on drives of the
//       same platform on other campus seeds (--train-seeds). The Powerbot cannot drive on
//       grass, so it cannot label itself; as in the paper (the robot placed in front of areas
//       of only street and only grass) its labels come from CHOSEN AREAS: the simulated
//       operator marks raster cells that are street (asphalt, paint) or lawn (grass, dry grass)
//       with nothing else within --area-margin m (no curb, no tile joints, no tree, bush, box
//       or column footprint); every point measured inside such an area gets the area's class.
//       No per-beam truth enters these labels. (--labels truth instead labels every point by
//       the simulator's per-beam truth, curbs included, as the demo's truth-training set.)
//   --model-from pioneer  the Pioneer 2AT's self-supervised model (vibration labels on the
//       `training` scenario, as evaluate_remission trains it), carried over unchanged.
//   --model PREFIX        a saved model.
//
// Scoring (vegetation = positive): every map column hit by a point within the classifier's
// range whose drivable patch (VegetationMap::drivablePatch) is a surface on the ground (within
// 0.2 m of the truth height) and has evidence; its truth is the class of at least 3 of the 4
// truth-raster cells (0.05 m) it covers. Cells split 2:2 by a class border are right either
// way and reported apart (map_tied_*; map_strict_* counts them as vegetation). Points: every
// point that got a model probability and truly hit street or vegetation (curbs = street, as
// process_bag). Per-material confusion and errors by distance to the class border for both.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "tool_args.hpp"
#include "vegetation_nav/core/datasets/remission_dataset.hpp"
#include "vegetation_nav/core/datasets/remission_model.hpp"
#include "vegetation_nav/core/datasets/selfsup_dataset.hpp"
#include "vegetation_nav/core/evaluation/border_distance.hpp"
#include "vegetation_nav/core/map/map_score.hpp"
#include "vegetation_nav/core/evaluation/confusion.hpp"
#include "vegetation_nav/core/learning/svm.hpp"
#include "vegetation_nav/core/map/vegetation_map.hpp"
#include "vegetation_nav/core/remission/remission_classifier.hpp"
#include "vegetation_nav/core/sim/world.hpp"

using namespace vegetation_nav;

namespace {

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void usage() {
  std::fprintf(
      stderr,
      "usage: evaluate_map [--seed N] [--model-from campus|pioneer] [--model PREFIX]\n"
      "         [--train-seeds a,b] [--train-duration S] [--labels areas|truth]\n"
      "         [--area-margin M] [--vibration-seeds a,b] [--duration S] [--ray-casting]\n"
      "         [--threads N] [--full-grid] [--grid lmin,lmax,cmin,cmax] [--set NAME=VALUE]\n"
      "         [--config FILE] [--save-model PREFIX] [--save-map FILE]\n"
      "         [--write-errors FILE.csv] [--write-point-errors FILE.csv] [--quiet]\n"
      "  --seed N            campus world judged (default 1)\n"
      "  --model-from campus  train the campus platform's model on --train-seeds (default\n"
      "                      N+100,N+101; --train-duration s each, default 300) with labels\n"
      "                      from chosen street-only / lawn-only areas (--labels areas)\n"
      "  --model-from pioneer the Pioneer 2AT's self-supervised model (training scenario\n"
      "                      seeds --train-seeds, vibration seeds default N+200,N+201)\n"
      "  --labels truth      campus model from per-beam simulator truth (demo's method)\n"
      "  --area-margin M     [m] distance chosen areas keep from anything else (0.5)\n"
      "  --duration S        simulate only S s of the campus loop (0 = all, ~888 s)\n"
      "  --ray-casting       map with free-space ray casting (default off)\n"
      "  --set NAME=VALUE, --config FILE  sweep_assembler/<param> (e.g.\n"
      "                      sweep_assembler/normals/min_planarity=50) and vegetation_map/<param>,\n"
      "                      for the training drives and the campus drive alike\n"
      "  --canopy FILE       grass canopy of every simulated world (default: built-in, turbid;\n"
      "                      config/sim_canopy_opaque.yaml: the opaque canopy top)\n"
      "  --exclude-curb      score curbs neither in the map nor for points (default: curb =\n"
      "                      street, as process_bag)\n");
}

std::vector<uint64_t> seedList(const std::string& v) {
  std::vector<uint64_t> out;
  std::stringstream ss(v);
  std::string tok;
  while (std::getline(ss, tok, ',')) out.push_back(vegetation_nav::tools::argUint(tok));
  return out;
}

std::string joinSeeds(const std::vector<uint64_t>& s) {
  std::string r;
  for (std::size_t i = 0; i < s.size(); ++i) r += (i ? "," : "") + std::to_string(s[i]);
  return r;
}

/// map -> odom from the simulated localization stream, interpolated at a stamp.
class Localization {
 public:
  void add(const sim::SimLocalization& l) {
    q_.push_back(l);
    while (q_.size() > 2 && q_[1].stamp < l.stamp - 10.0) q_.pop_front();
  }
  bool at(double t, Eigen::Isometry3d* out) const {
    if (q_.empty()) return false;
    std::size_t k = 0;
    while (k < q_.size() && q_[k].stamp < t) ++k;
    if (k == 0) {
      *out = q_.front().map_T_odom;
      return true;
    }
    if (k == q_.size()) {
      *out = q_.back().map_T_odom;
      return true;
    }
    const auto& a = q_[k - 1];
    const auto& b = q_[k];
    const double w = b.stamp > a.stamp ? (t - a.stamp) / (b.stamp - a.stamp) : 1.0;
    Eigen::Isometry3d r = Eigen::Isometry3d::Identity();
    r.translation() = (1 - w) * a.map_T_odom.translation() + w * b.map_T_odom.translation();
    r.linear() = Eigen::Quaterniond(a.map_T_odom.linear())
                     .slerp(w, Eigen::Quaterniond(b.map_T_odom.linear()))
                     .toRotationMatrix();
    *out = r;
    return true;
  }
  void clear() { q_.clear(); }

 private:
  std::deque<sim::SimLocalization> q_;
};

/// The simulated operator's chosen areas: raster cells of street (asphalt, paint) or lawn
/// (grass, dry grass) with only that class within `margin` and no primitive footprint.
class ChosenAreas {
 public:
  ChosenAreas(const sim::World& w, double margin) : w_(w) {
    const int nx = w.sizeX(), ny = w.sizeY();
    std::vector<uint8_t> cls(static_cast<std::size_t>(nx) * ny, 0);
    for (int iy = 0; iy < ny; ++iy)
      for (int ix = 0; ix < nx; ++ix) {
        const Material m = w.cellMaterial(ix, iy);
        uint8_t c = 0;
        if (m == Material::Asphalt || m == Material::Paint) c = 1;
        if (m == Material::Grass || m == Material::DryGrass) c = 2;
        cls[static_cast<std::size_t>(iy) * nx + ix] = c;
      }
    // Cells under (or near) a primitive are no flat area.
    for (const sim::Primitive& p : w.primitives()) {
      const double r = std::hypot(p.half.x(), p.half.y()) + margin;
      int ix0, iy0, ix1, iy1;
      if (!cellClamp(p.center.x() - r, p.center.y() - r, &ix0, &iy0) ||
          !cellClamp(p.center.x() + r, p.center.y() + r, &ix1, &iy1))
        continue;
      for (int iy = iy0; iy <= iy1; ++iy)
        for (int ix = ix0; ix <= ix1; ++ix) cls[static_cast<std::size_t>(iy) * nx + ix] = 0;
    }
    // Erode each class by the margin (square window, prefix sums of "not this class").
    const int k = std::max(0, static_cast<int>(std::ceil(margin / w.resolution())));
    label_.assign(cls.size(), 0);
    std::vector<uint32_t> sum(static_cast<std::size_t>(nx + 1) * (ny + 1));
    for (uint8_t c = 1; c <= 2; ++c) {
      for (int iy = 0; iy < ny; ++iy)
        for (int ix = 0; ix < nx; ++ix)
          sum[static_cast<std::size_t>(iy + 1) * (nx + 1) + ix + 1] =
              (cls[static_cast<std::size_t>(iy) * nx + ix] != c) +
              sum[static_cast<std::size_t>(iy) * (nx + 1) + ix + 1] +
              sum[static_cast<std::size_t>(iy + 1) * (nx + 1) + ix] -
              sum[static_cast<std::size_t>(iy) * (nx + 1) + ix];
      for (int iy = k; iy < ny - k; ++iy)
        for (int ix = k; ix < nx - k; ++ix) {
          const auto S = [&](int x, int y) { return sum[static_cast<std::size_t>(y) * (nx + 1) + x]; };
          const uint32_t bad = S(ix + k + 1, iy + k + 1) - S(ix - k, iy + k + 1) -
                               S(ix + k + 1, iy - k) + S(ix - k, iy - k);
          if (bad == 0) label_[static_cast<std::size_t>(iy) * nx + ix] = c;
        }
    }
  }
  /// 0 = not in a chosen area, 1 = street area, 2 = lawn area.
  int at(double x, double y) const {
    int ix, iy;
    if (!w_.cellOf(x, y, &ix, &iy)) return 0;
    return label_[static_cast<std::size_t>(iy) * w_.sizeX() + ix];
  }

 private:
  bool cellClamp(double x, double y, int* ix, int* iy) const {
    const double fx = std::floor((x - w_.originX()) / w_.resolution());
    const double fy = std::floor((y - w_.originY()) / w_.resolution());
    *ix = static_cast<int>(std::min<double>(std::max(0.0, fx), w_.sizeX() - 1));
    *iy = static_cast<int>(std::min<double>(std::max(0.0, fy), w_.sizeY() - 1));
    return true;
  }
  const sim::World& w_;
  std::vector<uint8_t> label_;
};

/// --canopy: the grass canopy of every simulated world (training and judged alike).
std::string g_canopy_file;

/// The campus platform's drives on other seeds, labelled by chosen areas (or per-beam truth).
bool collectCampusTraining(const std::vector<uint64_t>& seeds, double duration,
                           const std::string& labels, double margin, double max_range,
                           std::size_t stride, const SweepAssemblerConfig& assembler, bool quiet,
                           RemissionTrainingSet* out, SimSweepInfo* info, std::string* err) {
  for (uint64_t s : seeds) {
    std::unique_ptr<sim::World> world;
    std::unique_ptr<ChosenAreas> areas;
    Localization loc;
    SimSweepConfig sc;
    sc.scenario = "campus";
    sc.seed = s;
    sc.duration = duration;
    sc.assembler = assembler;
    sc.canopy_file = g_canopy_file;
    sc.on_world = [&](const sim::World& w) {
      world.reset(new sim::World(w));
      if (labels == "areas") areas.reset(new ChosenAreas(*world, margin));
    };
    sc.on_localization = [&](const sim::SimLocalization& l) { loc.add(l); };
    sc.progress = [&](double t, double total) {
      if (!quiet && std::fmod(t, 60.0) < 1.0)
        std::fprintf(stderr, "  training drive seed %llu: %.0f / %.0f s\n",
                     static_cast<unsigned long long>(s), t, total);
    };
    std::size_t counter = 0, veg = 0, street = 0;
    const auto cb = [&](const Sweep& sw, const std::vector<Material>& truth) {
      Eigen::Isometry3d map_T_odom;
      if (!loc.at(0.5 * (sw.stamp_begin + sw.stamp_end), &map_T_odom)) return;
      for (std::size_t k = 0; k < sw.points.size(); ++k) {
        const SweepPoint& p = sw.points[k];
        if (!p.valid() || !(p.range <= max_range) || !std::isfinite(p.incidence) ||
            !std::isfinite(p.remission))
          continue;
        int label = -1;
        if (labels == "areas") {
          const Eigen::Vector3d m = map_T_odom * Eigen::Vector3d(p.x, p.y, p.z);
          const int a = areas->at(m.x(), m.y());
          if (a) label = a == 2 ? 1 : 0;
        } else {
          if (isVegetation(truth[k])) label = 1;
          if (isStreet(truth[k])) label = 0;
        }
        if (label < 0 || (counter++ % stride) != 0) continue;
        out->X.push_back({p.range, p.incidence, p.remission});
        out->y.push_back(label);
        (label ? veg : street)++;
      }
    };
    if (!simulateSweeps(sc, cb, info, err)) return false;
    if (!quiet)
      std::fprintf(stderr, "training drive campus seed %llu: %llu sweeps, %zu vegetation + %zu "
                   "street samples\n", static_cast<unsigned long long>(s),
                   static_cast<unsigned long long>(info->sweeps), veg, street);
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  uint64_t seed = 1;
  std::string model_from = "campus", model_in, labels = "areas", save_model, save_map, errors_out;
  std::string point_errors_out;
  std::vector<uint64_t> train_seeds, vibration_seeds;
  double train_duration = 300.0, duration = 0.0, margin = 0.5, max_range = 5.0;
  int threads = 2;
  int grid[4] = {0, 0, 0, 0};
  bool have_grid = false;
  vegetation_nav::tools::ConfigValues config_values;
  bool full_grid = false, quiet = false, ray_casting = false, exclude_curb = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] { return vegetation_nav::tools::argValue(argc, argv, &i, a); };
    if (a == "--seed")
      seed = vegetation_nav::tools::argUint(next());
    else if (a == "--model-from")
      model_from = next();
    else if (a == "--model")
      model_in = next();
    else if (a == "--train-seeds")
      train_seeds = seedList(next());
    else if (a == "--vibration-seeds")
      vibration_seeds = seedList(next());
    else if (a == "--train-duration")
      train_duration = vegetation_nav::tools::argDouble(next());
    else if (a == "--labels")
      labels = next();
    else if (a == "--area-margin")
      margin = vegetation_nav::tools::argDouble(next());
    else if (a == "--duration")
      duration = vegetation_nav::tools::argDouble(next());
    else if (a == "--threads")
      threads = vegetation_nav::tools::argInt(next());
    else if (a == "--full-grid")
      full_grid = true;
    else if (a == "--grid") {
      vegetation_nav::tools::argGrid(next(), &grid[0], &grid[1], &grid[2], &grid[3]);
      have_grid = true;
    } else if (vegetation_nav::tools::configArg(argc, argv, &i, &config_values))
      continue;
    else if (a == "--ray-casting")
      ray_casting = true;
    else if (a == "--exclude-curb")
      exclude_curb = true;
    else if (a == "--save-model")
      save_model = next();
    else if (a == "--save-map")
      save_map = next();
    else if (a == "--write-errors")
      errors_out = next();
    else if (a == "--write-point-errors")
      point_errors_out = next();
    else if (a == "--canopy")
      g_canopy_file = next();
    else if (a == "--quiet")
      quiet = true;
    else if (a == "-h" || a == "--help") {
      usage();
      return 0;
    } else {
      std::fprintf(stderr, "evaluate_map: unknown argument '%s'\n", a.c_str());
      usage();
      return 2;
    }
  }
  if (model_from != "campus" && model_from != "pioneer") {
    std::fprintf(stderr, "evaluate_map: --model-from must be 'campus' or 'pioneer'\n");
    return 2;
  }
  if (labels != "areas" && labels != "truth") {
    std::fprintf(stderr, "evaluate_map: --labels must be 'areas' or 'truth'\n");
    return 2;
  }
  if (!(margin >= 0 && train_duration >= 0 && duration >= 0 && threads >= 1)) {
    std::fprintf(stderr, "evaluate_map: bad --area-margin/--train-duration/--duration/--threads\n");
    return 2;
  }
  // --set / --config: the scan front end's assembler (incl. normals/...) and the map.
  SweepAssemblerConfig assembler;
  VegetationMapConfig mc;
  {
    std::string why;
    for (const auto& kv : config_values)
      if (kv.first.rfind("sweep_assembler/", 0) != 0 && kv.first.rfind("vegetation_map/", 0) != 0) {
        std::fprintf(stderr, "evaluate_map: --set %s: names start with sweep_assembler/ or "
                     "vegetation_map/\n", kv.first.c_str());
        return 2;
      }
    if (!applyConfigValues(vegetation_nav::tools::configSection(config_values, "sweep_assembler/"),
                           "sweep_assembler", &assembler, &why) ||
        !applyConfigValues(vegetation_nav::tools::configSection(config_values, "vegetation_map/"),
                           "vegetation_map", &mc, &why)) {
      std::fprintf(stderr, "evaluate_map: %s\n", why.c_str());
      return 2;
    }
    if (ray_casting) mc.ray_casting = true;
  }
  const NormalConfig& normals = assembler.normals;
  if (train_seeds.empty()) train_seeds = {seed + 100, seed + 101};
  if (vibration_seeds.empty()) vibration_seeds = {seed + 200, seed + 201};
  for (uint64_t s : train_seeds)
    if (s == seed && model_from == "campus" && model_in.empty()) {
      std::fprintf(stderr, "evaluate_map: training seeds must differ from --seed\n");
      return 2;
    }
  const double t0 = now();
  std::string err;

  // ------------------------------------------------------------------ the remission model
  RemissionClassifierConfig rc;
  rc.max_range = max_range;
  RemissionClassifier clf(rc);
  std::string model_desc;
  std::size_t train_veg = 0, train_street = 0;
  double train_label_agreement = -1.0;
  std::shared_ptr<const SvmClassifier> svm;
  RemissionCoverage coverage;
  SimSweepInfo train_info;
  if (!model_in.empty()) {
    if (!clf.load(model_in, &err)) {
      std::fprintf(stderr, "evaluate_map: %s\n", err.c_str());
      return 1;
    }
    model_desc = "file " + model_in;
  } else {
    RemissionTrainingSet set;
    if (model_from == "campus") {
      std::fprintf(stderr,
                   "evaluate_map: campus model: Powerbot drives on campus seeds %s (%.0f s each), "
                   "labels from %s\n",
                   joinSeeds(train_seeds).c_str(), train_duration,
                   labels == "areas" ? "chosen street-only / lawn-only areas" : "per-beam truth");
      if (!collectCampusTraining(train_seeds, train_duration, labels, margin, max_range, 10, assembler,
                                 quiet, &set, &train_info, &err)) {
        std::fprintf(stderr, "evaluate_map: campus training drive: %s\n", err.c_str());
        return 1;
      }
      model_desc = labels == "areas" ? "campus_powerbot_chosen_areas" : "campus_powerbot_beam_truth";
    } else {
      std::fprintf(stderr,
                   "evaluate_map: Pioneer 2AT self-supervised model: vibration classifier on "
                   "vibration seeds %s, labels on training-scenario seeds %s\n",
                   joinSeeds(vibration_seeds).c_str(), joinSeeds(train_seeds).c_str());
      SelfSupervisedRemissionConfig ssc;
      ssc.vibration_seeds = vibration_seeds;
      ssc.training_seeds = train_seeds;
      ssc.assembler = assembler;
      ssc.canopy_file = g_canopy_file;
      ssc.max_range = max_range;
      ssc.threads = threads;
      if (!selfSupervisedRemissionSet(ssc, &set, &err,
                                      [](const std::string& m) { std::fprintf(stderr, "%s\n", m.c_str()); })) {
        std::fprintf(stderr, "evaluate_map: %s\n", err.c_str());
        return 1;
      }
      train_label_agreement = set.label_agreement;
      model_desc = "pioneer2at_self_supervised";
    }
    RemissionModelTrainConfig tc;
    tc.svm.threads = threads;
    tc.svm.seed = seed * 7919 + 17;
    if (full_grid) tc.svm.log2_step = 1;
    if (have_grid) {
      tc.svm.log2_l_min = grid[0];
      tc.svm.log2_l_max = grid[1];
      tc.svm.log2_c_min = grid[2];
      tc.svm.log2_c_max = grid[3];
    }
    auto progress = [&](const SvmGridPoint& g, std::size_t done, std::size_t total) {
      if (!quiet && (done % 10 == 0 || done == total))
        std::fprintf(stderr, "  svm grid %zu/%zu (log2_l %+.0f log2_c %+.0f cv %.4f)\n", done,
                     total, g.log2_l, g.log2_c, g.cv_accuracy);
    };
    std::fprintf(stderr, "evaluate_map: training the remission SVM on %zu samples\n", set.y.size());
    RemissionModel model;
    if (!trainRemissionModel(set, tc, &model, &err, progress)) {
      std::fprintf(stderr, "evaluate_map: %s\n", err.c_str());
      return 1;
    }
    train_veg = model.vegetation_samples;
    train_street = model.street_samples;
    svm = model.svm;
    coverage = model.coverage;
    if (!clf.setModel(svm, &err, &coverage)) {
      std::fprintf(stderr, "evaluate_map: %s\n", err.c_str());
      return 1;
    }
    if (!save_model.empty() &&
        !svm->save(save_model,
                   RemissionClassifier::modelMetadata(train_info.sensor.empty() ? "lms291"
                                                                                : train_info.sensor,
                                                      model_desc, max_range, &coverage),
                   &err)) {
      std::fprintf(stderr, "evaluate_map: %s\n", err.c_str());
      return 1;
    }
  }
  // The Pioneer model on its own test world (scenario `test`, seed N; curbs left out as in
  // evaluate_remission): shows what the normal settings cost or bring where it was made.
  BinaryConfusion pioneer_test;
  if (model_in.empty() && model_from == "pioneer") {
    SimSweepConfig tc;
    tc.scenario = "test";
    tc.seed = seed;
    tc.assembler = assembler;
    tc.canopy_file = g_canopy_file;
    std::vector<float> pt;
    RemissionStats rs;
    const float prior = static_cast<float>(rc.prior);
    if (!simulateSweeps(
            tc,
            [&](const Sweep& sw, const std::vector<Material>& truth) {
              clf.classify(sw, &pt, &rs);
              for (std::size_t k = 0; k < sw.points.size(); ++k) {
                const Material m = truth[k];
                if (pt[k] == prior || m == Material::Curb) continue;
                if (isVegetation(m) || isStreet(m)) pioneer_test.add(isVegetation(m), pt[k] >= 0.5f);
              }
            },
            nullptr, &err)) {
      std::fprintf(stderr, "evaluate_map: Pioneer test world: %s\n", err.c_str());
      return 1;
    }
  }
  const double t_model = now();

  // ------------------------------------------------------------- the campus drive, mapped
  VegetationMap map(mc);
  std::unique_ptr<sim::World> world;
  Localization loc;
  BinaryConfusion points;
  MaterialConfusion point_materials;
  ErrorsByBorderDistance point_border(0.1, 1.0);
  std::unique_ptr<BorderDistanceMap> border;
  SeenColumns seen;  // columns hit by a point within max_range
  RemissionStats rstats;
  std::vector<float> p;
  double t_classify = 0, t_insert = 0, t_layers = 0;
  uint64_t sweeps_without_pose = 0;
  FILE* pf = point_errors_out.empty() ? nullptr : std::fopen(point_errors_out.c_str(), "w");
  if (pf)
    std::fprintf(pf, "x,y,z,range,incidence,remission,p_vegetation,material,wrong,border_m,beam,"
                     "scan\n");
  uint64_t point_counter = 0;
  SimSweepConfig sc;
  sc.scenario = "campus";
  sc.seed = seed;
  sc.duration = duration;
  sc.assembler = assembler;
  sc.canopy_file = g_canopy_file;
  sc.on_world = [&](const sim::World& w) {
    world.reset(new sim::World(w));
    border.reset(new BorderDistanceMap(*world));
  };
  sc.on_localization = [&](const sim::SimLocalization& l) { loc.add(l); };
  sc.progress = [&](double t, double total) {
    if (!quiet && std::fmod(t, 60.0) < 1.0)
      std::fprintf(stderr, "evaluate_map: campus seed %llu: %.0f / %.0f s simulated, %llu sweeps "
                   "mapped\n", static_cast<unsigned long long>(seed), t, total,
                   static_cast<unsigned long long>(map.stats().sweeps));
  };
  const auto on_sweep = [&](const Sweep& sw, const std::vector<Material>& truth) {
    Eigen::Isometry3d map_T_odom;
    if (!loc.at(0.5 * (sw.stamp_begin + sw.stamp_end), &map_T_odom)) {
      ++sweeps_without_pose;
      return;
    }
    double ta = now();
    clf.classify(sw, &p, &rstats);
    double tb = now();
    t_classify += tb - ta;
    map.insertSweep(sw, p, map_T_odom);
    ta = now();
    t_insert += ta - tb;
    map.updateLayers();
    t_layers += now() - ta;
    const float prior = static_cast<float>(rc.prior);
    for (std::size_t k = 0; k < sw.points.size(); ++k) {
      const SweepPoint& pt = sw.points[k];
      if (!pt.valid() || !(pt.range <= max_range)) continue;
      const Eigen::Vector3d m = map_T_odom * Eigen::Vector3d(pt.x, pt.y, pt.z);
      seen.add(map, m.x(), m.y(), m.z());
      if (p[k] == prior) continue;  // no evidence
      const Material mat = truth[k];
      if (exclude_curb && mat == Material::Curb) continue;
      const bool pred = p[k] >= 0.5f;
      point_materials.add(mat, pred);
      if (!isVegetation(mat) && !isStreet(mat)) continue;
      points.add(isVegetation(mat), pred);
      const double bd = border->at(m.x(), m.y());
      point_border.add(bd, isVegetation(mat), pred);
      const bool wrong = pred != isVegetation(mat);
      // every wrong point and every 50th right one: the features behind the errors
      if (pf && (wrong || point_counter++ % 50 == 0))
        std::fprintf(pf, "%.3f,%.3f,%.3f,%.3f,%.4f,%.0f,%.4f,%s,%d,%.3f,%u,%u\n", m.x(), m.y(),
                     m.z(), pt.range, pt.incidence, pt.remission, p[k], sim::materialName(mat),
                     wrong ? 1 : 0, bd, pt.beam, pt.scan);
    }
  };
  SimSweepInfo info;
  std::fprintf(stderr, "evaluate_map: mapping campus seed %llu (%s)\n",
               static_cast<unsigned long long>(seed), model_desc.c_str());
  if (!simulateSweeps(sc, on_sweep, &info, &err)) {
    std::fprintf(stderr, "evaluate_map: campus drive: %s\n", err.c_str());
    return 1;
  }
  const double t_drive = now();
  if (pf) std::fclose(pf);

  // --------------------------------------------------------------------- map scoring
  std::fprintf(stderr, "evaluate_map: scoring %zu map columns seen within %.1f m\n", seen.size(),
               max_range);
  ErrorsByBorderDistance cell_border(0.1, 1.0);
  uint64_t layer_mismatches = 0;
  FILE* ef = errors_out.empty() ? nullptr : std::fopen(errors_out.c_str(), "w");
  if (ef) std::fprintf(ef, "x,y,z,truth,material,veg_subcells,p_vegetation,count,border_m\n");
  const MapLayers& layers = map.layers();
  MapScoreOptions score_options;
  score_options.exclude_curb = exclude_curb;
  const MapScore score = scoreMap(
      map, *world, seen, score_options,
      [&](const SurfacePatch& s, ColumnState st) {
        // the incrementally maintained layers must agree with a fresh extraction
        int lx, ly;
        if (layers.vegetation.cellOf(s.x, s.y, &lx, &ly)) {
          const int8_t v = s.count ? static_cast<int8_t>(std::lround(100.0 * s.p_vegetation)) : -1;
          if (layers.vegetation.at(lx, ly) != v || layers.state.at(lx, ly) != uint8_t(st))
            ++layer_mismatches;
        } else {
          ++layer_mismatches;
        }
      },
      [&](const SurfacePatch& s, const ColumnTruth& t, bool truth_veg, bool pred) {
        const double bd = border->at(s.x, s.y);
        cell_border.add(bd, truth_veg, pred);
        if (ef && pred != truth_veg)
          std::fprintf(ef, "%.3f,%.3f,%.3f,%d,%s,%d,%.4f,%u,%.3f\n", s.x, s.y, s.z, truth_veg,
                       sim::materialName(t.majority), t.veg, s.p_vegetation, s.count, bd);
      });
  if (ef) std::fclose(ef);
  if (!save_map.empty() && !map.save(save_map, &err))
    std::fprintf(stderr, "evaluate_map: %s\n", err.c_str());
  const double t_end = now();

  // --------------------------------------------------------------------------- report
  const VegetationMapStats& ms = map.stats();
  std::printf("seed: %llu\n", static_cast<unsigned long long>(seed));
  std::printf("scenario: campus\nplatform: %s\ntilt_mode: %s\n", info.platform.c_str(),
              info.tilt_mode.c_str());
  std::printf("model_from: %s\n", model_in.empty() ? model_from.c_str() : "file");
  std::printf("model: %s\n", model_desc.c_str());
  if (model_in.empty()) {
    if (model_from == "campus") {
      std::printf("train_scenario: campus\ntrain_seeds: %s\ntrain_duration_s: %g\n",
                  joinSeeds(train_seeds).c_str(), train_duration);
      std::printf("train_labels: %s\n", labels == "areas"
                                            ? "chosen_areas (street-only / lawn-only areas, no "
                                              "per-beam truth)"
                                            : "per_beam_simulator_truth");
      if (labels == "areas") std::printf("area_margin_m: %g\n", margin);
    } else {
      std::printf("train_scenario: training (Pioneer 2AT, nodding)\ntrain_seeds: %s\n",
                  joinSeeds(train_seeds).c_str());
      std::printf("vibration_seeds: %s\n", joinSeeds(vibration_seeds).c_str());
      std::printf("train_labels: self_supervised_vibration\ntrain_label_agreement: %.6f\n",
                  train_label_agreement);
      std::printf("pioneer_test_points: %llu\npioneer_test_precision: %.6f\n"
                  "pioneer_test_recall: %.6f\n",
                  static_cast<unsigned long long>(pioneer_test.total()), pioneer_test.precision(),
                  pioneer_test.recall());
    }
    std::printf("train_vegetation: %zu\ntrain_street: %zu\n", train_veg, train_street);
    std::printf("svm_log2_l: %g\nsvm_log2_c: %g\nsvm_cv_accuracy: %.6f\n", svm->log2L(),
                svm->log2C(), svm->cvAccuracy());
    std::printf("coverage_occupied_share: %.4f\n", coverage.occupiedShare());
  }
  std::printf("sweeps: %llu\nsweeps_misaligned: %llu\nsweeps_without_pose: %llu\n",
              static_cast<unsigned long long>(info.sweeps),
              static_cast<unsigned long long>(info.sweeps_misaligned),
              static_cast<unsigned long long>(sweeps_without_pose));
  std::printf("normal_min_planarity: %g\nnormal_gate_factor: %g\nnormal_min_gate: %g\n",
              normals.min_planarity, normals.gate_factor, normals.min_gate);
  std::printf("ray_casting: %d\nexclude_curb: %d\n", ray_casting ? 1 : 0, exclude_curb ? 1 : 0);
  std::printf("points_classified: %llu\npoints_uncovered: %llu\npoints_outside_box: %llu\n",
              static_cast<unsigned long long>(rstats.classified),
              static_cast<unsigned long long>(rstats.uncovered),
              static_cast<unsigned long long>(rstats.outside_box));
  std::fputs(score.report().c_str(), stdout);
  std::printf("map_layer_mismatches: %llu\n", static_cast<unsigned long long>(layer_mismatches));
  std::printf("point_count: %llu\n", static_cast<unsigned long long>(points.total()));
  std::printf("point_precision: %.6f\npoint_recall: %.6f\npoint_accuracy: %.6f\n",
              points.precision(), points.recall(), points.accuracy());
  std::printf("point_false_positives: %llu\npoint_false_negatives: %llu\n",
              static_cast<unsigned long long>(points.fp), static_cast<unsigned long long>(points.fn));
  std::printf("%s", cell_border.report("map_border_").c_str());
  std::printf("%s", point_materials.report("point_material_").c_str());
  std::printf("%s", point_border.report("point_border_").c_str());
  std::printf("map_leaves: %zu\nmap_bytes_per_voxel: %.2f\n", map.tree().getNumLeafNodes(),
              map.bytesPerVoxel());
  std::printf("map_points_inserted: %llu\nmap_points_no_evidence: %llu\n"
              "map_points_at_transition: %llu\n",
              static_cast<unsigned long long>(ms.points_inserted),
              static_cast<unsigned long long>(ms.points_no_evidence),
              static_cast<unsigned long long>(ms.points_at_transition));
  std::printf("time_model_s: %.1f\ntime_drive_s: %.1f\ntime_classify_s: %.2f\n"
              "time_insert_s: %.2f\ntime_layers_s: %.2f\ntime_score_s: %.1f\n",
              t_model - t0, t_drive - t_model, t_classify, t_insert, t_layers, t_end - t_drive);
  return 0;
}
