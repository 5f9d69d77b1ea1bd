#pragma once
/// @file The paper's comparison classifiers, run through the same evaluation as the remission
/// SVM: (1) one remission threshold that ignores range and incidence (Wurm et al. Fig. 3: the
/// midpoint of the two classes' mean remissions; also the best single threshold) and
/// (2) range-difference roughness features of Sec. VI-A, d_i = x_i - x_{i-1} along a scan line
/// in the 2D scan plane, feature |d_i - d_{i-1}| plus the range, for an SVM.
#include <string>
#include <vector>

#include "vegetation_nav/core/sweep/sweep.hpp"

namespace vegetation_nav {

/// Baseline 1: vegetation iff remission is on the learnt side of one threshold.
struct RemissionThreshold {
  double threshold = 0.0;        ///< raw remission units
  bool vegetation_above = true;  ///< which side is vegetation
  double training_accuracy = 0.0;
  double mean_vegetation = 0.0, mean_street = 0.0;  ///< raw units, set by both fits
  /// Picks the threshold (midpoint between sorted neighbours) and side with the best
  /// training accuracy. False on empty input, non-finite values or labels other than 0/1.
  bool fit(const std::vector<double>& remission, const std::vector<int>& label, std::string* err);
  /// The paper's rule (Fig. 2 right, Fig. 3): a point goes to the class whose mean remission,
  /// over all ranges and incidences, is nearer, so the threshold is the midpoint of the two
  /// means. Weaker than fit() where the classes' spreads differ. False as fit(), or when
  /// either class is missing.
  bool fitClassMeans(const std::vector<double>& remission, const std::vector<int>& label,
                     std::string* err);
  int predict(double remission) const {
    return (remission > threshold) == vegetation_above ? 1 : 0;
  }
};

/// Baseline 2 features of one sweep point.
struct RangeDifferenceFeature {
  float roughness = 0.0f;  ///< [m] |d_i - d_{i-1}|
  float range = 0.0f;      ///< [m]
  bool valid = false;      ///< beams i, i-1, i-2 of the same line all returned
};

/// One feature per sweep point (out->size() == sweep.points.size()). Beam i of a line is at
/// scan-plane angle angle_min + i * angle_increment [rad]; x_i = r_i cos(angle).
void rangeDifferenceFeatures(const Sweep& sweep, double angle_min, double angle_increment,
                             std::vector<RangeDifferenceFeature>* out);

}  // namespace vegetation_nav
