#include "vegetation_nav/core/remission/baselines.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace vegetation_nav {

namespace {

// Both fits' input check; *n_pos = the vegetation labels, *sum_pos / *sum_neg the classes'
// remission sums.
bool checkThresholdInput(const std::vector<double>& remission, const std::vector<int>& label,
                         std::size_t* n_pos, double* sum_pos, double* sum_neg, std::string* err) {
  if (remission.empty() || remission.size() != label.size()) {
    if (err) *err = "threshold fit: need equally many (> 0) remissions and labels";
    return false;
  }
  *n_pos = 0;
  *sum_pos = *sum_neg = 0.0;
  for (std::size_t i = 0; i < remission.size(); ++i) {
    if (!std::isfinite(remission[i]) || (label[i] != 0 && label[i] != 1)) {
      if (err) *err = "threshold fit: non-finite remission or label other than 0/1";
      return false;
    }
    *n_pos += static_cast<std::size_t>(label[i]);
    (label[i] ? *sum_pos : *sum_neg) += remission[i];
  }
  return true;
}

}  // namespace

bool RemissionThreshold::fit(const std::vector<double>& remission, const std::vector<int>& label,
                             std::string* err) {
  std::size_t n_pos = 0;
  double sum_pos = 0.0, sum_neg = 0.0;
  if (!checkThresholdInput(remission, label, &n_pos, &sum_pos, &sum_neg, err)) return false;
  const std::size_t n = remission.size(), n_neg = n - n_pos;
  mean_vegetation = n_pos ? sum_pos / static_cast<double>(n_pos) : 0.0;
  mean_street = n_neg ? sum_neg / static_cast<double>(n_neg) : 0.0;
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return remission[a] < remission[b]; });
  // Threshold below everything: "above" classifies all as vegetation.
  std::size_t pos_below = 0, neg_below = 0;
  std::size_t best_correct = std::max(n_pos, n_neg);
  threshold = remission[order[0]] - 1.0;
  vegetation_above = n_pos >= n_neg;
  for (std::size_t k = 0; k < n; ++k) {
    (label[order[k]] == 1 ? pos_below : neg_below) += 1;
    if (k + 1 < n && remission[order[k + 1]] == remission[order[k]]) continue;
    const double t = k + 1 < n ? 0.5 * (remission[order[k]] + remission[order[k + 1]])
                               : remission[order[k]] + 1.0;
    const std::size_t above = neg_below + (n_pos - pos_below);  // vegetation above t
    const std::size_t below = pos_below + (n_neg - neg_below);  // vegetation below t
    if (above > best_correct) {
      best_correct = above;
      threshold = t;
      vegetation_above = true;
    }
    if (below > best_correct) {
      best_correct = below;
      threshold = t;
      vegetation_above = false;
    }
  }
  training_accuracy = static_cast<double>(best_correct) / static_cast<double>(n);
  return true;
}

bool RemissionThreshold::fitClassMeans(const std::vector<double>& remission,
                                       const std::vector<int>& label, std::string* err) {
  std::size_t n_pos = 0;
  double sum_pos = 0.0, sum_neg = 0.0;
  if (!checkThresholdInput(remission, label, &n_pos, &sum_pos, &sum_neg, err)) return false;
  const std::size_t n = remission.size(), n_neg = n - n_pos;
  if (n_pos == 0 || n_neg == 0) {
    if (err) *err = "threshold fit: the class means need points of both classes";
    return false;
  }
  mean_vegetation = sum_pos / static_cast<double>(n_pos);
  mean_street = sum_neg / static_cast<double>(n_neg);
  threshold = 0.5 * (mean_vegetation + mean_street);
  vegetation_above = mean_vegetation >= mean_street;
  std::size_t correct = 0;
  for (std::size_t i = 0; i < n; ++i) correct += predict(remission[i]) == label[i];
  training_accuracy = static_cast<double>(correct) / static_cast<double>(n);
  return true;
}

void rangeDifferenceFeatures(const Sweep& sweep, double angle_min, double angle_increment,
                             std::vector<RangeDifferenceFeature>* out) {
  out->assign(sweep.points.size(), RangeDifferenceFeature());
  if (sweep.beams == 0 ||
      sweep.points.size() != static_cast<std::size_t>(sweep.scans) * sweep.beams)
    return;
  for (uint32_t s = 0; s < sweep.scans; ++s) {
    for (uint32_t b = 2; b < sweep.beams; ++b) {
      const SweepPoint& p0 = sweep.at(s, b);
      const SweepPoint& p1 = sweep.at(s, b - 1);
      const SweepPoint& p2 = sweep.at(s, b - 2);
      if (!p0.valid() || !p1.valid() || !p2.valid()) continue;
      auto x = [&](const SweepPoint& p) {
        return static_cast<double>(p.range) * std::cos(angle_min + angle_increment * p.beam);
      };
      const double d_i = x(p0) - x(p1), d_prev = x(p1) - x(p2);
      RangeDifferenceFeature& f = (*out)[static_cast<std::size_t>(s) * sweep.beams + b];
      f.roughness = static_cast<float>(std::fabs(d_i - d_prev));
      f.range = p0.range;
      f.valid = std::isfinite(f.roughness) && std::isfinite(f.range);
    }
  }
}

}  // namespace vegetation_nav
