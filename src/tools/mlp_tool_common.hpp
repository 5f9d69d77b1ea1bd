#pragma once
// Shared by train_mlp and evaluate_mlp: pattern collection from simulated Hata-Wolf worlds
// (through the TraversabilityGrid core), the truth-labelled remission model for the
// height-vs-remission comparison, and the learning-curve plot (paper Fig. 6) via gnuplot.
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "tool_args.hpp"
#include "vegetation_nav/core/datasets/remission_dataset.hpp"
#include "vegetation_nav/core/datasets/remission_model.hpp"
#include "vegetation_nav/core/learning/svm.hpp"
#include "vegetation_nav/core/remission/remission_classifier.hpp"
#include "vegetation_nav/core/traversability/terrain_dataset.hpp"
#include "vegetation_nav/core/traversability/terrain_mlp.hpp"

namespace vegetation_nav {
namespace tools {

/// Comma-separated non-negative integers (exits with status 2 on junk).
inline std::vector<uint64_t> argUintList(const std::string& v) {
  std::vector<uint64_t> out;
  std::stringstream ss(v);
  std::string tok;
  while (std::getline(ss, tok, ',')) out.push_back(argUint(tok));
  if (out.empty()) badNumber(v, "a list of non-negative integers");
  return out;
}

/// Settings shared by both tools (the grid the nodelet would run, the truth, the patterns).
struct MlpToolSettings {
  TerrainDriveConfig drive;
  std::size_t train_patterns = 628;       ///< paper: 628
  std::size_t validation_patterns = 363;  ///< paper: 363
  std::vector<int> hidden = {4, 8, 16, 32};
  TerrainMlpConfig mlp;
  double duration = 0.0;  ///< [s] per world, 0 = whole path
  /// Patterns also from unanimous cells beside another class (patternOf's include_borders):
  /// the two sides of a step. Off: it helped on some worlds and cost on others
  /// (docs/traversability.md).
  bool border_patterns = false;
  bool quiet = false;
  ConfigValues grid_values;  ///< --set NAME=VALUE / --config FILE for the grid's fields
};

/// Parses the options both tools share; returns false if `a` is not one of them.
inline bool parseSharedOption(const std::string& a, int argc, char** argv, int* i,
                              MlpToolSettings* s) {
  auto next = [&] { return argValue(argc, argv, i, a); };
  if (configArg(argc, argv, i, &s->grid_values)) return true;
  if (a == "--hidden") {
    s->hidden.clear();
    for (uint64_t h : argUintList(next())) s->hidden.push_back(static_cast<int>(h));
  } else if (a == "--epochs")
    s->mlp.epochs = argInt(next());
  else if (a == "--learning-rate")
    s->mlp.learning_rate = argDouble(next());
  else if (a == "--momentum")
    s->mlp.momentum = argDouble(next());
  else if (a == "--mlp-seed")
    s->mlp.seed = argUint(next());
  else if (a == "--majority-truth")
    s->drive.truth.severest = false;
  else if (a == "--truth-samples")
    s->drive.truth.samples_per_axis = argInt(next());
  else if (a == "--border-patterns")
    s->border_patterns = true;
  else if (a == "--input-asinh-scale")
    s->mlp.input_asinh_scale_m = argDouble(next());
  else if (a == "--train-patterns")
    s->train_patterns = argUint(next());
  else if (a == "--validation-patterns")
    s->validation_patterns = argUint(next());
  else if (a == "--phi")
    s->drive.grid.phi_m = s->drive.truth.phi_m = argDouble(next());
  else if (a == "--resolution")
    s->drive.grid.resolution_m = argDouble(next());
  else if (a == "--max-range")
    s->drive.grid.max_range_m = argDouble(next());
  else if (a == "--duration")
    s->duration = argDouble(next());
  else if (a == "--canopy")
    s->drive.sim.canopy_file = next();
  else if (a == "--max-residual")
    s->drive.sim.assembler.normals.max_residual = argDouble(next());
  else if (a == "--max-residual-far")
    s->drive.sim.assembler.normals.max_residual_far = argDouble(next());
  else if (a == "--quiet")
    s->quiet = true;
  else
    return false;
  return true;
}

inline const char* sharedUsage() {
  return "  --hidden LIST          hidden layer sizes (default 4,8,16,32)\n"
         "  --epochs N             training epochs (default 3000; paper: 8000 cycles)\n"
         "  --learning-rate X      backpropagation step (default 0.2)\n"
         "  --momentum X           (default 0.5)\n"
         "  --mlp-seed N           initial weights and pattern order (default: --seed)\n"
         "  --majority-truth       a cell's truth is its samples' majority (default: the most\n"
         "                         severe class in it, as the grid's largest height)\n"
         "  --truth-samples N      truth samples per cell edge (default 5)\n"
         "  --border-patterns      patterns also from unanimous cells beside another class\n"
         "                         (default: interior cells only)\n"
         "  --input-asinh-scale M  inputs enter as asinh(h / M) (default 0.005 m; 0 = linear)\n"
         "  --train-patterns N     (default 628, as the paper)\n"
         "  --validation-patterns N (default 363, as the paper)\n"
         "  --phi M                traversability threshold (default 0.10 m)\n"
         "  --resolution M         grid cell (default 0.05 m)\n"
         "  --max-range M          grid points within M of the robot (default 5 m; 0 = all)\n"
         "  --duration S           simulate only S seconds per world (0 = whole path)\n"
         "  --canopy FILE          grass canopy (config/sim_canopy_opaque.yaml: opaque top)\n"
         "  --max-residual M --max-residual-far M   the sweeps' normals/max_residual(_far)\n"
         "  --set NAME=VALUE       any TraversabilityGrid parameter (docs/traversability.md),\n"
         "                         e.g. --set line_ground_reference=false; --config FILE.yaml\n"
         "  --quiet                less progress on stderr\n";
}

/// Applies --set / --config to the grid, then validates everything.
inline bool validateSettings(MlpToolSettings& s, std::string* why) {
  if (!s.grid_values.empty() &&
      !applyConfigValues(s.grid_values, "--set/--config", &s.drive.grid, why))
    return false;
  s.drive.truth.phi_m = s.drive.grid.phi_m;  // the truth's step threshold follows the grid's
  if (!s.drive.validate(why)) return false;
  for (int h : s.hidden) {
    TerrainMlpConfig c = s.mlp;
    c.hidden = h;
    if (!c.validate(why)) return false;
  }
  if (s.train_patterns < 3 || s.validation_patterns < 3) {
    *why = "need at least 3 training and 3 validation patterns";
    return false;
  }
  return true;
}

/// What one training world gives: the interior cells' patterns and (optionally) the
/// truth-labelled laser points for a remission model.
struct WorldPatterns {
  std::vector<TerrainPattern> pool;
  std::vector<LabelledPoint> points;
  TerrainDriveInfo info;
};

inline bool collectWorld(const MlpToolSettings& s, uint64_t seed, bool want_points,
                         double remission_range, WorldPatterns* out, std::string* err) {
  TerrainDriveConfig c = s.drive;
  c.sim.seed = seed;
  c.sim.duration = s.duration;
  const bool quiet = s.quiet;
  c.sim.progress = [quiet, seed](double t, double total) {
    if (!quiet && std::fmod(t, 60.0) < 1.0)
      std::fprintf(stderr, "  world %llu: %.0f / %.0f s simulated\n",
                   static_cast<unsigned long long>(seed), t, total);
  };
  constexpr uint64_t kPointStride = 32;
  uint64_t counter = 0;
  if (want_points)
    c.on_sweep = [&](const Sweep& sw, const std::vector<Material>& truth, const SimSweepInfo& in) {
      const std::size_t first = out->points.size();
      collectLabelledPoints(sw, truth, in.angle_min, in.angle_increment, remission_range,
                            &out->points);
      // The curb is the street/grass border, left out of training as in evaluate_remission;
      // one point in kPointStride is plenty for an SVM trained on 20,000 (and keeps memory low).
      std::size_t keep = first;
      for (std::size_t k = first; k < out->points.size(); ++k)
        if (out->points[k].material != Material::Curb && counter++ % kPointStride == 0)
          out->points[keep++] = out->points[k];
      out->points.resize(keep);
    };
  TerrainPattern p;
  return simulateTerrainCells(
      c,
      [&](const TerrainCellSample& cell) {
        if (patternOf(cell, &p, s.border_patterns)) out->pool.push_back(p);
      },
      &out->info, err);
}

/// A remission SVM trained on simulator-truth labels (fixed-tilt geometry of the hata worlds:
/// the self-supervised labels need the wheels on grass, which the hata path never is).
inline std::shared_ptr<RemissionClassifier> trainTruthRemission(
    const std::vector<LabelledPoint>& points, uint64_t seed, double max_range, bool quiet,
    std::string* err, double* cv_accuracy) {
  std::vector<std::vector<double>> X;
  std::vector<int> y;
  X.reserve(points.size());
  for (const LabelledPoint& p : points) {
    X.push_back({p.range, p.incidence, p.remission});
    y.push_back(p.label);
  }
  // The tools' defaults (the coarse grid: the comparison needs a good model, not the best one).
  SvmTrainConfig tc = RemissionModelTrainConfig().svm;
  tc.seed = seed * 7919 + 17;
  const SvmClassifier::Progress progress = [quiet](const SvmGridPoint& g, std::size_t done,
                                                   std::size_t total) {
    if (!quiet || done == total)
      std::fprintf(stderr, "remission SVM grid %zu/%zu log2_l %+.0f log2_c %+.0f cv %.4f\n", done,
                   total, g.log2_l, g.log2_c, g.cv_accuracy);
  };
  std::shared_ptr<const SvmClassifier> svm(SvmClassifier::train(X, y, tc, progress, err));
  if (!svm) return nullptr;
  if (cv_accuracy) *cv_accuracy = svm->cvAccuracy();
  RemissionClassifierConfig rc;
  rc.max_range = max_range;
  auto clf = std::make_shared<RemissionClassifier>(rc);
  const RemissionCoverage cov = RemissionCoverage::forModel(*svm, X, RemissionCoverageConfig());
  if (!clf->setModel(svm, err, &cov)) return nullptr;
  return clf;
}

/// What a model file records about its training (besides the weights).
inline std::map<std::string, std::string> modelMetadata(const MlpToolSettings& s,
                                                        const std::vector<uint64_t>& seeds,
                                                        const std::vector<TerrainPattern>& train,
                                                        const std::vector<TerrainPattern>& val,
                                                        const MlpLearningCurve& curve) {
  std::map<std::string, std::string> md;
  auto num = [](double v) {
    char b[32];
    std::snprintf(b, sizeof(b), "%.9g", v);
    return std::string(b);
  };
  std::string seed_list;
  for (uint64_t t : seeds) seed_list += (seed_list.empty() ? "" : ",") + std::to_string(t);
  md["train_scenario"] = "hata";
  md["train_seeds"] = seed_list;
  md["resolution_m"] = num(s.drive.grid.resolution_m);
  md["phi_m"] = num(s.drive.grid.phi_m);
  md["grid_max_range_m"] = num(s.drive.grid.max_range_m);
  md["line_ground_reference"] = s.drive.grid.line_ground_reference ? "true" : "false";
  md["training_patterns"] = std::to_string(train.size());
  md["validation_patterns"] = std::to_string(val.size());
  md["epochs"] = std::to_string(curve.train_mse.size());
  md["learning_rate"] = num(s.mlp.learning_rate);
  md["momentum"] = num(s.mlp.momentum);
  md["mlp_seed"] = std::to_string(s.mlp.seed);
  if (!curve.train_mse.empty()) md["final_train_mse"] = num(curve.train_mse.back());
  if (!curve.validation_mse.empty()) md["final_validation_mse"] = num(curve.validation_mse.back());
  return md;
}

/// Paper Fig. 6: training (black) and validation (red) MSE per epoch, one panel per network.
inline bool plotLearningCurves(const std::string& png,
                               const std::vector<std::pair<int, MlpLearningCurve>>& curves,
                               std::string* err) {
  char dir_tmpl[] = "/tmp/mlp_curves_XXXXXX";
  if (!mkdtemp(dir_tmpl)) {
    *err = "mkdtemp failed";
    return false;
  }
  const std::string dir = dir_tmpl;
  std::ofstream gp(dir + "/fig6.gp");
  gp << "set terminal pngcairo size " << 520 * curves.size() << ",420 font ',10'\n"
     << "set output '" << png << "'\n"
     << "set multiplot layout 1," << curves.size() << "\n"
     << "set logscale y\nset yrange [*:1]\nset xlabel 'epoch'\nset ylabel 'MSE'\nset key top right\n"
     << "set grid\n";
  for (const auto& hc : curves) {
    const std::string f = dir + "/h" + std::to_string(hc.first) + ".dat";
    std::ofstream d(f);
    for (std::size_t e = 0; e < hc.second.train_mse.size(); ++e) {
      d << e + 1 << " " << hc.second.train_mse[e];
      d << " " << (e < hc.second.validation_mse.size() ? hc.second.validation_mse[e] : NAN);
      d << "\n";
    }
    gp << "set title 'MLP, " << hc.first << " hidden units'\n"
       << "plot '" << f << "' using 1:2 with lines lw 2 lc rgb 'black' title 'training', '" << f
       << "' using 1:3 with lines lw 2 lc rgb 'red' title 'validation'\n";
  }
  gp << "unset multiplot\n";
  gp.close();
  const std::string cmd = "gnuplot '" + dir + "/fig6.gp'";
  if (std::system(cmd.c_str()) != 0) {
    *err = "'" + cmd + "' failed (is gnuplot installed? scripts/install-deps)";
    return false;
  }
  return true;
}

}  // namespace tools
}  // namespace vegetation_nav
