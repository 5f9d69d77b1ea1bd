// Evaluates the remission classifier the way the paper's Sec. VI-B does: train on simulated
// training locations (seeds other than --seed), test on the simulated test location (--seed),
// print the Table I confusion matrix and the baselines' accuracies as `key: value` lines.
// Training labels are self-supervised by default (--labels self): a vibration classifier
// trained on the simulator's vibration tracks labels what the wheels roll over, through the
// same SweepAssembler and VibrationLabeller cores the nodelets run; no truth enters training.
// --labels truth trains on the simulator's per-beam truth instead. Test labels are always the
// truth.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "tool_args.hpp"
#include "vegetation_nav/core/datasets/remission_dataset.hpp"
#include "vegetation_nav/core/datasets/selfsup_dataset.hpp"
#include "vegetation_nav/core/evaluation/remission_evaluation.hpp"
#include "vegetation_nav/core/io/training_set.hpp"
#include "vegetation_nav/core/learning/svm.hpp"
#include "vegetation_nav/core/remission/baselines.hpp"
#include "vegetation_nav/core/remission/remission_classifier.hpp"
#include "vegetation_nav/core/sim/world.hpp"

using namespace vegetation_nav;

namespace {

void usage() {
  std::fprintf(stderr,
               "usage: evaluate_remission [--seed N] [--train-seeds a,b,...] [--duration S]\n"
               "         [--labels self|truth] [--vibration-seeds a,b] [--vibration-model PREFIX]\n"
               "         [--max-range M] [--search-samples N] [--train-samples N] [--threads N]\n"
               "         [--coarse] [--save PREFIX] [--write-training-set FILE.csv]\n"
               "         [--write-test-set FILE.csv] [--collect-only] [--model PREFIX] [--quiet]\n"
               "         [--write-errors FILE.csv] [--exclude LIST] [--skip-baselines]\n"
               "         [--test-set FILE.csv]\n"
               "  --model PREFIX      evaluate this model instead of training one\n"
               "  --test-set F        score on this labelled CSV (training-set format: range,\n"
               "                      incidence,remission,label) instead of the test world; with\n"
               "                      --model nothing is simulated and the baselines are skipped\n"
               "  --write-errors F    misclassified test points (with true material) as CSV\n"
               "  --write-predictions F  every test point with p, outcome and unmasked p as CSV\n"
               "  --coverage-bins R,I,M   training-coverage mask bins (default 16,12,24)\n"
               "  --coverage-min-samples N  samples a bin needs (default 3; 0 = no mask)\n"
               "  --skip-baselines    only the remission SVM (the baselines take minutes)\n"
               "  --seed N            test world (scenario 'test'), default 1\n"
               "  --labels self       training labels from the vibration classifier (default);\n"
               "           truth      from the simulator's per-beam truth\n"
               "  --vibration-seeds L vibration tracks the vibration classifier is trained on\n"
               "                      (default N+200,N+201); --vibration-model uses a saved one\n"
               "  --train-seeds LIST  training worlds (scenario 'training'), default N+100,N+101\n"
               "  --duration S        simulate only S seconds per world (0 = whole path)\n"
               "  --coarse            log2 step 2 instead of the paper's full grid\n"
               "  --exclude LIST      street/vegetation materials left out of training and test\n"
               "                      (default 'curb': the street/grass border, as in the paper;\n"
               "                      'none' keeps every isStreet/isVegetation material);\n"
               "                      with --labels self it applies to the test set only\n"
               "  --canopy FILE       grass canopy of every simulated world (default: built-in,\n"
               "                      turbid; config/sim_canopy_opaque.yaml: opaque top)\n"
               "  --sensor FILE       laser model of every simulated world (default: built-in\n"
               "                      LMS291 = config/sensors/lms291.yaml)\n"
               "  --remission-asinh-scale S  the SVM sees asinh(remission / S) (default 200;\n"
               "                      0 = the raw remission; docs/remission.md)\n"
               "  --set NAME=VALUE, --config FILE  sweep_assembler/<param> for every drive\n"
               "                      (e.g. sweep_assembler/normals/max_residual=0.015)\n");
}

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

bool collect(const std::string& scenario, uint64_t seed, double duration, double max_range,
             const std::vector<bool>& excluded, const SimSweepConfig& base,
             std::vector<LabelledPoint>* out, uint64_t* n_excluded, SimSweepInfo* info,
             std::string* err) {
  SimSweepConfig c = base;
  c.scenario = scenario;
  c.seed = seed;
  c.duration = duration;
  std::vector<LabelledPoint>* dst = out;
  double amin = 0, ainc = 0;
  SimSweepInfo* inf = info;
  return simulateSweeps(
      c,
      [&](const Sweep& sw, const std::vector<Material>& truth) {
        amin = inf->angle_min;
        ainc = inf->angle_increment;
        const std::size_t first = dst->size();
        collectLabelledPoints(sw, truth, amin, ainc, max_range, dst);
        std::size_t keep = first;
        for (std::size_t k = first; k < dst->size(); ++k) {
          if (excluded[static_cast<std::size_t>((*dst)[k].material)]) {
            ++*n_excluded;
            continue;
          }
          (*dst)[keep++] = (*dst)[k];
        }
        dst->resize(keep);
      },
      info, err);
}

struct Options {
  uint64_t seed = 1;
  std::vector<uint64_t> train_seeds;
  double duration = 0.0, max_range = 5.0;
  std::size_t search_samples = 3000, train_samples = 20000;
  int threads = 2;
  bool coarse = false, quiet = false, collect_only = false, skip_baselines = false;
  std::string save_prefix, csv_out, test_csv_out, model_in, errors_out, exclude = "curb";
  std::string test_set_in;  ///< a user's labelled CSV instead of the simulated test world
  std::string labels = "self", vibration_model, predictions_out;
  RemissionCoverageConfig coverage_config;
  std::vector<uint64_t> vibration_seeds;
  std::vector<bool> excluded;  ///< per Material: left out of training and test
  bool self_labels = true;
  std::string canopy_file;  ///< simulated worlds' grass canopy; empty = built-in
  std::string sensor_file;  ///< simulated worlds' laser model; empty = built-in
  /// [raw] remission feature transform (--remission-asinh-scale); 0 = linear
  double asinh_scale = kRemissionAsinhScale;
  SweepAssemblerConfig assembler;  ///< --set sweep_assembler/...: every simulated drive
};

/// What every simulated drive shares: the canopy, the laser and the assembler settings.
SimSweepConfig simBase(const Options& o) {
  SimSweepConfig c;
  c.canopy_file = o.canopy_file;
  c.sensor_file = o.sensor_file;
  c.assembler = o.assembler;
  return c;
}

/// Parses the command line; returns -1 to go on, else the exit status.
int parseOptions(int argc, char** argv, Options* out) {
  Options& o = *out;
  vegetation_nav::tools::ConfigValues config_values;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] { return vegetation_nav::tools::argValue(argc, argv, &i, a); };
    if (vegetation_nav::tools::configArg(argc, argv, &i, &config_values)) continue;
    if (a == "--seed")
      o.seed = vegetation_nav::tools::argUint(next());
    else if (a == "--canopy")
      o.canopy_file = next();
    else if (a == "--sensor")
      o.sensor_file = next();
    else if (a == "--remission-asinh-scale")
      o.asinh_scale = vegetation_nav::tools::argDouble(next());
    else if (a == "--train-seeds") {
      std::stringstream ss(next());
      std::string tok;
      while (std::getline(ss, tok, ','))
        o.train_seeds.push_back(vegetation_nav::tools::argUint(tok.c_str()));
    } else if (a == "--vibration-seeds") {
      std::stringstream ss(next());
      std::string tok;
      while (std::getline(ss, tok, ','))
        o.vibration_seeds.push_back(vegetation_nav::tools::argUint(tok.c_str()));
    } else if (a == "--coverage-bins") {
      const std::string v = next();
      if (std::sscanf(v.c_str(), "%d,%d,%d", &o.coverage_config.bins[0], &o.coverage_config.bins[1],
                      &o.coverage_config.bins[2]) != 3) {
        std::fprintf(stderr, "evaluate_remission: --coverage-bins wants R,I,M\n");
        return 2;
      }
    } else if (a == "--coverage-min-samples")
      o.coverage_config.min_samples = vegetation_nav::tools::argInt(next());
    else if (a == "--write-predictions")
      o.predictions_out = next();
    else if (a == "--labels")
      o.labels = next();
    else if (a == "--vibration-model")
      o.vibration_model = next();
    else if (a == "--duration")
      o.duration = vegetation_nav::tools::argDouble(next());
    else if (a == "--max-range")
      o.max_range = vegetation_nav::tools::argDouble(next());
    else if (a == "--search-samples")
      o.search_samples = vegetation_nav::tools::argUint(next());
    else if (a == "--train-samples")
      o.train_samples = vegetation_nav::tools::argUint(next());
    else if (a == "--threads")
      o.threads = vegetation_nav::tools::argInt(next());
    else if (a == "--coarse")
      o.coarse = true;
    else if (a == "--quiet")
      o.quiet = true;
    else if (a == "--skip-baselines")
      o.skip_baselines = true;
    else if (a == "--collect-only")
      o.collect_only = true;
    else if (a == "--save")
      o.save_prefix = next();
    else if (a == "--model")
      o.model_in = next();
    else if (a == "--write-errors")
      o.errors_out = next();
    else if (a == "--exclude")
      o.exclude = next();
    else if (a == "--write-training-set")
      o.csv_out = next();
    else if (a == "--write-test-set")
      o.test_csv_out = next();
    else if (a == "--test-set")
      o.test_set_in = next();
    else if (a == "-h" || a == "--help") {
      usage();
      return 0;
    } else {
      std::fprintf(stderr, "evaluate_remission: unknown argument '%s'\n", a.c_str());
      usage();
      return 2;
    }
  }
  if (!o.test_set_in.empty() && !o.model_in.empty())
    o.skip_baselines = true;  // nothing to train them on
  if (o.train_seeds.empty()) o.train_seeds = {o.seed + 100, o.seed + 101};
  if (o.vibration_seeds.empty()) o.vibration_seeds = {o.seed + 200, o.seed + 201};
  if (o.labels != "self" && o.labels != "truth") {
    std::fprintf(stderr, "evaluate_remission: --labels must be 'self' or 'truth'\n");
    return 2;
  }
  o.self_labels = o.labels == "self";
  {
    std::string why;
    if (!o.coverage_config.validate(&why)) {
      std::fprintf(stderr, "evaluate_remission: %s\n", why.c_str());
      return 2;
    }
  }
  for (uint64_t s : o.train_seeds)
    if (s == o.seed) {
      std::fprintf(stderr, "evaluate_remission: training seeds must differ from --seed\n");
      return 2;
    }
  o.excluded.assign(static_cast<std::size_t>(Material::Count), false);
  {
    std::stringstream ss(o.exclude);
    std::string tok;
    while (std::getline(ss, tok, ',')) {
      if (tok.empty() || tok == "none") continue;
      bool found = false;
      for (int m = 0; m < static_cast<int>(Material::Count); ++m)
        if (tok == sim::materialName(static_cast<Material>(m))) {
          o.excluded[static_cast<std::size_t>(m)] = true;
          found = true;
        }
      if (!found) {
        std::fprintf(stderr, "evaluate_remission: unknown material '%s' in --exclude\n",
                     tok.c_str());
        return 2;
      }
    }
  }
  for (const auto& kv : config_values)
    if (kv.first.rfind("sweep_assembler/", 0) != 0) {
      std::fprintf(stderr, "evaluate_remission: --set %s: names start with sweep_assembler/\n",
                   kv.first.c_str());
      return 2;
    }
  std::string why;
  if (!applyConfigValues(vegetation_nav::tools::configSection(config_values, "sweep_assembler/"),
                         "sweep_assembler", &o.assembler, &why)) {
    std::fprintf(stderr, "evaluate_remission: %s\n", why.c_str());
    return 2;
  }
  return -1;
}

