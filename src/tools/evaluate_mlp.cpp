// Evaluates the Hata-Wolf terrain MLP the way their paper does (Table 1: right / wrong /
// unknown on the validation patterns, for 4, 8, 16 and 32 hidden units; Fig. 6: MSE curves),
// plus the whole held-out scene: the `hata` world of --seed, simulated here, every cell the
// TraversabilityGrid finalizes scored against the simulator's truth (docs/traversability.md).
// Patterns come from hata worlds of other seeds (--train-seeds). The height-only classifier is
// compared with a remission classifier on the same cells (grass vs the path).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "mlp_tool_common.hpp"
#include "tool_args.hpp"
#include "vegetation_nav/core/remission/baselines.hpp"

using namespace vegetation_nav;

namespace {

void usage() {
  std::fprintf(stderr,
               "usage: evaluate_mlp [--seed N] [--train-seeds a,b] [--models PREFIX]\n"
               "         [--remission-model PREFIX | --no-remission] [--plot FIG6.png]\n"
               "         [--map MAP.png] [--curves CURVES.csv] [shared options]\n"
               "  --seed N             held-out world: scenario 'hata', seed N (default 1)\n"
               "  --train-seeds LIST   hata worlds the patterns (and the remission model) come\n"
               "                       from (default N+100,N+101)\n"
               "  --models PREFIX      load PREFIX_h<H>.mlp (train_mlp --output) instead of training\n"
               "  --remission-model P  a remission SVM (train_remission / evaluate_remission\n"
               "                       --save) instead of one trained on the training worlds' truth\n"
               "  --no-remission       skip the remission comparison\n"
               "  --plot FILE.png      learning curves (paper Fig. 6) of the 4 and 32 unit nets\n"
               "  --map FILE.png       held-out scene: truth, method-1 index, MLP classes\n"
               "  --curves FILE.csv    every network's MSE per epoch\n"
               "  --write-cells F.csv  every held-out cell: truth, inputs, decision, remission\n"
               "  --save-models PREFIX write the trained networks as PREFIX_h<H>.mlp\n"
               "%s",
               tools::sharedUsage());
}

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// What is kept of a held-out cell.
struct EvalCell {
  float abs_height, rel_height, index_abs, index_rel, p_vegetation;
  float map_x, map_y, min_range;
  uint32_t remission_points, points;
  TerrainClass truth, truth_majority;
  Material material;
  bool interior, negative;
};

/// What the height-only threshold needs of a held-out cell.
struct HeightCell {
  float abs_height, rel_height;
  TerrainClass truth;
  bool interior;
};

struct Share {
  uint64_t hit = 0, n = 0;
  void add(bool h) {
    ++n;
    hit += h;
  }
  double value() const { return n ? double(hit) / double(n) : 0.0; }
};

bool writeMap(const std::string& png, const std::vector<EvalCell>& cells,
              const std::vector<TerrainClass>& decision, double res, std::string* err) {
  if (cells.empty()) {
    *err = "no cells for the map";
    return false;
  }
  float x0 = cells[0].map_x, x1 = x0, y0 = cells[0].map_y, y1 = y0;
  for (const EvalCell& c : cells) {
    x0 = std::min(x0, c.map_x);
    x1 = std::max(x1, c.map_x);
    y0 = std::min(y0, c.map_y);
    y1 = std::max(y1, c.map_y);
  }
  const int w = static_cast<int>((x1 - x0) / res) + 1, h = static_cast<int>((y1 - y0) / res) + 1;
  if (w > 20000 || h > 20000) {
    *err = "map too large";
    return false;
  }
  const int gap = 6, H = 3 * h + 2 * gap;
  std::vector<unsigned char> img(static_cast<std::size_t>(w) * H * 3, 255);
  auto put = [&](int panel, int ix, int iy, unsigned char r, unsigned char g, unsigned char b) {
    const int row = panel * (h + gap) + (h - 1 - iy);  // north up
    unsigned char* p = &img[(static_cast<std::size_t>(row) * w + ix) * 3];
    p[0] = r;
    p[1] = g;
    p[2] = b;
  };
  auto cls = [&](int panel, int ix, int iy, TerrainClass k) {
    switch (k) {  // the paper's legend: green navigable, blue partially, red non-navigable
      case TerrainClass::Navigable: put(panel, ix, iy, 30, 170, 40); break;
      case TerrainClass::PartiallyNavigable: put(panel, ix, iy, 40, 80, 220); break;
      case TerrainClass::NonNavigable: put(panel, ix, iy, 220, 30, 30); break;
      case TerrainClass::Unknown: put(panel, ix, iy, 0, 0, 0); break;
    }
  };
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const EvalCell& c = cells[i];
    const int ix = static_cast<int>((c.map_x - x0) / res), iy = static_cast<int>((c.map_y - y0) / res);
    if (ix < 0 || ix >= w || iy < 0 || iy >= h) continue;
    cls(0, ix, iy, c.truth);
    // Method-1 index in colour tones (paper 001): green = free, red = index 0, blue = negative.
    if (c.negative) {
      put(1, ix, iy, 40, 80, 220);
    } else {
      const float t = std::max(0.f, std::min(1.f, c.index_abs));
      put(1, ix, iy, static_cast<unsigned char>(220 * (1 - t)), static_cast<unsigned char>(180 * t),
          30);
    }
    cls(2, ix, iy, decision[i]);
  }
  const std::string ppm = png + ".ppm";
  {
    std::ofstream f(ppm, std::ios::binary);
    f << "P6\n" << w << " " << H << "\n255\n";
    f.write(reinterpret_cast<const char*>(img.data()), static_cast<std::streamsize>(img.size()));
    if (!f) {
      *err = "cannot write " + ppm;
      return false;
    }
  }
  const std::string cmd = "/usr/bin/convert '" + ppm + "' '" + png + "'";
  const int rc = std::system(cmd.c_str());
  std::remove(ppm.c_str());
  if (rc != 0) {
    *err = "'" + cmd + "' failed";
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  tools::MlpToolSettings s;
  uint64_t seed = 1;
  std::vector<uint64_t> train_seeds;
  std::string models, remission_model, plot, map_png, curves_csv, cells_csv, save_models;
  bool no_remission = false, mlp_seed_given = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] { return tools::argValue(argc, argv, &i, a); };
    if (a == "--mlp-seed") mlp_seed_given = true;
    if (tools::parseSharedOption(a, argc, argv, &i, &s)) continue;
    if (a == "--seed")
      seed = tools::argUint(next());
    else if (a == "--train-seeds")
      train_seeds = tools::argUintList(next());
    else if (a == "--models")
      models = next();
    else if (a == "--remission-model")
      remission_model = next();
    else if (a == "--no-remission")
      no_remission = true;
    else if (a == "--plot")
      plot = next();
    else if (a == "--map")
      map_png = next();
    else if (a == "--curves")
      curves_csv = next();
    else if (a == "--write-cells")
      cells_csv = next();
    else if (a == "--save-models")
      save_models = next();
    else if (a == "-h" || a == "--help") {
      usage();
      return 0;
    } else {
      std::fprintf(stderr, "evaluate_mlp: unknown argument '%s'\n", a.c_str());
      usage();
      return 2;
    }
  }
  if (train_seeds.empty()) train_seeds = {seed + 100, seed + 101};
  if (!mlp_seed_given) s.mlp.seed = seed;
  for (uint64_t t : train_seeds)
    if (t == seed) {
      std::fprintf(stderr, "evaluate_mlp: training seeds must differ from --seed\n");
      return 2;
    }
  std::string err;
  if (!tools::validateSettings(s, &err)) {
    std::fprintf(stderr, "evaluate_mlp: %s\n", err.c_str());
    return 2;
  }
  const double t0 = now();
  const double remission_range = RemissionClassifierConfig().max_range;
  const bool train_remission = !no_remission && remission_model.empty();

  // ---- patterns (and remission points) from the training worlds ----
  std::vector<TerrainPattern> pool;
  std::vector<LabelledPoint> points;
  for (uint64_t ts : train_seeds) {
    tools::WorldPatterns w;
    std::fprintf(stderr, "training world hata seed %llu\n", static_cast<unsigned long long>(ts));
    if (!tools::collectWorld(s, ts, train_remission, remission_range, &w, &err)) {
      std::fprintf(stderr, "evaluate_mlp: training world %llu: %s\n",
                   static_cast<unsigned long long>(ts), err.c_str());
      return 1;
    }
    pool.insert(pool.end(), w.pool.begin(), w.pool.end());
    points.insert(points.end(), w.points.begin(), w.points.end());
  }
  std::vector<TerrainPattern> drawn =
      drawBalancedPatterns(pool, s.train_patterns + s.validation_patterns, s.mlp.seed);
  const std::size_t n_train = std::min(s.train_patterns, drawn.size());
  const std::vector<TerrainPattern> train(drawn.begin(), drawn.begin() + n_train);
  const std::vector<TerrainPattern> validation(drawn.begin() + n_train, drawn.end());
  const double t_collect = now();

  // ---- the networks ----
  std::vector<TerrainMlp> nets(s.hidden.size());
  std::vector<MlpLearningCurve> curves(s.hidden.size());
  for (std::size_t k = 0; k < s.hidden.size(); ++k) {
    const int h = s.hidden[k];
    if (!models.empty()) {
      const std::string path = models + "_h" + std::to_string(h) + ".mlp";
      if (!nets[k].load(path, &err)) {
        std::fprintf(stderr, "evaluate_mlp: %s\n", err.c_str());
        return 1;
      }
      if (nets[k].hidden() != h) {
        std::fprintf(stderr, "evaluate_mlp: %s has %d hidden units, not %d\n", path.c_str(),
                     nets[k].hidden(), h);
        return 1;
      }
      // Judged on a world it was trained on? Refuse. Another split of the patterns? Warn:
      // Table 1 would then count some of its training patterns as validation.
      const auto& md = nets[k].metadata();
      const auto ts = md.find("train_seeds");
      std::string mine;
      for (uint64_t t : train_seeds) mine += (mine.empty() ? "" : ",") + std::to_string(t);
      if (ts != md.end()) {
        for (uint64_t t : tools::argUintList(ts->second))
          if (t == seed) {
            std::fprintf(stderr, "evaluate_mlp: %s was trained on hata seed %llu (--seed)\n",
                         path.c_str(), static_cast<unsigned long long>(seed));
            return 2;
          }
      }
      const auto ms = md.find("mlp_seed");
      if (ts == md.end() || ts->second != mine || ms == md.end() ||
          ms->second != std::to_string(s.mlp.seed))
        std::fprintf(stderr,
                     "evaluate_mlp: warning: %s was trained on seeds %s / mlp seed %s, not %s / "
                     "%llu: its validation patterns differ from this run's\n",
                     path.c_str(), ts == md.end() ? "?" : ts->second.c_str(),
                     ms == md.end() ? "?" : ms->second.c_str(), mine.c_str(),
                     static_cast<unsigned long long>(s.mlp.seed));
      continue;
    }
    TerrainMlpConfig c = s.mlp;
    c.hidden = h;
    const bool quiet = s.quiet;
    const int epochs = c.epochs;
    if (!TerrainMlp::train(
            train, validation, c, &nets[k], &curves[k],
            [&](int e, double tm, double vm) {
              if (!quiet && (e % 500 == 0 || e == epochs))
                std::fprintf(stderr, "mlp%d epoch %d train_mse %.5f validation_mse %.5f\n", h, e,
                             tm, vm);
            },
            &err)) {
      std::fprintf(stderr, "evaluate_mlp: mlp%d: %s\n", h, err.c_str());
      return 1;
    }
  }
  const double t_mlp = now();
  if (!save_models.empty() && models.empty())
    for (std::size_t k = 0; k < nets.size(); ++k) {
      const std::string path = save_models + "_h" + std::to_string(s.hidden[k]) + ".mlp";
      if (!nets[k].save(path, tools::modelMetadata(s, train_seeds, train, validation, curves[k]),
                        &err)) {
        std::fprintf(stderr, "evaluate_mlp: %s\n", err.c_str());
        return 1;
      }
    }

  // ---- remission model ----
  std::shared_ptr<RemissionClassifier> remission;
  double remission_cv = 0.0;
  if (!no_remission) {
    if (!remission_model.empty()) {
      remission = std::make_shared<RemissionClassifier>(RemissionClassifierConfig());
      if (!remission->load(remission_model, &err)) {
        std::fprintf(stderr, "evaluate_mlp: %s\n", err.c_str());
        return 1;
      }
    } else {
      std::fprintf(stderr, "training the remission SVM on %zu truth-labelled points\n",
                   points.size());
      remission = tools::trainTruthRemission(points, seed, remission_range, s.quiet, &err,
                                             &remission_cv);
      if (!remission) {
        std::fprintf(stderr, "evaluate_mlp: remission SVM: %s\n", err.c_str());
        return 1;
      }
    }
  }
  const double t_rem = now();

  // ---- the held-out scene ----
  std::vector<EvalCell> cells;
  TerrainDriveConfig dc = s.drive;
  dc.sim.seed = seed;
  dc.sim.duration = s.duration;
  dc.remission = remission.get();
  dc.sim.progress = [&](double t, double total) {
    if (!s.quiet && std::fmod(t, 60.0) < 1.0)
      std::fprintf(stderr, "  held-out world %llu: %.0f / %.0f s simulated\n",
                   static_cast<unsigned long long>(seed), t, total);
  };
  TerrainDriveInfo info;
  std::fprintf(stderr, "held-out world hata seed %llu\n", static_cast<unsigned long long>(seed));
  if (!simulateTerrainCells(
          dc,
          [&](const TerrainCellSample& c) {
            EvalCell e;
            e.abs_height = c.cell.abs_height;
            e.rel_height = c.cell.rel_height;
            e.index_abs = c.cell.index_abs;
            e.index_rel = c.cell.index_rel;
            e.p_vegetation = c.p_vegetation;
            e.remission_points = c.remission_points;
            e.points = c.cell.points;
            e.min_range = c.min_range;
            e.map_x = static_cast<float>(c.map_x);
            e.map_y = static_cast<float>(c.map_y);
            e.truth = c.truth.cls;
            e.truth_majority = c.truth.majority;
            e.material = c.truth.material;
            e.interior = c.truth.interior();
            e.negative = c.cell.negative_obstacle;
            cells.push_back(e);
          },
          &info, &err)) {
    std::fprintf(stderr, "evaluate_mlp: held-out world: %s\n", err.c_str());
    return 1;
  }
  const double t_test = now();

  // ---- figures ----
  std::printf("test_scenario: hata\ntest_seed: %llu\ntrain_seeds:",
              static_cast<unsigned long long>(seed));
  for (uint64_t t : train_seeds) std::printf(" %llu", static_cast<unsigned long long>(t));
  std::printf("\nresolution_m: %g\nphi_m: %g\ngrid_max_range_m: %g\ngrid_size_cells: %d\n",
              s.drive.grid.resolution_m, s.drive.grid.phi_m, s.drive.grid.max_range_m,
              s.drive.grid.size_cells);
  std::printf("mlp_seed: %llu\nepochs: %d\nlearning_rate: %g\nmomentum: %g\n",
              static_cast<unsigned long long>(s.mlp.seed), models.empty() ? s.mlp.epochs : 0,
              s.mlp.learning_rate, s.mlp.momentum);
  std::size_t pool_n[kTerrainClasses] = {}, tr_n[kTerrainClasses] = {}, va_n[kTerrainClasses] = {};
  for (const auto& p : pool) ++pool_n[static_cast<int>(p.label)];
  for (const auto& p : train) ++tr_n[static_cast<int>(p.label)];
  for (const auto& p : validation) ++va_n[static_cast<int>(p.label)];
  std::printf("pattern_pool: %zu\ntrain_patterns: %zu\nvalidation_patterns: %zu\n", pool.size(),
              train.size(), validation.size());
  for (int k = 0; k < kTerrainClasses; ++k) {
    const char* n = terrainClassName(static_cast<TerrainClass>(k));
    std::printf("pattern_pool_%s: %zu\ntrain_patterns_%s: %zu\nvalidation_patterns_%s: %zu\n", n,
                pool_n[k], n, tr_n[k], n, va_n[k]);
  }
  std::printf("# Table 1 (validation patterns, 402040 rule)   right   wrong   unknown\n");
  std::vector<TerrainClass> best_decision;
  std::size_t best = 0;
  double best_vmse = 1e300;
  std::vector<std::vector<TerrainClass>> decisions(nets.size());
  for (std::size_t k = 0; k < nets.size(); ++k) {
    const int h = s.hidden[k];
    const MlpAnalysis a = nets[k].analyze(validation);
    std::printf("#   mlp%-3d %36.4f %7.4f %9.4f\n", h, a.rightShare(), a.wrongShare(),
                a.unknownShare());
    std::printf("mlp%d_right: %.6f\nmlp%d_wrong: %.6f\nmlp%d_unknown: %.6f\n", h, a.rightShare(),
                h, a.wrongShare(), h, a.unknownShare());
    const double tm = nets[k].mse(train), vm = nets[k].mse(validation);
    std::printf("mlp%d_train_mse: %.6g\nmlp%d_validation_mse: %.6g\n", h, tm, h, vm);
    const MlpAnalysis at = nets[k].analyze(train);
    std::printf("mlp%d_train_right: %.6f\n", h, at.rightShare());
    if (vm < best_vmse) {
      best_vmse = vm;
      best = k;
    }
    decisions[k].resize(cells.size());
    MlpAnalysis all, interior;
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const EvalCell& c = cells[i];
      decisions[k][i] = nets[k].classify(c.abs_height, c.rel_height);
      all.add(c.truth, decisions[k][i]);
      if (c.interior) interior.add(c.truth, decisions[k][i]);
    }
    std::printf("mlp%d_cells_right: %.6f\nmlp%d_cells_wrong: %.6f\nmlp%d_cells_unknown: %.6f\n", h,
                all.rightShare(), h, all.wrongShare(), h, all.unknownShare());
    std::printf("mlp%d_cells_right_interior: %.6f\n", h, interior.rightShare());
  }
  const std::vector<TerrainClass>& dec = decisions[best];
  const int hb = s.hidden[best];
  MlpAnalysis all, interior, majority;
  Share two_class;  // traversable (navigable or grass) vs non-navigable
  for (std::size_t i = 0; i < cells.size(); ++i) {
    all.add(cells[i].truth, dec[i]);
    majority.add(cells[i].truth_majority, dec[i]);
    if (cells[i].interior) interior.add(cells[i].truth, dec[i]);
    if (dec[i] != TerrainClass::Unknown)
      two_class.add((dec[i] == TerrainClass::NonNavigable) ==
                    (cells[i].truth == TerrainClass::NonNavigable));
    else
      two_class.add(false);
  }
  std::printf("cells_scored: %zu\ncells_interior: %llu\n", cells.size(),
              static_cast<unsigned long long>(interior.total()));
  std::printf("mlp_cells_hidden: %d\n", hb);
  std::printf("mlp_cells_right: %.6f\nmlp_cells_wrong: %.6f\nmlp_cells_unknown: %.6f\n",
              all.rightShare(), all.wrongShare(), all.unknownShare());
  std::printf("mlp_cells_right_interior: %.6f\n", interior.rightShare());
  std::printf("cells_truth_rule: %s\nmlp_cells_right_majority_truth: %.6f\n",
              s.drive.truth.severest ? "severest" : "majority", majority.rightShare());
  std::printf("mlp_cells_right_traversable_vs_not: %.6f\n", two_class.value());
  {
    // What any classifier of the two inputs could get right here at most (a lookup fitted on
    // these very cells, 0.03 asinh units per bin): the goal's reach for the MLP's inputs.
    std::vector<TerrainPattern> v;
    v.reserve(cells.size());
    for (const EvalCell& c : cells) v.push_back({c.abs_height, c.rel_height, c.truth});
    // A linear network's cells are binned in the default asinh units all the same.
    const double scale = s.mlp.input_asinh_scale_m > 0 ? s.mlp.input_asinh_scale_m
                                                       : TerrainMlpConfig().input_asinh_scale_m;
    std::printf("mlp_cells_right_bound_two_inputs: %.6f\n", twoInputAccuracyBound(v, scale, 0.03));
  }
  for (int t = 0; t < kTerrainClasses; ++t) {
    uint64_t row = 0;
    for (int d = 0; d <= kTerrainClasses; ++d) row += all.confusion[t][d];
    const char* tn = terrainClassName(static_cast<TerrainClass>(t));
    std::printf("cells_truth_%s: %llu\n", tn, static_cast<unsigned long long>(row));
    for (int d = 0; d <= kTerrainClasses; ++d)
      std::printf("mlp_cells_%s_as_%s: %llu\n", tn, terrainClassName(static_cast<TerrainClass>(d)),
                  static_cast<unsigned long long>(all.confusion[t][d]));
    std::printf("mlp_cells_recall_%s: %.6f\n", tn,
                row ? double(all.confusion[t][t]) / double(row) : 0.0);
  }

  // The errors by kind (docs/traversability.md, "what is left"): unknown at a class border (step
  // cells), path and grass confused inside the classes, unknown inside, street beside an
  // obstacle called non-navigable (its face's points), everything else.
  {
    uint64_t unknown_border = 0, unknown_interior = 0, path_grass = 0, street_blocked = 0,
             other = 0;
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const EvalCell& c = cells[i];
      const TerrainClass d = dec[i];
      if (d == c.truth) continue;
      const bool pg =
          (c.truth == TerrainClass::Navigable && d == TerrainClass::PartiallyNavigable) ||
          (c.truth == TerrainClass::PartiallyNavigable && d == TerrainClass::Navigable);
      if (d == TerrainClass::Unknown)
        ++(c.interior ? unknown_interior : unknown_border);
      else if (pg && c.interior)
        ++path_grass;
      else if (!c.interior && c.truth == TerrainClass::Navigable && d == TerrainClass::NonNavigable)
        ++street_blocked;
      else
        ++other;
    }
    std::printf(
        "mlp_cells_errors_unknown_border: %llu\nmlp_cells_errors_unknown_interior: %llu\n"
        "mlp_cells_errors_path_grass_interior: %llu\n"
        "mlp_cells_errors_street_blocked_border: %llu\nmlp_cells_errors_other: %llu\n",
        static_cast<unsigned long long>(unknown_border),
        static_cast<unsigned long long>(unknown_interior),
        static_cast<unsigned long long>(path_grass),
        static_cast<unsigned long long>(street_blocked), static_cast<unsigned long long>(other));
  }

  // Where the errors are: by true material, by the cell's point count and by range.
  {
    std::map<std::string, std::pair<uint64_t, uint64_t>> by_mat, by_pts, by_range;
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const EvalCell& c = cells[i];
      const bool ok = dec[i] == c.truth;
      auto add = [ok](std::pair<uint64_t, uint64_t>& p) {
        ++p.second;
        p.first += !ok;
      };
      add(by_mat[sim::materialName(c.material)]);
      add(by_pts[c.points >= 8 ? "8+" : std::to_string(c.points)]);
      char rb[48];
      std::snprintf(rb, sizeof(rb), "%02d_%02ddm", static_cast<int>(c.min_range * 2) * 5,
                    static_cast<int>(c.min_range * 2) * 5 + 5);
      add(by_range[rb]);
    }
    for (const auto& kv : by_mat)
      std::printf("mlp_cells_error_rate_material_%s: %.6f\nmlp_cells_material_%s: %llu\n",
                  kv.first.c_str(), double(kv.second.first) / kv.second.second, kv.first.c_str(),
                  static_cast<unsigned long long>(kv.second.second));
    for (const auto& kv : by_pts)
      std::printf("mlp_cells_error_rate_points_%s: %.6f (%llu cells)\n", kv.first.c_str(),
                  double(kv.second.first) / kv.second.second,
                  static_cast<unsigned long long>(kv.second.second));
    for (const auto& kv : by_range)
      std::printf("mlp_cells_error_rate_range_%s: %.6f (%llu cells)\n", kv.first.c_str(),
                  double(kv.second.first) / kv.second.second,
                  static_cast<unsigned long long>(kv.second.second));
  }

  // Height vs remission on grass and the path: the same cells (those the remission model saw).
  auto compare = [&](const char* prefix, bool (*in)(const EvalCell&)) {
    Share h_grass, h_path, r_grass, r_path, h_grass_all, h_path_all;
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const EvalCell& c = cells[i];
      if (!c.interior || !in(c)) continue;
      const bool grass = c.truth == TerrainClass::PartiallyNavigable;
      const bool path = c.truth == TerrainClass::Navigable;
      if (!grass && !path) continue;
      (grass ? h_grass_all : h_path_all)
          .add(dec[i] == (grass ? TerrainClass::PartiallyNavigable : TerrainClass::Navigable));
      if (c.remission_points == 0) continue;
      (grass ? h_grass : h_path)
          .add(dec[i] == (grass ? TerrainClass::PartiallyNavigable : TerrainClass::Navigable));
      (grass ? r_grass : r_path).add((c.p_vegetation >= 0.5f) == grass);
    }
    std::printf("%scomparison_cells_grass: %llu\n%scomparison_cells_path: %llu\n", prefix,
                static_cast<unsigned long long>(h_grass.n), prefix,
                static_cast<unsigned long long>(h_path.n));
    std::printf("%sheight_only_grass_recall: %.6f\n%sheight_only_path_recall: %.6f\n", prefix,
                h_grass.value(), prefix, h_path.value());
    if (remission)
      std::printf("%sremission_grass_recall: %.6f\n%sremission_path_recall: %.6f\n", prefix,
                  r_grass.value(), prefix, r_path.value());
    std::printf("%sheight_only_grass_recall_all_cells: %.6f\n"
                "%sheight_only_path_recall_all_cells: %.6f\n",
                prefix, h_grass_all.value(), prefix, h_path_all.value());
  };
  compare("", [](const EvalCell&) { return true; });
  // The hata world's second part (x > 42 m): the 2 m path with low grass on both sides (Fig. 8).
  compare("path_section_", [](const EvalCell& c) { return c.map_x > 42.0f; });
  if (remission && remission_cv > 0) std::printf("remission_svm_cv_accuracy: %.6f\n", remission_cv);

  // One height value and one threshold, as paper 001's grid has (its Sec. IV, second
  // experiment: the grid "was not able to distinguish the grass from the ground"): fitted on
  // the training patterns' grass and path cells, scored on the held-out scene's interior ones
  // (balanced: the mean of both recalls). Twice: with this run's grid, and with the paper's
  // (heights relative to the odometry plane, no per-line ground reference), whose plane
  // carries the platform's unmodelled pitch and roll.
  auto heightThreshold = [&](const std::string& name, const std::vector<TerrainPattern>& patterns,
                             const std::vector<HeightCell>& scene, float TerrainPattern::*pf,
                             float HeightCell::*cf) {
    std::vector<double> v;
    std::vector<int> y;
    for (const TerrainPattern& t : patterns) {
      if (t.label == TerrainClass::NonNavigable) continue;
      v.push_back(t.*pf);
      y.push_back(t.label == TerrainClass::PartiallyNavigable ? 1 : 0);
    }
    RemissionThreshold th;  // a 1-D threshold classifier (the remission baseline's)
    std::string why;
    if (!th.fit(v, y, &why)) {
      std::fprintf(stderr, "evaluate_mlp: height threshold (%s): %s\n", name.c_str(), why.c_str());
      return;
    }
    Share grass, path;
    for (const HeightCell& c : scene) {
      if (!c.interior) continue;
      if (c.truth == TerrainClass::PartiallyNavigable) grass.add(th.predict(c.*cf) == 1);
      if (c.truth == TerrainClass::Navigable) path.add(th.predict(c.*cf) == 0);
    }
    std::printf("height_threshold_%s_m: %.4f\nheight_threshold_%s_grass_path_accuracy: %.6f\n",
                name.c_str(), th.threshold, name.c_str(), 0.5 * (grass.value() + path.value()));
  };
  {
    std::vector<HeightCell> scene;
    scene.reserve(cells.size());
    for (const EvalCell& c : cells)
      scene.push_back({c.abs_height, c.rel_height, c.truth, c.interior});
    heightThreshold("abs", train, scene, &TerrainPattern::abs_height, &HeightCell::abs_height);
    heightThreshold("rel", train, scene, &TerrainPattern::rel_height, &HeightCell::rel_height);
  }
  if (s.drive.grid.line_ground_reference) {
    tools::MlpToolSettings paper = s;
    paper.drive.grid.line_ground_reference = false;
    paper.quiet = true;
    std::vector<TerrainPattern> paper_pool;
    std::vector<HeightCell> scene;
    std::fprintf(stderr, "the paper's grid (odometry plane): training worlds and held-out world\n");
    bool ok = true;
    for (uint64_t ts : train_seeds) {
      tools::WorldPatterns w;
      ok = ok && tools::collectWorld(paper, ts, false, remission_range, &w, &err);
      paper_pool.insert(paper_pool.end(), w.pool.begin(), w.pool.end());
    }
    TerrainDriveConfig pc = paper.drive;
    pc.sim.seed = seed;
    pc.sim.duration = paper.duration;
    ok = ok && simulateTerrainCells(
                   pc,
                   [&](const TerrainCellSample& c) {
                     scene.push_back({c.cell.abs_height, c.cell.rel_height, c.truth.cls,
                                      c.truth.interior()});
                   },
                   nullptr, &err);
    if (!ok) {
      std::fprintf(stderr, "evaluate_mlp: the paper's grid: %s\n", err.c_str());
      return 1;
    }
    std::vector<TerrainPattern> drawn_paper = drawBalancedPatterns(
        paper_pool, paper.train_patterns + paper.validation_patterns, paper.mlp.seed);
    drawn_paper.resize(std::min(paper.train_patterns, drawn_paper.size()));
    heightThreshold("abs_odometry_plane", drawn_paper, scene, &TerrainPattern::abs_height,
                    &HeightCell::abs_height);
    heightThreshold("rel_odometry_plane", drawn_paper, scene, &TerrainPattern::rel_height,
                    &HeightCell::rel_height);
  }

  // Methods 1 and 2 alone (paper 001): obstacles at index 0, free ground above it.
  Share m1_obst, m2_obst, m1_free, m2_free, m1_grass, m2_grass, neg_ditch, neg_false;
  for (const EvalCell& c : cells) {
    if (!c.interior) continue;
    const bool ditch = c.truth == TerrainClass::NonNavigable && c.material == Material::Soil;
    if (c.truth == TerrainClass::NonNavigable) {
      m1_obst.add(c.index_abs == 0.f);
      if (c.index_rel == c.index_rel) m2_obst.add(c.index_rel == 0.f);
    } else if (c.truth == TerrainClass::Navigable) {
      m1_free.add(c.index_abs > 0.f);
      if (c.index_rel == c.index_rel) m2_free.add(c.index_rel > 0.f);
    } else {
      m1_grass.add(c.index_abs > 0.f);
      if (c.index_rel == c.index_rel) m2_grass.add(c.index_rel > 0.f);
    }
    if (ditch)
      neg_ditch.add(c.negative);
    else
      neg_false.add(c.negative);
  }
  std::printf("method1_obstacle_recall: %.6f\nmethod2_obstacle_recall: %.6f\n", m1_obst.value(),
              m2_obst.value());
  std::printf("method1_navigable_free: %.6f\nmethod2_navigable_free: %.6f\n", m1_free.value(),
              m2_free.value());
  std::printf("method1_grass_free: %.6f\nmethod2_grass_free: %.6f\n", m1_grass.value(),
              m2_grass.value());
  std::printf("negative_obstacle_ditch_cells: %llu\nnegative_obstacle_recall: %.6f\n"
              "negative_obstacle_false_share: %.6f\n",
              static_cast<unsigned long long>(neg_ditch.n), neg_ditch.value(), neg_false.value());
  std::printf(
      "grid_bytes: %zu\ngrid_scrolls: %llu\ngrid_points_inserted: %llu\n"
      "grid_points_beyond_range: %llu\ngrid_points_too_high: %llu\n"
      "grid_points_veiled: %llu\nsweeps: %llu\n",
      info.grid_bytes, static_cast<unsigned long long>(info.grid.scrolls),
      static_cast<unsigned long long>(info.grid.points_inserted),
      static_cast<unsigned long long>(info.grid.points_beyond_range),
      static_cast<unsigned long long>(info.grid.points_too_high),
      static_cast<unsigned long long>(info.grid.points_veiled),
      static_cast<unsigned long long>(info.sweeps.sweeps));
  std::printf("time_collect_s: %.1f\ntime_train_mlp_s: %.1f\ntime_remission_s: %.1f\n"
              "time_test_world_s: %.1f\n",
              t_collect - t0, t_mlp - t_collect, t_rem - t_mlp, t_test - t_rem);

  if (!curves_csv.empty() && models.empty()) {
    std::ofstream f(curves_csv);
    f << "hidden,epoch,train_mse,validation_mse\n";
    for (std::size_t k = 0; k < nets.size(); ++k)
      for (std::size_t e = 0; e < curves[k].train_mse.size(); ++e)
        f << s.hidden[k] << "," << e + 1 << "," << curves[k].train_mse[e] << ","
          << (e < curves[k].validation_mse.size() ? curves[k].validation_mse[e] : NAN) << "\n";
    std::printf("curves_csv: %s\n", curves_csv.c_str());
  }
  if (!plot.empty() && models.empty()) {
    std::vector<std::pair<int, MlpLearningCurve>> fig;
    for (std::size_t k = 0; k < nets.size(); ++k)
      if (s.hidden[k] == 4 || s.hidden[k] == 32) fig.emplace_back(s.hidden[k], curves[k]);
    if (fig.empty())
      for (std::size_t k = 0; k < nets.size(); ++k) fig.emplace_back(s.hidden[k], curves[k]);
    if (!tools::plotLearningCurves(plot, fig, &err)) {
      std::fprintf(stderr, "evaluate_mlp: %s\n", err.c_str());
      return 1;
    }
    std::printf("plot_png: %s\n", plot.c_str());
  }
  if (!cells_csv.empty()) {
    std::ofstream f(cells_csv);
    f << "map_x,map_y,truth,interior,material,abs_height,rel_height,points,min_range,decision,"
         "remission_points,p_vegetation,truth_majority\n";
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const EvalCell& c = cells[i];
      f << c.map_x << "," << c.map_y << "," << terrainClassName(c.truth) << "," << c.interior << ","
        << sim::materialName(c.material) << "," << c.abs_height << "," << c.rel_height << ","
        << c.points << "," << c.min_range << "," << terrainClassName(dec[i]) << ","
        << c.remission_points << "," << c.p_vegetation << "," << terrainClassName(c.truth_majority)
        << "\n";
    }
    std::printf("cells_csv: %s\n", cells_csv.c_str());
  }
  if (!map_png.empty()) {
    if (!writeMap(map_png, cells, dec, s.drive.grid.resolution_m, &err)) {
      std::fprintf(stderr, "evaluate_mlp: %s\n", err.c_str());
      return 1;
    }
    std::printf("map_png: %s\n", map_png.c_str());
  }
  return 0;
}
