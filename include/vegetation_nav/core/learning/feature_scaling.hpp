#pragma once
/// @file Per-feature scaling (the SVM's input normalisation, stored with the model): min-max to
/// [0, 1], optionally after a variance-stabilising asinh(x / s) per feature.
#include <cmath>
#include <cstddef>
#include <vector>

namespace vegetation_nav {

/// Per-feature min-max scaling to [0, 1]; constant features map to 0. A feature j with
/// asinh_scale[j] = s > 0 is first mapped to asinh(x / s): linear below s, logarithmic above.
/// That is the variance-stabilising transform of a value whose noise is relative plus an
/// additive floor (s = floor / relative noise), and it turns a multiplicative law (remission
/// ~ reflectance * response(range) / range^2) into an additive one, so that one RBF length
/// scale fits dark near-range and bright far-range returns alike. min / max stay in the
/// feature's own units (they are the model's feature box).
struct FeatureScaling {
  std::vector<double> min, max;
  std::vector<double> asinh_scale;  ///< per feature, 0 = linear; empty = all linear
  void fit(const std::vector<std::vector<double>>& X);
  /// out[i] = (T(x[i]) - T(min[i])) / (T(max[i]) - T(min[i])) (0 for constant features).
  void apply(const double* x, double* out) const;
  double scaled(std::size_t j, double x) const;  ///< apply() for feature j alone
  /// The largest d scaled(j, x) / dx over [lo, hi] (how finely a table over x must sample).
  double maxSlope(std::size_t j, double lo, double hi) const;
  std::size_t dims() const { return min.size(); }
  bool linear(std::size_t j) const { return j >= asinh_scale.size() || !(asinh_scale[j] > 0.0); }
  /// The per-feature transform: asinh(x / s) for s > 0, else x (shared with the coverage mask).
  static double transform(double x, double s) { return s > 0.0 ? std::asinh(x / s) : x; }

 private:
  double transformFeature(std::size_t j, double x) const;
};

}  // namespace vegetation_nav
