#pragma once
/// @file Scoring the remission classifier and the paper's baselines on truth-labelled test
/// points (Wurm et al. Sec. VI-A/B): the one evaluation evaluate_remission prints and the
/// tests check. Vegetation is the positive class.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "vegetation_nav/core/datasets/remission_dataset.hpp"
#include "vegetation_nav/core/evaluation/confusion.hpp"
#include "vegetation_nav/core/learning/svm.hpp"
#include "vegetation_nav/core/remission/baselines.hpp"
#include "vegetation_nav/core/remission/remission_classifier.hpp"

namespace vegetation_nav {

struct RemissionScores {
  BinaryConfusion lut;       ///< the deployed classifier (table, coverage mask) where it classified
  BinaryConfusion exact;     ///< exact libsvm on the same points
  BinaryConfusion unmasked;  ///< the table without the coverage mask, where it classified
  MaterialConfusion materials;  ///< the deployed classifier's predictions by true material
  std::vector<uint64_t> range_points, range_errors;  ///< per 0.5 m range bin (last: >= 5.5 m)
  uint64_t outside_box = 0;  ///< no evidence: outside the feature box / beyond max range
  uint64_t uncovered = 0;    ///< no evidence: outside the training coverage
  std::size_t test_points = 0;
  /// `remission_*` key: value lines (Table I, precision/recall, per material and range).
  std::string report() const;
};

/// Per test point: the point, the deployed p and outcome, the unmasked p (for CSV dumps).
using RemissionPointVisitor =
    std::function<void(const LabelledPoint&, double p, RemissionOutcome o, double p_unmasked)>;

/// Scores `deployed` (and, on the same points, the exact SVM and `unmasked`, the same model
/// without its coverage mask) on `test`.
RemissionScores scoreRemission(const RemissionClassifier& deployed,
                               const RemissionClassifier& unmasked,
                               const std::vector<LabelledPoint>& test,
                               const RemissionPointVisitor& each = {});

struct BaselineScores {
  /// The paper's Fig. 3 rule (the midpoint of the class means), fitted on the training points.
  RemissionThreshold threshold;
  BinaryConfusion threshold_all;   ///< on every test point
  BinaryConfusion threshold_near;  ///< test points closer than `near_range_m`
  BinaryConfusion threshold_far;   ///< the others
  /// The best single threshold on the training points (a stronger baseline than the paper's).
  RemissionThreshold best_threshold;
  BinaryConfusion best_threshold_all, best_threshold_near, best_threshold_far;
  /// Share of the near-range test vegetation whose remission lies within the 5-95 %
  /// quantiles of the far-range test street (the paper's Fig. 2: near vegetation as dark as far
  /// street); NaN without such points.
  double near_vegetation_in_far_street = 0.0;
  BinaryConfusion range_difference;  ///< test points with a valid roughness feature
  double range_difference_cv = 0.0, range_difference_log2_l = 0.0, range_difference_log2_c = 0.0;
  double near_range_m = 3.0;
  std::string report() const;  ///< threshold_* and range_difference_* key: value lines
};

/// Fits and scores the paper's two baselines: a remission threshold (Fig. 3; and beside it the
/// best single threshold) and the range-difference roughness SVM of Sec. VI-A (trained with
/// `svm`, on a coarse grid with C <= 2^9: the roughness classes overlap heavily and libsvm runs
/// into its iteration limit above that). False + *err when a fit fails.
bool scoreBaselines(const std::vector<LabelledPoint>& train, const std::vector<LabelledPoint>& test,
                    const SvmTrainConfig& svm, BaselineScores* out, std::string* err);

}  // namespace vegetation_nav
