// Benchmarks the remission classifier's lookup table against exact libsvm evaluation on one
// simulated sweep set: prints lut_points_per_s, libsvm_points_per_s, lut_speedup and
// lut_label_agreement (share of classified points where table and SVM agree on the label).
//   bench_remission [--model PREFIX] [--seed N] [--sweeps N]
// Without --model a model is trained on a training world (seed N+100, coarse grid).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "tool_args.hpp"
#include "vegetation_nav/core/remission_classifier.hpp"
#include "vegetation_nav/core/remission_dataset.hpp"
#include "vegetation_nav/core/svm.hpp"

using namespace vegetation_nav;

namespace {
double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

int main(int argc, char** argv) {
  std::string model;
  uint64_t seed = 1;
  std::size_t n_sweeps = 20;
  bool logit_table = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] { return vegetation_nav::tools::argValue(argc, argv, &i, a); };
    if (a == "--model")
      model = next();
    else if (a == "--seed")
      seed = vegetation_nav::tools::argUint(next());
    else if (a == "--sweeps")
      n_sweeps = vegetation_nav::tools::argUint(next());
    else if (a == "--logit-table")
      logit_table = true;
    else {
      std::fprintf(stderr,
                   "usage: bench_remission [--model PREFIX] [--seed N] [--sweeps N] "
                   "[--logit-table]\n");
      return a == "-h" || a == "--help" ? 0 : 2;
    }
  }
  std::string err;
  // ---- the sweep set ----
  std::vector<Sweep> sweeps;
  SimSweepConfig sc;
  sc.scenario = "test";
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
  RemissionClassifier clf(rc);
  if (!model.empty()) {
    if (!clf.load(model, &err)) {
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
    SvmTrainConfig c;
    c.log2_step = 2;
    c.max_train_samples = 20000;
    std::shared_ptr<const SvmClassifier> svm(SvmClassifier::train(X, y, c, nullptr, &err));
    if (!svm || !clf.setModel(svm, &err)) {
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
  // LUT on the classifiable points, repeated for a stable timing.
  double sink = 0.0;
  std::size_t lut_n = 0;
  const double t0 = now();
  double t1 = t0;
  while (t1 - t0 < 1.0) {
    for (const Q& p : q) sink += clf.probabilityLut(p.r, p.i, p.m);
    lut_n += q.size();
    t1 = now();
  }
  const double lut_rate = lut_n / (t1 - t0);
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
  // libsvm on (a time-bounded prefix of) the same points.
  std::size_t svm_n = 0, agree = 0;
  double max_abs = 0.0, sum_abs = 0.0;
  const double t4 = now();
  double t5 = t4;
  std::vector<double> exact;
  exact.reserve(q.size());
  for (; svm_n < q.size(); ++svm_n) {
    exact.push_back(clf.probabilityExact(q[svm_n].r, q[svm_n].i, q[svm_n].m));
    if ((svm_n & 1023) == 0 && (t5 = now()) - t4 > 20.0) break;
  }
  t5 = now();
  const double svm_rate = exact.size() / (t5 - t4);
  for (std::size_t k = 0; k < exact.size(); ++k) {
    const double pl = clf.probabilityLut(q[k].r, q[k].i, q[k].m);
    if ((pl >= 0.5) == (exact[k] >= 0.5)) ++agree;
    max_abs = std::max(max_abs, std::fabs(pl - exact[k]));
    sum_abs += std::fabs(pl - exact[k]);
  }
  const RemissionFeatureBox& b = clf.box();
  std::printf("sweeps: %zu\nsweep_points: %zu\nclassified_points: %zu\n", sweeps.size(), all_points,
              q.size());
  std::printf("support_vectors: %zu\n", clf.svm()->supportVectors());
  std::printf("lut_table: %s\n", logit_table ? "logit" : "probability");
  std::printf("lut_nodes: %dx%dx%d\nlut_bytes: %zu\nlut_build_s: %.3f\n", rc.lut_range_nodes,
              rc.lut_incidence_nodes, rc.lut_remission_nodes, clf.lutBytes(),
              clf.lutBuildSeconds());
  std::printf("lut_cell_range_m: %.4f\nlut_cell_incidence_rad: %.4f\nlut_cell_remission: %.2f\n",
              (b.max[0] - b.min[0]) / (rc.lut_range_nodes - 1),
              (b.max[1] - b.min[1]) / (rc.lut_incidence_nodes - 1),
              (b.max[2] - b.min[2]) / (rc.lut_remission_nodes - 1));
  std::printf("lut_points_per_s: %.0f\n", lut_rate);
  std::printf("classify_sweep_points_per_s: %.0f\n", sweep_n / (t3 - t2));
  std::printf("libsvm_points_per_s: %.0f\n", svm_rate);
  std::printf("libsvm_points_timed: %zu\n", exact.size());
  std::printf("lut_speedup: %.1f\n", lut_rate / svm_rate);
  std::printf("lut_label_agreement: %.6f\n", static_cast<double>(agree) / exact.size());
  std::printf("lut_probability_max_abs_error: %.5f\n", max_abs);
  std::printf("lut_probability_mean_abs_error: %.6f\n", sum_abs / exact.size());
  std::fprintf(stderr, "(checksum %g)\n", sink);
  return 0;
}
