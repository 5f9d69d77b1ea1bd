#pragma once
/// @file Generic binary C-SVM (RBF kernel, libsvm) with a deterministic grid search, 5-fold
/// cross-validation, min-max feature scaling and Platt probabilities fitted on out-of-fold
/// decision values. Shared by the remission classifier and the vibration classifier.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "vegetation_nav/core/learning/feature_scaling.hpp"
#include "vegetation_nav/core/learning/platt.hpp"

namespace vegetation_nav {

/// Grid search and training settings. The grid is the paper's: log2 l in [-15, 3],
/// log2 C in [-5, 15]; l is the RBF length scale in *scaled* feature units ([0, 1] per feature).
struct SvmTrainConfig {
  int log2_l_min = -15, log2_l_max = 3, log2_c_min = -5, log2_c_max = 15, log2_step = 1;
  int folds = 5;                          ///< cross-validation folds (>= 2)
  int threads = 2;                        ///< worker threads over grid points (>= 1)
  std::size_t max_search_samples = 3000;  ///< stratified subsample for the search (0 = all)
  std::size_t max_train_samples = 0;      ///< stratified subsample for the final model (0 = all)
  std::uint64_t seed = 1;                 ///< fold assignment and subsampling
  double cache_mb = 200;                  ///< libsvm kernel cache per training run [MB]
  double eps = 1e-3;                      ///< libsvm stopping tolerance
  /// Label rule. false (default): label = P(y=1|x) >= 0.5, so label and probability never
  /// disagree (Platt's B shifts the threshold slightly off f = 0). true: Platt B is fixed to 0,
  /// so f > 0 and p > 0.5 coincide.
  bool platt_zero_bias = false;
  /// Per feature: > 0 scales it by asinh(x / s) before min-max (FeatureScaling); empty or 0 =
  /// linear. Stored with the model.
  std::vector<double> feature_asinh_scale;
  bool validate(std::string* why) const;
};

/// One evaluated grid point.
struct SvmGridPoint {
  double log2_l, log2_c, cv_accuracy;
};

class SvmClassifier {
 public:
  /// Called after each grid point (under a lock, from worker threads).
  using Progress = std::function<void(const SvmGridPoint&, std::size_t done, std::size_t total)>;

  ~SvmClassifier();
  SvmClassifier(const SvmClassifier&) = delete;
  SvmClassifier& operator=(const SvmClassifier&) = delete;

  /// labels: 1 = positive (vegetation / soft ground), 0 = negative. Features are min-max scaled
  /// internally; the scale is stored with the model. RBF: gamma = 1 / (2 l^2).
  /// Returns nullptr (and *err) on bad input: empty, ragged rows, non-finite values, labels
  /// other than 0/1, a single class, or fewer samples per class than folds.
  static std::unique_ptr<SvmClassifier> train(const std::vector<std::vector<double>>& X,
                                              const std::vector<int>& y,
                                              const SvmTrainConfig& config,
                                              const Progress& progress, std::string* err);

  /// Calibrated margin: -(A f + B), the logit of probability(); > 0 = positive.
  /// x has dims() entries, unscaled. Non-finite input gives NaN.
  double decision(const double* x) const;
  /// Raw libsvm decision value f (positive class side > 0).
  double rawDecision(const double* x) const;
  /// Platt P(y = 1 | x), consistent with decision() sign and predict().
  double probability(const double* x) const;
  /// 1 if probability(x) >= 0.5 else 0.
  int predict(const double* x) const;
  /// Platt sigmoid of a raw decision value f.
  double probabilityFromRaw(double f) const;

  /// Raw decision value on already-scaled features (hot path of lookup-table builders).
  double rawDecisionScaled(const double* xs) const;

  /// The RBF expansion in scaled units, oriented so that
  /// f(xs) = sum_i coef[i] exp(-gamma |xs - sv_i|^2) - rho (sv: supportVectors() x dims()).
  void exportRbf(std::vector<double>* sv, std::vector<double>* coef, double* rho) const;
  double gamma() const;  ///< 1 / (2 l^2) in scaled units
  std::size_t dims() const;
  double cvAccuracy() const;
  /// Mean out-of-fold log-loss [nats] of the Platt probabilities at the chosen grid point
  /// (the tie-break among grid points of equal CV accuracy); NaN if the model file lacks it.
  double cvLogLoss() const;
  double log2L() const;
  double log2C() const;
  double plattA() const;
  double plattB() const;
  std::size_t trainingSamples() const;  ///< samples in the final model's training set
  std::size_t supportVectors() const;
  const FeatureScaling& scaling() const;
  /// Every grid point evaluated during train() (empty after load()).
  const std::vector<SvmGridPoint>& grid() const;
  /// Out-of-fold points whose label by sign(f) differs from the label by p >= 0.5.
  std::size_t plattSignDisagreements() const;

  /// Writes <prefix>.model (libsvm text) and <prefix>.meta (a KeyValueFile: format, version,
  /// dims, scaling, Platt A/B, grid result, training set size, CV accuracy, plus caller
  /// metadata such as sensor and mounting; values holding '#' or quotes are stored quoted).
  /// Both files are written atomically (writeFileAtomic). Caller keys must be [A-Za-z0-9_]+,
  /// not one of the model's own, with single-line values.
  bool save(const std::string& prefix, const std::map<std::string, std::string>& metadata,
            std::string* err) const;
  /// Validates everything (own libsvm parser: counts, indices, finiteness; meta through
  /// KeyValueFile; model/meta consistency); never crashes on malformed input. Errors name the
  /// file and, where one line is at fault, its number ("<prefix>.model: line 12: ...").
  /// metadata receives every meta key (own and caller's).
  static std::unique_ptr<SvmClassifier> load(
      const std::string& prefix, std::string* err,
      std::map<std::string, std::string>* metadata = nullptr);
  /// load() from in-memory texts (the fuzz target); errors name them "model" and "meta".
  static std::unique_ptr<SvmClassifier> loadFromStrings(
      const std::string& model_text, const std::string& meta_text, std::string* err,
      std::map<std::string, std::string>* metadata = nullptr);

  struct Impl;

 private:
  SvmClassifier();
  std::unique_ptr<Impl> impl_;
};

}  // namespace vegetation_nav
