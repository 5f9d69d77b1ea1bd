#pragma once
/// @file A remission model trained in memory, as the evaluate_* tools get one when no model
/// file is given: a (range, incidence, remission) training set -> RBF SVM with Platt scaling
/// -> coverage mask. selfSupervisedRemissionSet() collects the Pioneer 2AT's self-supervised
/// set (vibration classifier on the `vibration` tracks, VibrationLabeller labels on `training`
/// drives: no simulator truth in the labels), the paper's Sec. V chain, all in memory.
///
///   RemissionTrainingSet set;
///   SelfSupervisedRemissionConfig c;  c.vibration_seeds = {201, 202};  c.training_seeds = {101, 102};
///   if (!selfSupervisedRemissionSet(c, &set, &err)) ...
///   RemissionModel m;
///   if (!trainRemissionModel(set, RemissionModelTrainConfig(), &m, &err)) ...
///   classifier.setModel(m.svm, &err, &m.coverage);
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "vegetation_nav/core/learning/svm.hpp"
#include "vegetation_nav/core/remission/remission_classifier.hpp"
#include "vegetation_nav/core/sweep/sweep_assembler.hpp"

namespace vegetation_nav {

/// Training samples: X rows are (range [m], incidence [rad], remission), y 1 = vegetation.
struct RemissionTrainingSet {
  std::vector<std::vector<double>> X;
  std::vector<int> y;
  /// Share of the labels that agree with the simulator's truth (self-supervised sets; -1 when
  /// not known). Evaluation only.
  double label_agreement = -1.0;
  std::size_t vegetation() const;
  std::size_t street() const { return y.size() - vegetation(); }
};

/// Progress lines for stderr (may be empty).
using ModelLog = std::function<void(const std::string&)>;

struct SelfSupervisedRemissionConfig {
  std::vector<uint64_t> vibration_seeds;  ///< `vibration` scenario seeds: the IMU classifier
  std::vector<uint64_t> training_seeds;   ///< drives of training_scenario labelled by it
  std::string training_scenario = "training";
  /// The robot of the vibration tracks and the training drives (a PlatformConfig name; empty =
  /// the scenarios' Pioneer 2AT). The robot that navigates should learn on its own geometry:
  /// the model's coverage (range x incidence) follows the laser's mount.
  std::string platform;
  SweepAssemblerConfig assembler;         ///< the scan front end's settings on those drives
  std::string canopy_file;                ///< grass canopy of those worlds; empty = built-in
  double max_range = 5.0;                 ///< [m] farther samples are not kept
  int threads = 2;                        ///< vibration SVM grid search threads
  bool validate(std::string* why) const;
};

/// Appends the self-supervised samples of config.training_seeds to *out (label_agreement =
/// that of all drives). False + *err when a drive or the vibration classifier fails.
bool selfSupervisedRemissionSet(const SelfSupervisedRemissionConfig& config,
                                RemissionTrainingSet* out, std::string* err,
                                const ModelLog& log = ModelLog());

struct RemissionModelTrainConfig {
  SvmTrainConfig svm;  ///< grid, folds, subsampling, seed
  RemissionCoverageConfig coverage;
  /// Defaults of the tools: a coarse grid (log2 step 2), 3000 search and 20000 training
  /// samples at most, the asinh remission feature (kRemissionAsinhScale).
  RemissionModelTrainConfig() {
    svm.log2_step = 2;
    svm.max_search_samples = 3000;
    svm.max_train_samples = 20000;
    svm.feature_asinh_scale = remissionFeatureAsinhScale();
  }
};

struct RemissionModel {
  std::shared_ptr<const SvmClassifier> svm;
  RemissionCoverage coverage;
  std::size_t vegetation_samples = 0, street_samples = 0;
};

/// Trains the SVM on `set` and builds its coverage mask. False + *err on a set without both
/// classes or a failed training. `progress` gets the grid points (may be empty).
bool trainRemissionModel(const RemissionTrainingSet& set, const RemissionModelTrainConfig& config,
                         RemissionModel* out, std::string* err,
                         const SvmClassifier::Progress& progress = SvmClassifier::Progress());

}  // namespace vegetation_nav
