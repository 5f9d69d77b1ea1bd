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

#include "vegetation_nav/core/io/config_fields.hpp"
#include "vegetation_nav/core/learning/svm.hpp"
#include "vegetation_nav/core/sweep/sweep.hpp"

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
  /// Nodes per RBF length scale l (in the model's scaled feature units) each axis gets at
  /// least, whatever lut_*_nodes say, so that the table resolves the model (0 = only
  /// lut_*_nodes). A model that would need more than 16M nodes gets no table: every point is
  /// evaluated exactly (lutBytes() == 0).
  double lut_nodes_per_length_scale = 3.0;
  /// true: points where the model's training data had no samples (its coverage mask, if the
  /// model carries one) get the prior. false: the SVM is trusted everywhere in the box.
  bool use_coverage = true;
  /// Cells where trilinear interpolation of the table is not good enough get a finer
  /// sub-table, built at load: the per-axis error of a cell is estimated from second
  /// differences of its corners and from the exact value at its centre, and each axis is
  /// subdivided by the power of 2 (up to lut_refine_max_factor) that brings it within the
  /// tolerance (trilinear error ~ 1 / r^2). Cells that may hold the label boundary (P = 0.5
  /// within their estimated error plus lut_refine_band) must meet lut_refine_boundary_error,
  /// the others lut_refine_error. A boundary cell that would need more than the largest
  /// factor, or that finds the lut_refine_max_mb budget spent, is evaluated exactly (libsvm).
  /// The hot loop pays one bit test per point for all of this.
  bool lut_refine = true;
  double lut_refine_boundary_error = 0.005;  ///< [probability] near P = 0.5
  double lut_refine_error = 0.02;            ///< [probability] elsewhere
  double lut_refine_band = 0.01;             ///< [probability] extra margin of "near 0.5"
  int lut_refine_max_factor = 8;             ///< subdivision per axis (power of 2, 2..64)
  double lut_refine_max_mb = 16.0;           ///< [MB] memory budget of the sub-tables (<= 32)
  bool validate(std::string* why) const;
  void visit(ConfigVisitor& v);  ///< names, ranges and docs (remission_config.cpp)
};

/// [raw units] The remission feature enters the SVM as asinh(remission / s) (FeatureScaling;
/// the tools' default, --remission-asinh-scale 0 = raw). The remission law is multiplicative
/// in reflectance and the near-range response, so returns of the dark near range, ~300 raw
/// units apart (the LMS291 model: street ~90, vegetation ~380 at 1-1.5 m), and far ones,
/// thousands apart, get comparable widths in feature space; linear, the near range is a sliver
/// of the feature's span and the RBF cannot resolve it (precision 0.991 on the test world).
/// s = 200 was chosen on validation worlds 5-9, no test seed: s = 100 misses the precision goal
/// on world 5 (0.9980); 200 and 300 meet it on all five (worst 0.99902 / 0.99907), and 200 fits
/// the training worlds better (mean 5-fold CV log loss 0.00261 / 0.00271; docs/remission.md).
/// Models without the key (older ones) stay linear.
constexpr double kRemissionAsinhScale = 200.0;

/// SvmTrainConfig::feature_asinh_scale for (range, incidence, remission): only remission is
/// transformed; s = 0 keeps it linear.
inline std::vector<double> remissionFeatureAsinhScale(double s = kRemissionAsinhScale) {
  return {0.0, 0.0, s};
}

/// The (range, incidence, remission) box of the training data (also the LUT's extent).
struct RemissionFeatureBox {
  double min[3] = {0, 0, 0};
  double max[3] = {0, 0, 0};
  bool contains(double r, double i, double m) const {
    return r >= min[0] && r <= max[0] && i >= min[1] && i <= max[1] && m >= min[2] && m <= max[2];
  }
};

/// How train_remission / evaluate_remission build the coverage mask of a new model.
struct RemissionCoverageConfig {
  int bins[3] = {16, 12, 24};  ///< over the model's feature box (range, incidence, remission)
  int min_samples = 3;         ///< training samples a bin needs; 0 = no mask
  bool validate(std::string* why) const;
};

