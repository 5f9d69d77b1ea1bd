// Benchmarks the remission classifier's lookup table against exact libsvm evaluation on one
// simulated sweep set: prints lut_points_per_s, libsvm_points_per_s, lut_speedup,
// lut_label_agreement (share of classified points where table and SVM agree on the label) and
// lut_probability_max_abs_error, plus a check on uniform random points over the covered box
// (lut_box_label_agreement: the table against the SVM wherever it may be asked).
//   bench_remission [--model PREFIX] [--scenario NAME] [--seed N] [--sweeps N] [--save PREFIX]
//                   [--logit-table] [--lut-nodes R,I,M] [--no-refine]
// Without --model a model is trained on a training world (seed N+100, coarse grid); --save
// writes it. --model takes any saved remission model (e.g. the demo's campus_model, with
// --scenario campus for sweeps of the world it was made for).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "tool_args.hpp"
#include "vegetation_nav/core/datasets/remission_dataset.hpp"
#include "vegetation_nav/core/datasets/remission_model.hpp"
#include "vegetation_nav/core/learning/svm.hpp"
#include "vegetation_nav/core/remission/remission_classifier.hpp"

using namespace vegetation_nav;

namespace {
double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

int main(int argc, char** argv) {
  std::string model, save, scenario = "test";
  bool refine = true;
  const RemissionClassifierConfig defaults;
  double refine_band = defaults.lut_refine_band, refine_error = defaults.lut_refine_error,
         refine_boundary_error = defaults.lut_refine_boundary_error,
         refine_mb = defaults.lut_refine_max_mb;
  int refine_factor = defaults.lut_refine_max_factor;
  uint64_t seed = 1;
  std::size_t n_sweeps = 20;
  bool logit_table = false;
  int nodes[3] = {0, 0, 0};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] { return vegetation_nav::tools::argValue(argc, argv, &i, a); };
    if (a == "--model")
      model = next();
    else if (a == "--seed")
      seed = vegetation_nav::tools::argUint(next());
    else if (a == "--sweeps")
      n_sweeps = vegetation_nav::tools::argUint(next());
    else if (a == "--scenario")
      scenario = next();
    else if (a == "--save")
      save = next();
    else if (a == "--no-refine")
      refine = false;
    else if (a == "--refine-band")
      refine_band = vegetation_nav::tools::argDouble(next());
    else if (a == "--refine-error")
      refine_error = vegetation_nav::tools::argDouble(next());
    else if (a == "--refine-boundary-error")
      refine_boundary_error = vegetation_nav::tools::argDouble(next());
    else if (a == "--refine-factor")
      refine_factor = vegetation_nav::tools::argInt(next());
    else if (a == "--refine-mb")
      refine_mb = vegetation_nav::tools::argDouble(next());
    else if (a == "--logit-table")
      logit_table = true;
    else if (a == "--lut-nodes") {
      const std::string v = next();
      if (std::sscanf(v.c_str(), "%d,%d,%d", &nodes[0], &nodes[1], &nodes[2]) != 3) {
        std::fprintf(stderr, "bench_remission: --lut-nodes wants R,I,M\n");
        return 2;
      }
    }
    else {
      std::fprintf(stderr,
                   "usage: bench_remission [--model PREFIX] [--scenario NAME] [--seed N] "
                   "[--sweeps N] [--save PREFIX] [--logit-table] [--lut-nodes R,I,M] "
                   "[--no-refine]\n");
      return a == "-h" || a == "--help" ? 0 : 2;
    }
  }
  std::string err;
  // ---- the sweep set ----
  std::vector<Sweep> sweeps;
  SimSweepConfig sc;
  sc.scenario = scenario;
  sc.seed = seed;
  sc.max_sweeps = n_sweeps;
  if (!simulateSweeps(
          sc, [&](const Sweep& s, const std::vector<Material>&) { sweeps.push_back(s); }, nullptr,
          &err)) {
    std::fprintf(stderr, "bench_remission: %s\n", err.c_str());
    return 1;
  }
  // ---- the model ----
  RemissionClassifierConfig rc;
  rc.lut_interpolate_logit = logit_table;
  rc.lut_refine = refine;
  rc.lut_refine_band = refine_band;
  rc.lut_refine_error = refine_error;
  rc.lut_refine_boundary_error = refine_boundary_error;
  rc.lut_refine_max_factor = refine_factor;
  rc.lut_refine_max_mb = refine_mb;
  if (nodes[0] > 0) {
    rc.lut_range_nodes = nodes[0];
    rc.lut_incidence_nodes = nodes[1];
    rc.lut_remission_nodes = nodes[2];
  }
  std::string why;
  if (!rc.validate(&why)) {
    std::fprintf(stderr, "bench_remission: %s\n", why.c_str());
    return 2;
  }
  RemissionClassifier clf(rc);
  // The same model in a table without refined cells, to show what refinement costs.
  RemissionClassifierConfig rc_plain = rc;
  rc_plain.lut_refine = false;
  RemissionClassifier plain(rc_plain);
  if (!model.empty()) {
    if (!clf.load(model, &err) || !plain.load(model, &err)) {
      std::fprintf(stderr, "bench_remission: %s\n", err.c_str());
      return 1;
    }
  } else {
    std::vector<LabelledPoint> pts;
    SimSweepConfig tc;
    tc.scenario = "training";
    tc.seed = seed + 100;
    SimSweepInfo info;
    if (!simulateSweeps(
            tc,
            [&](const Sweep& s, const std::vector<Material>& truth) {
              collectLabelledPoints(s, truth, info.angle_min, info.angle_increment, rc.max_range,
                                    &pts);
            },
            &info, &err)) {
      std::fprintf(stderr, "bench_remission: %s\n", err.c_str());
      return 1;
    }
    std::vector<std::vector<double>> X;
    std::vector<int> y;
    for (const auto& p : pts) {
      X.push_back({p.range, p.incidence, p.remission});
      y.push_back(p.label);
    }
    const SvmTrainConfig c = RemissionModelTrainConfig().svm;  // as the tools train it
    std::shared_ptr<const SvmClassifier> svm(SvmClassifier::train(X, y, c, nullptr, &err));
    if (!svm || !clf.setModel(svm, &err) || !plain.setModel(svm, &err)) {
      std::fprintf(stderr, "bench_remission: %s\n", err.c_str());
      return 1;
    }
    if (!save.empty() &&
        !svm->save(save,
                   RemissionClassifier::modelMetadata(info.sensor, info.platform, rc.max_range),
                   &err)) {
      std::fprintf(stderr, "bench_remission: %s\n", err.c_str());
      return 1;
    }
  }
  // Points the model is asked about (valid, in range, in the box).
  struct Q {
    float r, i, m;
  };
  std::vector<Q> q;
  std::size_t all_points = 0;
  for (const Sweep& s : sweeps) {
    all_points += s.points.size();
    for (const SweepPoint& p : s.points) {
      RemissionOutcome o;
      if (!p.valid()) continue;
      clf.probabilityLut(p.range, p.incidence, p.remission, &o);
      if (o == RemissionOutcome::Classified) q.push_back({p.range, p.incidence, p.remission});
    }
  }
  if (q.empty()) {
    std::fprintf(stderr, "bench_remission: no classifiable points\n");
    return 1;
  }
  // LUT on the classifiable points (the batch kernel classify() runs per point), repeated
  // for a stable timing.
  std::vector<float> rim(3 * q.size()), lut_out(q.size());
  for (std::size_t k = 0; k < q.size(); ++k) {
    rim[3 * k] = q[k].r;
    rim[3 * k + 1] = q[k].i;
    rim[3 * k + 2] = q[k].m;
  }
  // Five rounds alternate the table and libsvm (so load on a shared machine hits both alike);
  // each rate is the best round's. libsvm runs on successive slices of the same points.
  const SvmClassifier& svm = *clf.svm();
  double sink = 0.0, lut_rate = 0.0, plain_rate = 0.0, svm_rate = 0.0;
  std::vector<double> exact;
  exact.reserve(q.size());
  std::vector<float> plain_out(q.size());
  for (int round = 0; round < 5; ++round) {
    for (RemissionClassifier* c : {&clf, &plain}) {
      std::vector<float>& out = c == &clf ? lut_out : plain_out;
      std::size_t n = 0;
      const double a0 = now();
      double a1 = a0;
      while (a1 - a0 < 0.2) {
        c->probabilityLut(rim.data(), q.size(), out.data());
        sink += out[n % q.size()];
        n += q.size();
        a1 = now();
      }
      double& rate = c == &clf ? lut_rate : plain_rate;
      rate = std::max(rate, n / (a1 - a0));
    }
    if (exact.size() >= q.size()) continue;
    const std::size_t start = exact.size();
    const double b0 = now();
    double b1 = b0;
    while (exact.size() < q.size()) {
      const Q& p = q[exact.size()];
      const double x[3] = {p.r, p.i, p.m};
      exact.push_back(svm.probability(x));  // libsvm's svm_predict_values + Platt
      if ((exact.size() & 1023) == 0 && (b1 = now()) - b0 > 4.0) break;
    }
    b1 = now();
    svm_rate = std::max(svm_rate, (exact.size() - start) / (b1 - b0));
  }
  // The per-call API (gating with outcome, double arguments) for comparison.
  std::size_t call_n = 0;
  const double tc0 = now();
  double tc1 = tc0;
  while (tc1 - tc0 < 1.0) {
    for (const Q& p : q) sink += clf.probabilityLut(p.r, p.i, p.m);
    call_n += q.size();
    tc1 = now();
  }
  // Whole sweeps through classify() (gating included), as the nodelet runs it.
  std::vector<float> out;
  std::size_t sweep_n = 0;
  const double t2 = now();
  double t3 = t2;
  while (t3 - t2 < 1.0) {
    for (const Sweep& s : sweeps) {
      clf.classify(s, &out, nullptr);
      sink += out.empty() ? 0.0 : out[0];
    }
    sweep_n += all_points;
    t3 = now();
  }
  std::size_t agree = 0, plain_agree = 0;
  double max_abs = 0.0, sum_abs = 0.0, plain_max_abs = 0.0;
  for (std::size_t k = 0; k < exact.size(); ++k) {
    plain_agree += (plain_out[k] >= 0.5f) == (exact[k] >= 0.5);
    plain_max_abs = std::max(plain_max_abs, std::fabs(plain_out[k] - exact[k]));
  }

  for (std::size_t k = 0; k < exact.size(); ++k) {
    const double pl = lut_out[k];
    if ((pl >= 0.5) == (exact[k] >= 0.5)) ++agree;
    max_abs = std::max(max_abs, std::fabs(pl - exact[k]));
    sum_abs += std::fabs(pl - exact[k]);
  }
  // Uniform random points over the box, where the model is covered: the table must hold
  // everywhere it may be asked, not only where this sweep set's points fall.
  const RemissionFeatureBox& b = clf.box();
  std::size_t box_n = 0, box_agree = 0;
  double box_max_abs = 0.0;
  {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int k = 0; k < 200000; ++k) {
      float x[3];
      for (int j = 0; j < 3; ++j)
        x[j] = static_cast<float>(b.min[j] + u(rng) * (b.max[j] - b.min[j]));
      RemissionOutcome o;
      const double pl = clf.probabilityLut(x[0], x[1], x[2], &o);
      if (o != RemissionOutcome::Classified) continue;
      const double xd[3] = {x[0], x[1], x[2]};
      const double pe = svm.probability(xd);
      ++box_n;
      box_agree += (pl >= 0.5) == (pe >= 0.5);
      box_max_abs = std::max(box_max_abs, std::fabs(pl - pe));
    }
  }
  std::printf("sweeps: %zu\nsweep_points: %zu\nclassified_points: %zu\n", sweeps.size(), all_points,
              q.size());
  std::printf("support_vectors: %zu\n", clf.svm()->supportVectors());
  std::printf("lut_table: %s\n", logit_table ? "logit" : "probability");
  std::printf("lut_nodes: %dx%dx%d\nlut_bytes: %zu\nlut_build_s: %.3f\n", rc.lut_range_nodes,
              rc.lut_incidence_nodes, rc.lut_remission_nodes, clf.lutBytes(),
              clf.lutBuildSeconds());
  std::printf("lut_refined_cells: %zu\nlut_exact_cells: %zu\nlut_cells: %zu\nlut_refine_bytes: %zu\n",
              clf.lutRefinedCells(), clf.lutExactCells(), clf.lutCells(), clf.lutRefineBytes());
  std::printf("lut_cell_range_m: %.4f\nlut_cell_incidence_rad: %.4f\nlut_cell_remission: %.2f\n",
              (b.max[0] - b.min[0]) / (rc.lut_range_nodes - 1),
              (b.max[1] - b.min[1]) / (rc.lut_incidence_nodes - 1),
              (b.max[2] - b.min[2]) / (rc.lut_remission_nodes - 1));
  std::printf("lut_points_per_s: %.0f\n", lut_rate);
  std::printf("lut_single_call_points_per_s: %.0f\n", call_n / (tc1 - tc0));
  std::printf("classify_sweep_points_per_s: %.0f\n", sweep_n / (t3 - t2));
  std::printf("libsvm_points_per_s: %.0f\n", svm_rate);
  std::printf("libsvm_points_timed: %zu\n", exact.size());
  std::size_t kind[3] = {0, 0, 0};
  for (const Q& p : q) {
    const int k = clf.lutCellKind(p.r, p.i, p.m);
    if (k >= 0) ++kind[k];
  }
  std::printf("lut_points_in_refined_cells: %.6f\nlut_points_in_exact_cells: %.6f\n",
              static_cast<double>(kind[1]) / q.size(), static_cast<double>(kind[2]) / q.size());
  std::printf("lut_speedup: %.1f\n", lut_rate / svm_rate);
  std::printf("lut_unrefined_points_per_s: %.0f\nlut_unrefined_speedup: %.1f\n", plain_rate,
              plain_rate / svm_rate);
  std::printf("lut_unrefined_label_agreement: %.6f\nlut_unrefined_probability_max_abs_error: %.5f\n",
              static_cast<double>(plain_agree) / exact.size(), plain_max_abs);
  std::printf("lut_label_agreement: %.6f\n", static_cast<double>(agree) / exact.size());
  std::printf("lut_probability_max_abs_error: %.5f\n", max_abs);
  std::printf("lut_probability_mean_abs_error: %.6f\n", sum_abs / exact.size());
  std::printf("lut_box_points: %zu\nlut_box_label_agreement: %.6f\n"
              "lut_box_probability_max_abs_error: %.5f\n",
              box_n, box_n ? static_cast<double>(box_agree) / box_n : 0.0, box_max_abs);
  std::fprintf(stderr, "(checksum %g)\n", sink);
  return 0;
}