/// A user's labelled CSV (training-set format) as test points of unknown material; points
/// beyond max_range are counted in *n_beyond and left out, as the classifier gives them no
/// evidence.
bool readTestSet(const std::string& path, double max_range, std::vector<LabelledPoint>* out,
                 uint64_t* n_beyond, std::string* err) {
  std::vector<TrainingSample> samples;
  if (!readTrainingSetCsv(path, &samples, err)) return false;
  for (const TrainingSample& s : samples) {
    if (!(s.range <= max_range)) {
      ++*n_beyond;
      continue;
    }
    LabelledPoint p;
    p.range = s.range;
    p.incidence = s.incidence;
    p.remission = s.remission;
    p.roughness = 0.0f;
    p.roughness_valid = false;
    p.label = s.label;
    p.material = Material::None;
    out->push_back(p);
  }
  if (out->empty()) {
    *err = path + ": no labelled point within the max range";
    return false;
  }
  return true;
}

/// Labelled training points from the training worlds: self-supervised (vibration labels,
/// no truth) or the simulator's truth. Also the sweeps' info and the label statistics.
bool collectTraining(const Options& o, std::vector<LabelledPoint>* train_out,
                     SimSweepInfo* info_out, double* label_agreement, double* vibration_cv_out,
                     uint64_t* n_excluded, std::string* err_out) {
  std::vector<LabelledPoint>& train = *train_out;
  SimSweepInfo& info = *info_out;
  std::string& err = *err_out;
  uint64_t& n_excluded_train = *n_excluded;
  double& train_label_agreement = *label_agreement;
  double& vibration_cv = *vibration_cv_out;
  // ---- training data ----
  if (o.self_labels) {
    std::shared_ptr<const VibrationClassifier> vib;
    if (!o.vibration_model.empty()) {
      vib = VibrationClassifier::load(o.vibration_model, &err);
    } else {
      std::fprintf(stderr, "training the vibration classifier on vibration seeds");
      for (uint64_t s : o.vibration_seeds)
        std::fprintf(stderr, " %llu", static_cast<unsigned long long>(s));
      std::fprintf(stderr, "\n");
      SvmTrainConfig vc;
      vc.log2_step = 2;
      vc.threads = o.threads;
      vib = trainSimulatedVibrationClassifier(o.vibration_seeds, "", vc, nullptr, &err);
    }
    if (!vib) {
      std::fprintf(stderr, "evaluate_remission: vibration classifier: %s\n", err.c_str());
      return false;
    }
    vibration_cv = vib->svm().cvAccuracy();
    SelfSupervisedSet set;
    std::vector<RangeDifferenceFeature> rough_all, rough;  // per point id
    for (uint64_t s : o.train_seeds) {
      SelfSupervisedSetConfig c;
      c.sim = simBase(o);
      c.sim.scenario = "training";
      c.sim.seed = s;
      c.sim.duration = o.duration;
      c.labeller.max_range = o.max_range;
      const SimSweepInfo* si = &set.sweeps;
      const auto on_sweep = [&](const Sweep& sw, const std::vector<Material>&, uint64_t) {
        rangeDifferenceFeatures(sw, si->angle_min, si->angle_increment, &rough);
        rough_all.insert(rough_all.end(), rough.begin(), rough.end());
      };
      if (!simulateSelfSupervisedSet(c, vib, &set, on_sweep, &err)) {
        std::fprintf(stderr, "evaluate_remission: self-supervised labels, training seed %llu: %s\n",
                     static_cast<unsigned long long>(s), err.c_str());
        return false;
      }
      info = set.sweeps;
      std::fprintf(stderr,
                   "training world seed %llu: %llu sweeps, %zu self-supervised samples so far\n",
                   static_cast<unsigned long long>(s),
                   static_cast<unsigned long long>(set.sweeps.sweeps), set.samples.size());
    }
    train_label_agreement = set.labelAgreement();
    for (const LabelledSample& ls : set.samples) {
      const TrainingSample& t = ls.sample;
      if (!(t.range <= o.max_range) || !std::isfinite(t.incidence) || !std::isfinite(t.remission))
        continue;
      LabelledPoint p;
      p.range = static_cast<float>(t.range);
      p.incidence = static_cast<float>(t.incidence);
      p.remission = static_cast<float>(t.remission);
      p.label = t.label;
      p.material = set.truth[ls.tag];
      p.roughness = rough_all[ls.tag].roughness;
      p.roughness_valid = rough_all[ls.tag].valid;
      train.push_back(p);
    }
  } else {
    for (uint64_t s : o.train_seeds) {
      if (!collect("training", s, o.duration, o.max_range, o.excluded, simBase(o), &train,
                   &n_excluded_train, &info, &err)) {
        std::fprintf(stderr, "evaluate_remission: simulating training seed %llu: %s\n",
                     static_cast<unsigned long long>(s), err.c_str());
        return false;
      }
      std::fprintf(stderr,
                   "training world seed %llu: %llu sweeps (%llu misaligned), %zu points so far\n",
                   static_cast<unsigned long long>(s), static_cast<unsigned long long>(info.sweeps),
                   static_cast<unsigned long long>(info.sweeps_misaligned), train.size());
    }
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  const int status = parseOptions(argc, argv, &o);
  if (status >= 0) return status;
  uint64_t n_excluded_train = 0, n_excluded_test = 0;
  std::string err;
  const double t0 = now();

  // ---- training data ----
  std::vector<LabelledPoint> train;
  SimSweepInfo info;
  double train_label_agreement = 1.0, vibration_cv = 0.0;
  // A saved model scored on a user's CSV needs no simulated world at all.
  const bool simulate_training = o.model_in.empty() || o.test_set_in.empty();
  if (simulate_training && !collectTraining(o, &train, &info, &train_label_agreement, &vibration_cv,
                                            &n_excluded_train, &err)) {
    std::fprintf(stderr, "evaluate_remission: %s\n", err.c_str());
    return 1;
  }
  const std::string sensor = info.sensor, platform = info.platform + "/" + info.tilt_mode;
  std::vector<LabelledPoint> test;
  SimSweepInfo test_info;
  if (!o.test_set_in.empty()) {
    if (!readTestSet(o.test_set_in, o.max_range, &test, &n_excluded_test, &err)) {
      std::fprintf(stderr, "evaluate_remission: %s\n", err.c_str());
      return 1;
    }
    std::fprintf(stderr, "test set %s: %zu points within %g m (%llu beyond)\n",
                 o.test_set_in.c_str(), test.size(), o.max_range,
                 static_cast<unsigned long long>(n_excluded_test));
  } else if (!collect("test", o.seed, o.duration, o.max_range, o.excluded, simBase(o), &test,
                      &n_excluded_test, &test_info, &err)) {
    std::fprintf(stderr, "evaluate_remission: simulating test seed: %s\n", err.c_str());
    return 1;
  }
  const double t_sim = now();
  if (o.test_set_in.empty())
    std::fprintf(stderr, "test world seed %llu: %llu sweeps, %zu points (%.1f s simulating)\n",
                 static_cast<unsigned long long>(o.seed),
                 static_cast<unsigned long long>(test_info.sweeps), test.size(), t_sim - t0);

  std::vector<std::vector<double>> X;
  std::vector<int> y;
  X.reserve(train.size());
  for (const LabelledPoint& p : train) {
    X.push_back({p.range, p.incidence, p.remission});
    y.push_back(p.label);
  }
  for (const auto& job :
       {std::make_pair(&o.csv_out, &train), std::make_pair(&o.test_csv_out, &test)}) {
    if (job.first->empty()) continue;
    std::vector<TrainingSample> ts;
    for (const LabelledPoint& p : *job.second) {
      TrainingSample s;
      s.range = p.range;
      s.incidence = p.incidence;
      s.remission = p.remission;
      s.label = p.label;
      ts.push_back(s);
    }
    if (!writeTrainingSetCsv(*job.first, ts, &err)) {
      std::fprintf(stderr, "evaluate_remission: %s\n", err.c_str());
      return 1;
    }
  }

  if (o.collect_only) return 0;

  // ---- remission SVM ----
  SvmTrainConfig tc;
  tc.threads = o.threads;
  tc.max_search_samples = o.search_samples;
  tc.max_train_samples = o.train_samples;
  tc.seed = o.seed * 7919 + 17;
  if (o.coarse) tc.log2_step = 2;
  tc.feature_asinh_scale = remissionFeatureAsinhScale(o.asinh_scale);
  auto progress = [&](const SvmGridPoint& g, std::size_t done, std::size_t total) {
    if (!o.quiet)
      std::fprintf(stderr, "grid %zu/%zu log2_l %+.0f log2_c %+.0f cv_accuracy %.4f\n", done, total,
                   g.log2_l, g.log2_c, g.cv_accuracy);
  };
  std::shared_ptr<const SvmClassifier> svm(o.model_in.empty()
                                               ? SvmClassifier::train(X, y, tc, progress, &err)
                                               : SvmClassifier::load(o.model_in, &err));
  if (!svm) {
    std::fprintf(stderr, "evaluate_remission: training failed: %s\n", err.c_str());
    return 1;
  }
  const double t_train = now();
  RemissionClassifierConfig rc;
  rc.max_range = o.max_range;
  RemissionClassifier clf(rc), unmasked(rc);
  RemissionCoverage coverage;
  if (o.model_in.empty()) {
    coverage = RemissionCoverage::forModel(*svm, X, o.coverage_config);
    if (!clf.setModel(svm, &err, &coverage) || !unmasked.setModel(svm, &err)) {
      std::fprintf(stderr, "evaluate_remission: %s\n", err.c_str());
      return 1;
    }
    if (!o.save_prefix.empty() &&
        !svm->save(o.save_prefix,
                   RemissionClassifier::modelMetadata(sensor, platform, o.max_range, &coverage),
                   &err)) {
      std::fprintf(stderr, "evaluate_remission: %s\n", err.c_str());
      return 1;
    }
  } else {
    if (!clf.load(o.model_in, &err) || !unmasked.setModel(svm, &err)) {
      std::fprintf(stderr, "evaluate_remission: %s\n", err.c_str());
      return 1;
    }
    coverage = clf.coverage();
    if (coverage.empty() && o.coverage_config.min_samples > 0 && !X.empty()) {
      // A model without a coverage mask: give it the one of this run's training data.
      coverage = RemissionCoverage::forModel(*svm, X, o.coverage_config);
      if (!clf.setModel(svm, &err, &coverage)) {
        std::fprintf(stderr, "evaluate_remission: %s\n", err.c_str());
        return 1;
      }
    }
  }
  FILE* ef = o.errors_out.empty() ? nullptr : std::fopen(o.errors_out.c_str(), "w");
  if (ef) std::fprintf(ef, "range,incidence,remission,label,material,p_vegetation\n");
  FILE* pf = o.predictions_out.empty() ? nullptr : std::fopen(o.predictions_out.c_str(), "w");
  if (pf)
    std::fprintf(pf, "range,incidence,remission,label,material,p_vegetation,outcome,p_unmasked\n");
  const RemissionScores scores = scoreRemission(
      clf, unmasked, test, [&](const LabelledPoint& p, double pl, RemissionOutcome o, double pu) {
        if (pf)
          std::fprintf(pf, "%.4f,%.4f,%.1f,%d,%s,%.4f,%d,%.4f\n", p.range, p.incidence, p.remission,
                       p.label, sim::materialName(p.material), pl, static_cast<int>(o), pu);
        if (ef && o == RemissionOutcome::Classified && (pl >= 0.5) != (p.label == 1))
          std::fprintf(ef, "%.4f,%.4f,%.1f,%d,%s,%.4f\n", p.range, p.incidence, p.remission,
                       p.label, sim::materialName(p.material), pl);
      });
  if (pf) std::fclose(pf);
  if (ef) std::fclose(ef);
  const double t_eval = now();

  BaselineScores baselines;
  if (!o.skip_baselines && !scoreBaselines(train, test, tc, &baselines, &err)) {
    std::fprintf(stderr, "evaluate_remission: baseline: %s\n", err.c_str());
    return 1;
  }
  const double t_end = now();

  std::printf("labels: %s\n",
              o.self_labels ? "self_supervised_vibration" : "simulator_ground_truth");
  if (o.self_labels) {
    std::printf("vibration_cv_accuracy: %.6f\n", vibration_cv);
    std::printf("train_label_agreement: %.6f\n", train_label_agreement);
  }
  if (o.test_set_in.empty())
    std::printf("test_seed: %llu\n", static_cast<unsigned long long>(o.seed));
  else
    std::printf("test_set: %s\n", o.test_set_in.c_str());
  std::printf("train_seeds:");
  for (uint64_t s : o.train_seeds) std::printf(" %llu", static_cast<unsigned long long>(s));
  std::printf("\n");
  std::printf("max_range: %g\n", o.max_range);
  std::printf("excluded_materials: %s\n", o.exclude.c_str());
  std::printf("train_points_excluded: %llu\ntest_points_excluded: %llu\n",
              static_cast<unsigned long long>(n_excluded_train),
              static_cast<unsigned long long>(n_excluded_test));
  std::printf("train_points: %zu\n", train.size());
  std::printf("train_vegetation: %zu\n",
              static_cast<std::size_t>(std::count(y.begin(), y.end(), 1)));
  std::printf("test_points: %zu\n", test.size());
  std::printf(
      "sweeps_misaligned: %llu\n",
      static_cast<unsigned long long>(info.sweeps_misaligned + test_info.sweeps_misaligned));
  // Returns across a lawn edge (any range): no single truth, so in neither class.
  std::printf("test_returns_mixed_footprint: %llu\n",
              static_cast<unsigned long long>(test_info.returns_mixed_footprint));
  std::printf("svm_log2_l: %g\nsvm_log2_c: %g\nsvm_cv_accuracy: %.6f\nsvm_cv_log_loss: %.6g\n",
              svm->log2L(), svm->log2C(), svm->cvAccuracy(), svm->cvLogLoss());
  std::printf("svm_support_vectors: %zu\nsvm_training_samples: %zu\n", svm->supportVectors(),
              svm->trainingSamples());
  std::printf("platt_a: %.6g\nplatt_b: %.6g\nplatt_sign_disagreements: %zu\n", svm->plattA(),
              svm->plattB(), svm->plattSignDisagreements());
  std::printf("coverage_bins: %d,%d,%d\ncoverage_min_samples: %d\ncoverage_occupied_share: %.4f\n",
              coverage.bins[0], coverage.bins[1], coverage.bins[2], coverage.min_samples,
              coverage.occupiedShare());
  std::fputs(scores.report().c_str(), stdout);
  if (!o.skip_baselines) std::fputs(baselines.report().c_str(), stdout);
  std::printf(
      "time_simulate_s: %.1f\ntime_train_s: %.1f\ntime_evaluate_s: %.1f\ntime_baselines_s: %.1f\n",
      t_sim - t0, t_train - t_sim, t_eval - t_train, t_end - t_eval);
  return 0;
}