/// Where the training data lay: a coarse occupancy grid over the (range, incidence,
/// remission) feature box. The box alone is a poor picture of a training set (self-supervised
/// samples are the ground the wheels rolled over, seen from a narrow band of ranges and
/// angles), and an RBF SVM extrapolates arbitrarily away from its data. Points in bins with
/// fewer than min_samples training samples get no evidence (p = prior), like points outside
/// the box. Stored in the model's .meta (coverage_* keys, one bit per bin in hex).
struct RemissionCoverage {
  int bins[3] = {0, 0, 0};    ///< bins per axis (range, incidence, remission)
  double min[3] = {0, 0, 0};  ///< box the bins tile [m, rad, raw]
  double max[3] = {0, 0, 0};
  int min_samples = 0;            ///< the threshold the mask was built with (info)
  std::vector<uint8_t> occupied;  ///< bins[0] * bins[1] * bins[2], remission fastest
  /// Per axis: > 0 = the bins are even in asinh(x / s), as the model's features (binLike()).
  double asinh_scale[3] = {0, 0, 0};
  bool empty() const { return occupied.empty(); }
  /// Bins holding >= min_samples of the rows of X (3 features each) over [min, max].
  static RemissionCoverage fromSamples(const std::vector<std::vector<double>>& X,
                                       const double min[3], const double max[3], const int bins[3],
                                       int min_samples);
  /// The mask for a model trained on X: bins over its scaling box (empty if min_samples = 0).
  static RemissionCoverage forModel(const SvmClassifier& svm,
                                    const std::vector<std::vector<double>>& X,
                                    const RemissionCoverageConfig& config);
  /// False outside [min, max] and for NaN.
  bool contains(double r, double i, double m) const;
  double occupiedShare() const;
  bool insideBox(double r, double i, double m) const;
  std::size_t index(double r, double i, double m) const;  ///< bin of a point inside the box
  /// Bins even in the model's scaled feature units (its asinh axes): forModel() does this, and
  /// the classifier for a loaded mask (the model, not the .meta, says how its axes scale).
  void binLike(const FeatureScaling& scaling);
  void toMetadata(std::map<std::string, std::string>* md) const;
  /// No coverage_* keys: *out = empty (no mask), true. Malformed keys: false + *err.
  static bool fromMetadata(const std::map<std::string, std::string>& md, RemissionCoverage* out,
                           std::string* err);

 private:
  int bin(int axis, double v) const;
  void fill(const std::vector<std::vector<double>>& X, const double min[3], const double max[3],
            const int bins[3], int min_samples);
};

/// Counters over every classify() call (feeds the nodelet's diagnostics).
struct RemissionStats {
  uint64_t sweeps = 0;
  uint64_t points = 0;        ///< all grid points seen
  uint64_t invalid = 0;       ///< NaN xyz or non-finite range/incidence/remission -> prior
  uint64_t beyond_range = 0;  ///< range > max_range -> prior
  uint64_t outside_box = 0;   ///< outside the trained feature box -> prior
  uint64_t uncovered = 0;     ///< inside the box, but where there was no training data -> prior
  uint64_t classified = 0;    ///< got a model probability
  uint64_t vegetation = 0;    ///< classified with p >= 0.5
  RemissionStats& operator+=(const RemissionStats& o) {
    sweeps += o.sweeps;
    points += o.points;
    invalid += o.invalid;
    beyond_range += o.beyond_range;
    outside_box += o.outside_box;
    uncovered += o.uncovered;
    classified += o.classified;
    vegetation += o.vegetation;
    return *this;
  }
};

