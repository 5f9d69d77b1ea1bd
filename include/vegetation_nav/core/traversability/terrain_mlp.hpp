#pragma once
/// @file The Hata-Wolf terrain classifier: a multi-layer perceptron (2 inputs, one hidden layer,
/// 3 outputs, logistic units) in Eigen, trained by online backpropagation with momentum on a
/// training set while the MSE of a separate validation set is recorded per epoch (the paper's
/// Fig. 6). Inputs: a cell's absolute height (method 1) and its largest height difference to
/// the adjacent cells (method 2), in metres. Outputs: one unit per class, targets 0/1.
///
/// Decision ("unknown" rule): the 402040 rule of SNNS / JavaNNS `analyze`, the tool the paper
/// used (JavaNNS): a pattern is assigned class k only if output k >= high (0.6) and every other
/// output <= low (0.4); in every other case it is unknown. A classified pattern is right when k
/// is its label, wrong otherwise: the paper's Table 1 right / wrong / unknown.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace vegetation_nav {

/// The three terrain classes of Hata & Wolf, plus Unknown (no confident output).
enum class TerrainClass : uint8_t {
  Navigable = 0,           ///< e.g. ground, pathways, asphalt, tiles
  PartiallyNavigable = 1,  ///< grass
  NonNavigable = 2,        ///< walls, curbs, boxes, ditches
  Unknown = 3,
};
constexpr int kTerrainClasses = 3;
/// "navigable", "partially_navigable", "non_navigable", "unknown".
const char* terrainClassName(TerrainClass c);

/// The 402040 rule (SNNS analyze): class k iff out_k >= high and out_j <= low for all j != k.
struct MlpDecisionRule {
  double high = 0.6;
  double low = 0.4;
  bool validate(std::string* why) const;
};

struct TerrainMlpConfig {
  int hidden = 4;              ///< hidden units (paper: 4, 8, 16, 32)
  int epochs = 3000;           ///< passes over the training set (paper: 8000 cycles)
  double learning_rate = 0.2;  ///< online backpropagation step (JavaNNS default eta = 0.2)
  double momentum = 0.5;       ///< of the previous weight change
  double init_weight = 0.5;    ///< initial weights uniform in [-init_weight, init_weight]
  /// [m] inputs are clipped to this before scaling: above it everything is an obstacle, and a
  /// wall's 1.5 m would otherwise dominate the input scale of 2-10 cm differences.
  double input_clip_m = 0.5;
  /// [m] > 0: each clipped input h enters as asinh(h / s) before standardization (linear below
  /// s, logarithmic above). Heights that matter span two decades: the path at 2-7 mm, low
  /// grass at 1-4 cm, curbs at 12 cm, walls clipped at 50 cm. Linear and standardized, the
  /// path-grass gap is 0.15 of the inputs' spread, so the units' transitions there stay soft
  /// and the 402040 rule leaves cells between them unknown. 0 = linear (model version 1).
  double input_asinh_scale_m = 0.005;
  uint64_t seed = 1;  ///< initial weights and pattern order (same seed -> same network)
  MlpDecisionRule rule;
  bool validate(std::string* why) const;
};

/// One labelled cell: the two inputs [m] and its class (not Unknown).
struct TerrainPattern {
  float abs_height = 0.f;
  float rel_height = 0.f;
  TerrainClass label = TerrainClass::Navigable;
};

/// Per-epoch mean squared error (mean over patterns and the 3 outputs) after the epoch.
struct MlpLearningCurve {
  std::vector<double> train_mse, validation_mse;
};

/// Table 1 counts over a pattern set, and the per-class confusion (rows: truth, columns:
/// decision incl. unknown).
struct MlpAnalysis {
  uint64_t right = 0, wrong = 0, unknown = 0;
  uint64_t confusion[kTerrainClasses][kTerrainClasses + 1] = {};
  uint64_t total() const { return right + wrong + unknown; }
  double rightShare() const { return total() ? double(right) / double(total()) : 0.0; }
  double wrongShare() const { return total() ? double(wrong) / double(total()) : 0.0; }
  double unknownShare() const { return total() ? double(unknown) / double(total()) : 0.0; }
  void add(TerrainClass truth, TerrainClass decision);
};

class TerrainMlp {
 public:
  static constexpr int kInputs = 2;
  static constexpr int kOutputs = kTerrainClasses;
  /// Called after each epoch (1-based) with the two MSEs.
  using Progress = std::function<void(int epoch, double train_mse, double validation_mse)>;

  TerrainMlp() = default;

  /// Trains a new network on `training` (validation may be empty: its curve is then empty).
  /// Input scaling (mean / standard deviation of the clipped training inputs) is fitted here
  /// and stored with the model. False + *err on a bad config, an empty training set,
  /// non-finite inputs or Unknown labels.
  static bool train(const std::vector<TerrainPattern>& training,
                    const std::vector<TerrainPattern>& validation, const TerrainMlpConfig& config,
                    TerrainMlp* out, MlpLearningCurve* curve, const Progress& progress,
                    std::string* err);

  bool trained() const { return hidden_ > 0; }
  /// [m] the input transform's scale (TerrainMlpConfig::input_asinh_scale_m); 0 = linear.
  double inputAsinhScale() const { return asinh_scale_; }
  int hidden() const { return hidden_; }
  const MlpDecisionRule& rule() const { return rule_; }
  void setRule(const MlpDecisionRule& r) { rule_ = r; }

  /// The three output activations in [0, 1] (NaN for non-finite inputs).
  void outputs(double abs_height, double rel_height, double out[kOutputs]) const;
  /// The rule's decision: a class, or Unknown (also for non-finite inputs).
  TerrainClass classify(double abs_height, double rel_height) const;
  /// The rule applied to given outputs.
  static TerrainClass decide(const double out[kOutputs], const MlpDecisionRule& rule);
  /// Mean squared error over a pattern set (mean over patterns and outputs).
  double mse(const std::vector<TerrainPattern>& set) const;
  MlpAnalysis analyze(const std::vector<TerrainPattern>& set) const;

  /// Writes one flat `key: value` file atomically (weights at full precision, scaling, rule,
  /// plus caller metadata such as phi_m, resolution_m, training set size).
  bool save(const std::string& path, const std::map<std::string, std::string>& metadata,
            std::string* err) const;
  /// Reads and validates a file written by save(): format and version, sizes of every weight
  /// list against `hidden`, finite values, positive scales, a sane rule, the key count (a
  /// truncated file is refused). On failure *this is unchanged and *err says why.
  bool load(const std::string& path, std::string* err);
  bool loadFromString(const std::string& text, std::string* err);
  /// Every key of the loaded file (own and caller's).
  const std::map<std::string, std::string>& metadata() const { return metadata_; }

 private:
  void scaleInputs(double abs_height, double rel_height, Eigen::Vector2d* x) const;
  static double transformInput(double h, double clip, double asinh_scale);

  int hidden_ = 0;
  Eigen::MatrixXd w1_;  ///< hidden x 2
  Eigen::VectorXd b1_;  ///< hidden
  Eigen::MatrixXd w2_;  ///< 3 x hidden
  Eigen::VectorXd b2_;  ///< 3
  Eigen::Vector2d clip_ = Eigen::Vector2d::Constant(0.5);
  double asinh_scale_ = 0.0;  ///< [m] 0 = linear inputs
  Eigen::Vector2d offset_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d scale_ = Eigen::Vector2d::Ones();
  MlpDecisionRule rule_;
  std::map<std::string, std::string> metadata_;
};

}  // namespace vegetation_nav
