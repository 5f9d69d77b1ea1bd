#include "vegetation_nav/core/learning/feature_scaling.hpp"

#include <algorithm>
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

void FeatureScaling::apply(const double* x, double* out) const {
  for (std::size_t j = 0; j < min.size(); ++j) {
    const double span = max[j] - min[j];
    out[j] = span > 0.0 ? (x[j] - min[j]) / span : 0.0;
  }
}

}  // namespace vegetation_nav
