#pragma once
/// @file Vegetation from laser remission (Wurm et al. 2009): an RBF C-SVM on
/// (range [m], incidence [rad], raw remission) with Platt probabilities, evaluated either
/// exactly (libsvm) or through a lookup table over the trained feature box with trilinear
/// interpolation (built once at load). Points beyond max_range or outside the feature box get
/// no evidence: p = prior.
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "vegetation_nav/core/svm.hpp"
#include "vegetation_nav/core/sweep.hpp"

namespace vegetation_nav {

struct RemissionClassifierConfig {
  double max_range = 5.0;  ///< [m] classify only closer points (paper: 5.0 m)
  double prior = 0.5;      ///< p for points that get no evidence (0.5 = no log-odds change)
  bool use_lut = true;     ///< false = exact libsvm evaluation per point (slow)
  /// Lookup-table nodes per axis (range, incidence, remission) across the feature box.
  int lut_range_nodes = 64;
  int lut_incidence_nodes = 32;
  int lut_remission_nodes = 256;
  /// false (default): the table holds P itself (trilinear interpolation of the Platt
  /// probability, no exp per point). true: it holds the calibrated logit -(A f + B) and
  /// P = sigmoid(interpolated logit): smaller error where P saturates, about half the speed.
  bool lut_interpolate_logit = false;
  int lut_threads = 2;  ///< threads used to build the table at load
  bool validate(std::string* why) const;
};

/// The (range, incidence, remission) box of the training data (also the LUT's extent).
struct RemissionFeatureBox {
  double min[3] = {0, 0, 0};
  double max[3] = {0, 0, 0};
  bool contains(double r, double i, double m) const {
    return r >= min[0] && r <= max[0] && i >= min[1] && i <= max[1] && m >= min[2] && m <= max[2];
  }
};

/// Counters over every classify() call (feeds the nodelet's diagnostics).
struct RemissionStats {
  uint64_t sweeps = 0;
  uint64_t points = 0;        ///< all grid points seen
  uint64_t invalid = 0;       ///< NaN xyz or non-finite range/incidence/remission -> prior
  uint64_t beyond_range = 0;  ///< range > max_range -> prior
  uint64_t outside_box = 0;   ///< outside the trained feature box -> prior
  uint64_t classified = 0;    ///< got a model probability
  uint64_t vegetation = 0;    ///< classified with p >= 0.5
};

/// Why a point got the probability it got.
enum class RemissionOutcome : uint8_t { Classified, Invalid, BeyondRange, OutsideBox };

class RemissionClassifier {
 public:
  /// @throws std::invalid_argument if !config.validate().
  explicit RemissionClassifier(const RemissionClassifierConfig& config);
  ~RemissionClassifier();

  /// Loads <prefix>.model/.meta (must be a 3-feature model whose meta says
  /// `features: range,incidence,remission`) and builds the table. False + *err otherwise;
  /// a failed load keeps the previous model (if any).
  bool load(const std::string& prefix, std::string* err);
  /// Uses an in-memory model (e.g. just trained); the feature box is its scaling box.
  bool setModel(std::shared_ptr<const SvmClassifier> svm, std::string* err);
  bool loaded() const { return svm_ != nullptr; }

  /// P(vegetation | range, incidence, remission) by table or libsvm (config.use_lut).
  double probability(double range, double incidence, double remission,
                     RemissionOutcome* outcome = nullptr) const;
  double probabilityExact(double range, double incidence, double remission,
                          RemissionOutcome* outcome = nullptr) const;
  double probabilityLut(double range, double incidence, double remission,
                        RemissionOutcome* outcome = nullptr) const;

  /// One probability per sweep point (p->size() == sweep.points.size()); counts into *stats.
  void classify(const Sweep& sweep, std::vector<float>* p, RemissionStats* stats) const;

  const RemissionClassifierConfig& config() const { return config_; }
  const RemissionFeatureBox& box() const { return box_; }
  const SvmClassifier* svm() const { return svm_.get(); }
  const std::map<std::string, std::string>& metadata() const { return metadata_; }
  std::size_t lutBytes() const { return lut_.size() * sizeof(float); }
  double lutBuildSeconds() const { return lut_build_s_; }

  /// The metadata keys train_remission writes (features, model_type) besides sensor/mounting.
  static std::map<std::string, std::string> modelMetadata(const std::string& sensor,
                                                          const std::string& mounting,
                                                          double max_range);

 private:
  RemissionOutcome gate(double r, double i, double m) const;
  bool install(std::shared_ptr<const SvmClassifier> svm,
               const std::map<std::string, std::string>& md, std::string* err);

  RemissionClassifierConfig config_;
  std::shared_ptr<const SvmClassifier> svm_;
  std::map<std::string, std::string> metadata_;
  RemissionFeatureBox box_;  ///< trained box, range clipped to max_range
  double lut_lo_[3] = {0, 0, 0};
  double lut_inv_step_[3] = {0, 0, 0};
  float lut_lo_f_[3] = {0, 0, 0};
  float lut_inv_step_f_[3] = {0, 0, 0};
  int lut_n_[3] = {0, 0, 0};
  std::vector<float> lut_;  ///< [ir][ii][im], remission fastest
  double lut_build_s_ = 0.0;
};

}  // namespace vegetation_nav
