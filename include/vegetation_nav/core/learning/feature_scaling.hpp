#pragma once
/// @file Per-feature min-max scaling (the SVM's input normalisation, stored with the model).
#include <cstddef>
#include <vector>

namespace vegetation_nav {

/// Per-feature min-max scaling to [0, 1]; constant features map to 0.
struct FeatureScaling {
  std::vector<double> min, max;
  void fit(const std::vector<std::vector<double>>& X);
  /// out[i] = (x[i] - min[i]) / (max[i] - min[i]) (0 for constant features).
  void apply(const double* x, double* out) const;
  std::size_t dims() const { return min.size(); }
};

}  // namespace vegetation_nav