/// Why a point got the probability it got.
enum class RemissionOutcome : uint8_t { Classified, Invalid, BeyondRange, OutsideBox, Uncovered };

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
  /// coverage (may be null or empty: no mask) gates points as load() does with the meta's.
  bool setModel(std::shared_ptr<const SvmClassifier> svm, std::string* err,
                const RemissionCoverage* coverage = nullptr);
  bool loaded() const { return svm_ != nullptr; }

  /// P(vegetation | range, incidence, remission) by table or libsvm (config.use_lut).
  double probability(double range, double incidence, double remission,
                     RemissionOutcome* outcome = nullptr) const;
  double probabilityExact(double range, double incidence, double remission,
                          RemissionOutcome* outcome = nullptr) const;
  double probabilityLut(double range, double incidence, double remission,
                        RemissionOutcome* outcome = nullptr) const;

  /// Batch form of probabilityLut for n points given as interleaved (range, incidence,
  /// remission) float triples: p[k] = P, or the prior for points outside the box (beyond
  /// max_range, non-finite). The hot loop the classifier runs per point.
  void probabilityLut(const float* rim, std::size_t n, float* p) const;

  /// One probability per sweep point (p->size() == sweep.points.size()); counts into *stats.
  void classify(const Sweep& sweep, std::vector<float>* p, RemissionStats* stats) const;

  const RemissionClassifierConfig& config() const { return config_; }
  const RemissionFeatureBox& box() const { return box_; }
  const RemissionCoverage& coverage() const { return coverage_; }
  const SvmClassifier* svm() const { return svm_.get(); }
  const std::map<std::string, std::string>& metadata() const { return metadata_; }
  /// Bytes of the main table (the refined cells' sub-tables: lutRefineBytes()).
  std::size_t lutBytes() const { return lut_.size() * sizeof(float); }
  double lutBuildSeconds() const { return lut_build_s_; }
  /// Cells of the table with a finer sub-table, and cells evaluated exactly (see lut_refine).
  std::size_t lutRefinedCells() const { return lut_refined_cells_; }
  std::size_t lutExactCells() const { return lut_exact_cells_; }
  std::size_t lutCells() const;  ///< all cells of the main table
  int lutNodes(int axis) const { return lut_.empty() ? 0 : lut_n_[axis]; }  ///< per axis
  /// How the table answers at a point: 0 interpolation, 1 a refined cell's sub-table, 2 exact
  /// evaluation; -1 if the point is outside the table (or there is none).
  int lutCellKind(float range, float incidence, float remission) const;
  /// Sub-tables plus their cell index [bytes].
  std::size_t lutRefineBytes() const {
    return lut_sub_.size() * sizeof(float) + lut_sub_code_.size() * sizeof(uint32_t);
  }

  /// The metadata keys train_remission writes (features, model_type) besides sensor/mounting,
  /// plus the coverage mask if given.
  static std::map<std::string, std::string> modelMetadata(
      const std::string& sensor, const std::string& mounting, double max_range,
      const RemissionCoverage* coverage = nullptr);

 private:
  RemissionOutcome gate(double r, double i, double m) const;
  float lutInside(float range, float incidence, float remission) const;
  float lutFine(std::size_t node, float w0, float w1, float w2, float range, float incidence,
                float remission) const;
  bool insideBoxF(float r, float i, float m) const;
  bool install(std::shared_ptr<const SvmClassifier> svm,
               const std::map<std::string, std::string>& md, const RemissionCoverage& coverage,
               std::string* err);

  RemissionClassifierConfig config_;
  std::shared_ptr<const SvmClassifier> svm_;
  std::map<std::string, std::string> metadata_;
  RemissionFeatureBox box_;  ///< trained box, range clipped to max_range
  RemissionCoverage coverage_;
  float lut_inv_step_f_[3] = {0, 0, 0};
  float lut_off_f_[3] = {0, 0, 0};  ///< lo / step, so u = v / step - lo / step
  float box_min_f_[3] = {0, 0, 0}, box_max_f_[3] = {-1, -1, -1};  ///< box_ for float inputs
  int lut_n_[3] = {0, 0, 0};
  std::size_t lut_stride_[2] = {0, 0};  ///< elements per range plane, per incidence row
  std::vector<float> lut_;  ///< [ir][ii][im], remission fastest; bit 0 set = refined cell
  /// Per node, for the cell it is the first corner of, if refined: where its sub-table is and
  /// how it is divided (remission_lut::CellCode).
  std::vector<uint32_t> lut_sub_code_;
  std::vector<float> lut_sub_;  ///< sub-tables of the refined cells
  std::size_t lut_refined_cells_ = 0, lut_exact_cells_ = 0;
  double lut_build_s_ = 0.0;
};

}  // namespace vegetation_nav
