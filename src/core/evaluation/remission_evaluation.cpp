#include "vegetation_nav/core/evaluation/remission_evaluation.hpp"

#include <algorithm>
#include <cstdio>
#include <limits>

#include "vegetation_nav/core/sim/world.hpp"

namespace vegetation_nav {
namespace {

std::string kv(const std::string& key, double v, const char* fmt = "%.6f") {
  char num[64];
  std::snprintf(num, sizeof(num), fmt, v);
  return key + ": " + num + "\n";
}
std::string kv(const std::string& key, uint64_t v) { return key + ": " + std::to_string(v) + "\n"; }

}  // namespace

RemissionScores scoreRemission(const RemissionClassifier& deployed,
                               const RemissionClassifier& unmasked,
                               const std::vector<LabelledPoint>& test,
                               const RemissionPointVisitor& each) {
  RemissionScores s;
  s.test_points = test.size();
  s.range_points.assign(12, 0);
  s.range_errors.assign(12, 0);
  for (const LabelledPoint& p : test) {
    RemissionOutcome o, ou;
    const double pl = deployed.probabilityLut(p.range, p.incidence, p.remission, &o);
    const double pu = unmasked.probabilityLut(p.range, p.incidence, p.remission, &ou);
    if (each) each(p, pl, o, pu);
    const bool truth = p.label == 1;
    if (ou == RemissionOutcome::Classified) s.unmasked.add(truth, pu >= 0.5);
    if (o != RemissionOutcome::Classified) {
      ++(o == RemissionOutcome::Uncovered ? s.uncovered : s.outside_box);
      continue;
    }
    const bool pred = pl >= 0.5;
    s.lut.add(truth, pred);
    s.materials.add(p.material, pred);
    const std::size_t r = std::min<std::size_t>(11, static_cast<std::size_t>(p.range * 2.0));
    ++s.range_points[r];
    if (pred != truth) ++s.range_errors[r];
    // The exact SVM on the same points (its own coverage test differs at the mask's edges).
    s.exact.add(truth, unmasked.probabilityExact(p.range, p.incidence, p.remission) >= 0.5);
  }
  return s;
}

std::string RemissionScores::report() const {
  std::string r;
  char line[256];
  std::snprintf(line, sizeof(line),
                "# Table I (rows: predicted, columns: true)   vegetation   street\n"
                "#   vegetation %26llu %8llu\n#   street     %26llu %8llu\n",
                (unsigned long long)lut.tp, (unsigned long long)lut.fp, (unsigned long long)lut.fn,
                (unsigned long long)lut.tn);
  r += line;
  r += kv("table_veg_as_veg", lut.tp) + kv("table_street_as_veg", lut.fp);
  r += kv("table_veg_as_street", lut.fn) + kv("table_street_as_street", lut.tn);
  r += kv("remission_outside_box", outside_box) + kv("remission_uncovered", uncovered);
  r += kv("remission_classified_share", test_points ? double(lut.total()) / test_points : 0.0);
  r += kv("remission_precision", lut.precision()) + kv("remission_recall", lut.recall());
  r += kv("remission_accuracy", lut.accuracy());
  for (std::size_t m = 0; m < materials.as_street.size(); ++m) {
    const Material mat = static_cast<Material>(m);
    const uint64_t n = materials.as_street[m] + materials.as_vegetation[m];
    // None: a point of unknown material (a user's labelled CSV), not broken down.
    if (!n || mat == Material::None) continue;
    const uint64_t wrong = isVegetation(mat) ? materials.as_street[m] : materials.as_vegetation[m];
    r += kv(std::string("remission_errors_") + sim::materialName(mat), wrong);
    r += kv(std::string("remission_points_") + sim::materialName(mat), n);
  }
  for (std::size_t b = 0; b < range_points.size(); ++b)
    if (range_points[b]) {
      std::snprintf(line, sizeof(line), "remission_error_rate_range_%02d_%02ddm",
                    static_cast<int>(b * 5), static_cast<int>(b * 5 + 5));
      r += kv(line, double(range_errors[b]) / range_points[b]);
    }
  r += kv("remission_unmasked_precision", unmasked.precision());
  r += kv("remission_unmasked_recall", unmasked.recall());
  r += kv("remission_unmasked_classified_share",
          test_points ? double(unmasked.total()) / test_points : 0.0);
  r += kv("remission_exact_precision", exact.precision());
  r += kv("remission_exact_recall", exact.recall());
  return r;
}

bool scoreBaselines(const std::vector<LabelledPoint>& train, const std::vector<LabelledPoint>& test,
                    const SvmTrainConfig& svm, BaselineScores* out, std::string* err) {
  // Baseline 1: one remission threshold, range and incidence ignored (the paper's Fig. 3).
  std::vector<double> rem;
  std::vector<int> y;
  for (const LabelledPoint& p : train) {
    rem.push_back(p.remission);
    y.push_back(p.label);
  }
  if (!out->threshold.fitClassMeans(rem, y, err) || !out->best_threshold.fit(rem, y, err))
    return false;
  std::vector<double> near_veg, far_street;
  for (const LabelledPoint& p : test) {
    const bool truth = p.label == 1, near = p.range < out->near_range_m;
    const bool pred = out->threshold.predict(p.remission) == 1;
    out->threshold_all.add(truth, pred);
    (near ? out->threshold_near : out->threshold_far).add(truth, pred);
    const bool best = out->best_threshold.predict(p.remission) == 1;
    out->best_threshold_all.add(truth, best);
    (near ? out->best_threshold_near : out->best_threshold_far).add(truth, best);
    if (near && truth) near_veg.push_back(p.remission);
    if (!near && !truth) far_street.push_back(p.remission);
  }
  out->near_vegetation_in_far_street = std::numeric_limits<double>::quiet_NaN();
  if (!near_veg.empty() && !far_street.empty()) {
    std::sort(far_street.begin(), far_street.end());
    const auto quantile = [&](double q) {
      return far_street[static_cast<std::size_t>(q * static_cast<double>(far_street.size() - 1))];
    };
    const double lo = quantile(0.05), hi = quantile(0.95);
    std::size_t in = 0;
    for (double r : near_veg) in += r >= lo && r <= hi;
    out->near_vegetation_in_far_street = static_cast<double>(in) / near_veg.size();
  }
  // Baseline 2: the range-difference roughness SVM (Sec. VI-A).
  std::vector<std::vector<double>> Xr;
  std::vector<int> yr;
  for (const LabelledPoint& p : train)
    if (p.roughness_valid) {
      Xr.push_back({p.roughness, p.range});
      yr.push_back(p.label);
    }
  SvmTrainConfig rtc = svm;
  rtc.feature_asinh_scale.clear();  // other features than the remission SVM's
  rtc.log2_step = 2;                // the paper gives no grid for the baseline: the coarse one
  rtc.max_search_samples = std::min<std::size_t>(svm.max_search_samples, 1500);
  rtc.max_train_samples =
      std::min<std::size_t>(svm.max_train_samples ? svm.max_train_samples : 5000, 5000);
  rtc.log2_c_max = std::min(rtc.log2_c_max, 9);
  std::unique_ptr<SvmClassifier> rough(SvmClassifier::train(Xr, yr, rtc, nullptr, err));
  if (!rough) {
    if (err) *err = "range-difference SVM: " + *err;
    return false;
  }
  for (const LabelledPoint& p : test)
    if (p.roughness_valid) {
      const double x[2] = {p.roughness, p.range};
      out->range_difference.add(p.label == 1, rough->predict(x) == 1);
    }
  out->range_difference_cv = rough->cvAccuracy();
  out->range_difference_log2_l = rough->log2L();
  out->range_difference_log2_c = rough->log2C();
  return true;
}

std::string BaselineScores::report() const {
  // threshold_*: the paper's rule (class means); best_threshold_*: the fitted optimum.
  std::string r = kv("threshold_value", threshold.threshold, "%.1f");
  r += kv("threshold_mean_vegetation", threshold.mean_vegetation, "%.1f");
  r += kv("threshold_mean_street", threshold.mean_street, "%.1f");
  r += kv("threshold_accuracy", threshold_all.accuracy());
  r += kv("threshold_accuracy_near", threshold_near.accuracy());
  r += kv("threshold_accuracy_far", threshold_far.accuracy());
  r += kv("threshold_points_near", threshold_near.total());
  r += kv("best_threshold_value", best_threshold.threshold, "%.1f");
  r += kv("best_threshold_accuracy", best_threshold_all.accuracy());
  r += kv("best_threshold_accuracy_near", best_threshold_near.accuracy());
  r += kv("best_threshold_accuracy_far", best_threshold_far.accuracy());
  r += kv("near_vegetation_in_far_street", near_vegetation_in_far_street);
  r += kv("range_difference_points", range_difference.total());
  r += kv("range_difference_accuracy", range_difference.accuracy());
  r += kv("range_difference_cv_accuracy", range_difference_cv);
  r += kv("range_difference_log2_l", range_difference_log2_l, "%g");
  r += kv("range_difference_log2_c", range_difference_log2_c, "%g");
  return r;
}

}  // namespace vegetation_nav
