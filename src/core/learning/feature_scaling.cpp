#include "vegetation_nav/core/learning/feature_scaling.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vegetation_nav {

void FeatureScaling::fit(const std::vector<std::vector<double>>& X) {
  const std::size_t d = X.empty() ? 0 : X[0].size();
  min.assign(d, std::numeric_limits<double>::infinity());
  max.assign(d, -std::numeric_limits<double>::infinity());
  for (const auto& row : X)
    for (std::size_t j = 0; j < d; ++j) {
      min[j] = std::min(min[j], row[j]);
      max[j] = std::max(max[j], row[j]);
    }
}

double FeatureScaling::transformFeature(std::size_t j, double x) const {
  return linear(j) ? x : transform(x, asinh_scale[j]);
}

double FeatureScaling::scaled(std::size_t j, double x) const {
  const double lo = transformFeature(j, min[j]), span = transformFeature(j, max[j]) - lo;
  return span > 0.0 ? (transformFeature(j, x) - lo) / span : 0.0;
}

void FeatureScaling::apply(const double* x, double* out) const {
  for (std::size_t j = 0; j < min.size(); ++j) out[j] = scaled(j, x[j]);
}

double FeatureScaling::maxSlope(std::size_t j, double lo, double hi) const {
  const double span = transformFeature(j, max[j]) - transformFeature(j, min[j]);
  if (!(span > 0.0)) return 0.0;
  if (linear(j)) return 1.0 / span;
  // d asinh(x / s) / dx = 1 / sqrt(s^2 + x^2): steepest where |x| is smallest.
  const double s = asinh_scale[j];
  const double x0 = (lo <= 0.0 && hi >= 0.0) ? 0.0 : std::min(std::fabs(lo), std::fabs(hi));
  return 1.0 / (std::sqrt(s * s + x0 * x0) * span);
}

}  // namespace vegetation_nav
