#include "vegetation_nav/core/traversability/terrain_mlp.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>

#include "vegetation_nav/core/io/atomic_file.hpp"
#include "vegetation_nav/core/io/key_value_file.hpp"

namespace vegetation_nav {

namespace {

constexpr const char* kFormat = "vegetation_nav_terrain_mlp";
// Version 2 adds input_asinh_scale_m; a linear model is still written as version 1, so older
// readers keep reading what they can read and refuse what they would misread.
constexpr long kVersionLinear = 1;
constexpr long kVersionAsinh = 2;
constexpr long kMaxHidden = 1024;

void setErr(std::string* err, const std::string& m) {
  if (err) *err = m;
}

/// splitmix64: the same sequence on every platform and standard library (std::uniform_*
/// distributions are implementation-defined), so a seed gives the same network everywhere.
struct Rng {
  uint64_t s;
  explicit Rng(uint64_t seed) : s(seed * 0x9E3779B97F4A7C15ull + 0x632BE59BD9B4E019ull) {}
  uint64_t next() {
    uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }
  std::size_t below(std::size_t n) { return static_cast<std::size_t>(next() % n); }
};

inline double logistic(double a) { return 1.0 / (1.0 + std::exp(-a)); }

std::string fmt(double v) {
  char b[40];
  std::snprintf(b, sizeof(b), "%.17g", v);
  return b;
}

std::string list(const double* v, std::size_t n) {
  std::string s = "[";
  for (std::size_t i = 0; i < n; ++i) s += (i ? ", " : "") + fmt(v[i]);
  return s + "]";
}

bool validPattern(const TerrainPattern& p) {
  return std::isfinite(p.abs_height) && std::isfinite(p.rel_height) &&
         static_cast<int>(p.label) < kTerrainClasses;
}

}  // namespace

const char* terrainClassName(TerrainClass c) {
  switch (c) {
    case TerrainClass::Navigable: return "navigable";
    case TerrainClass::PartiallyNavigable: return "partially_navigable";
    case TerrainClass::NonNavigable: return "non_navigable";
    case TerrainClass::Unknown: break;
  }
  return "unknown";
}

bool MlpDecisionRule::validate(std::string* why) const {
  if (!(low >= 0.0 && low < high && high <= 1.0)) {
    setErr(why, "decision rule needs 0 <= low < high <= 1");
    return false;
  }
  return true;
}

bool TerrainMlpConfig::validate(std::string* why) const {
  if (hidden < 1 || hidden > kMaxHidden) {
    setErr(why, "hidden must be in [1, " + std::to_string(kMaxHidden) + "]");
    return false;
  }
  if (epochs < 1 || epochs > 10000000) {
    setErr(why, "epochs must be in [1, 1e7]");
    return false;
  }
  if (!(learning_rate > 0.0 && learning_rate <= 10.0)) {
    setErr(why, "learning_rate must be in (0, 10]");
    return false;
  }
  if (!(momentum >= 0.0 && momentum < 1.0)) {
    setErr(why, "momentum must be in [0, 1)");
    return false;
  }
  if (!(init_weight > 0.0 && init_weight <= 10.0)) {
    setErr(why, "init_weight must be in (0, 10]");
    return false;
  }
  if (!(input_clip_m > 0.0 && std::isfinite(input_clip_m))) {
    setErr(why, "input_clip_m must be > 0");
    return false;
  }
  if (!(input_asinh_scale_m >= 0.0 && input_asinh_scale_m <= input_clip_m)) {
    setErr(why, "input_asinh_scale_m must be in [0, input_clip_m] (0 = linear)");
    return false;
  }
  return rule.validate(why);
}

void MlpAnalysis::add(TerrainClass truth, TerrainClass decision) {
  const int t = static_cast<int>(truth);
  if (t >= kTerrainClasses) return;
  const int d = std::min(static_cast<int>(decision), kTerrainClasses);
  ++confusion[t][d];
  if (decision == TerrainClass::Unknown)
    ++unknown;
  else if (decision == truth)
    ++right;
  else
    ++wrong;
}

double TerrainMlp::transformInput(double h, double clip, double asinh_scale) {
  h = std::min(h, clip);
  return asinh_scale > 0.0 ? std::asinh(h / asinh_scale) : h;
}

void TerrainMlp::scaleInputs(double abs_height, double rel_height, Eigen::Vector2d* x) const {
  (*x)(0) = (transformInput(abs_height, clip_(0), asinh_scale_) - offset_(0)) / scale_(0);
  (*x)(1) = (transformInput(rel_height, clip_(1), asinh_scale_) - offset_(1)) / scale_(1);
}

void TerrainMlp::outputs(double abs_height, double rel_height, double out[kOutputs]) const {
  if (!trained() || !std::isfinite(abs_height) || !std::isfinite(rel_height)) {
    for (int k = 0; k < kOutputs; ++k) out[k] = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  Eigen::Vector2d x;
  scaleInputs(abs_height, rel_height, &x);
  const Eigen::VectorXd h = (w1_ * x + b1_).unaryExpr([](double a) { return logistic(a); });
  const Eigen::VectorXd y = w2_ * h + b2_;
  for (int k = 0; k < kOutputs; ++k) out[k] = logistic(y(k));
}

TerrainClass TerrainMlp::decide(const double out[kOutputs], const MlpDecisionRule& rule) {
  int high = -1;
  for (int k = 0; k < kOutputs; ++k) {
    if (!(out[k] == out[k])) return TerrainClass::Unknown;
    if (out[k] >= rule.high) {
      if (high >= 0) return TerrainClass::Unknown;  // two confident units
      high = k;
    } else if (out[k] > rule.low) {
      return TerrainClass::Unknown;  // a unit in the undecided middle band
    }
  }
  return high < 0 ? TerrainClass::Unknown : static_cast<TerrainClass>(high);
}

TerrainClass TerrainMlp::classify(double abs_height, double rel_height) const {
  double out[kOutputs];
  outputs(abs_height, rel_height, out);
  return decide(out, rule_);
}

double TerrainMlp::mse(const std::vector<TerrainPattern>& set) const {
  if (set.empty()) return 0.0;
  double s = 0.0;
  std::size_t n = 0;
  for (const TerrainPattern& p : set) {
    if (!validPattern(p)) continue;
    double out[kOutputs];
    outputs(p.abs_height, p.rel_height, out);
    for (int k = 0; k < kOutputs; ++k) {
      const double t = static_cast<int>(p.label) == k ? 1.0 : 0.0;
      s += (out[k] - t) * (out[k] - t);
    }
    ++n;
  }
  return n ? s / (static_cast<double>(n) * kOutputs) : 0.0;
}

MlpAnalysis TerrainMlp::analyze(const std::vector<TerrainPattern>& set) const {
  MlpAnalysis a;
  for (const TerrainPattern& p : set)
    if (validPattern(p)) a.add(p.label, classify(p.abs_height, p.rel_height));
  return a;
}

bool TerrainMlp::train(const std::vector<TerrainPattern>& training,
                       const std::vector<TerrainPattern>& validation,
                       const TerrainMlpConfig& config, TerrainMlp* out, MlpLearningCurve* curve,
                       const Progress& progress, std::string* err) {
  std::string why;
  if (!config.validate(&why)) {
    setErr(err, "MLP config: " + why);
    return false;
  }
  if (training.empty()) {
    setErr(err, "MLP training: no training patterns");
    return false;
  }
  for (const auto* set : {&training, &validation})
    for (const TerrainPattern& p : *set)
      if (!validPattern(p)) {
        setErr(err, "MLP training: a pattern has non-finite inputs or no class");
        return false;
      }
  TerrainMlp m;
  m.hidden_ = config.hidden;
  m.rule_ = config.rule;
  m.clip_ = Eigen::Vector2d::Constant(config.input_clip_m);
  m.asinh_scale_ = config.input_asinh_scale_m;
  // Standardize the clipped (and transformed) inputs on the training set.
  Eigen::Vector2d sum = Eigen::Vector2d::Zero(), sq = Eigen::Vector2d::Zero();
  for (const TerrainPattern& p : training) {
    const Eigen::Vector2d v(transformInput(p.abs_height, m.clip_(0), m.asinh_scale_),
                            transformInput(p.rel_height, m.clip_(1), m.asinh_scale_));
    sum += v;
    sq += v.cwiseProduct(v);
  }
  const double n = static_cast<double>(training.size());
  m.offset_ = sum / n;
  for (int i = 0; i < 2; ++i) {
    const double var = std::max(0.0, sq(i) / n - m.offset_(i) * m.offset_(i));
    m.scale_(i) = var > 1e-12 ? std::sqrt(var) : 1.0;
  }
  Rng rng(config.seed);
  const int H = config.hidden;
  auto init = [&](Eigen::MatrixXd* w, int rows, int cols) {
    w->resize(rows, cols);
    for (int c = 0; c < cols; ++c)
      for (int r = 0; r < rows; ++r) (*w)(r, c) = config.init_weight * (2.0 * rng.uniform() - 1.0);
  };
  init(&m.w1_, H, 2);
  Eigen::MatrixXd b;
  init(&b, H, 1);
  m.b1_ = b.col(0);
  init(&m.w2_, kOutputs, H);
  init(&b, kOutputs, 1);
  m.b2_ = b.col(0);

  // Pre-scaled inputs and one-hot targets.
  std::vector<Eigen::Vector2d> xs(training.size());
  std::vector<int> ys(training.size());
  for (std::size_t i = 0; i < training.size(); ++i) {
    m.scaleInputs(training[i].abs_height, training[i].rel_height, &xs[i]);
    ys[i] = static_cast<int>(training[i].label);
  }
  Eigen::MatrixXd dw1 = Eigen::MatrixXd::Zero(H, 2), dw2 = Eigen::MatrixXd::Zero(kOutputs, H);
  Eigen::VectorXd db1 = Eigen::VectorXd::Zero(H), db2 = Eigen::VectorXd::Zero(kOutputs);
  Eigen::VectorXd h(H), dh(H), y(kOutputs), dy(kOutputs);
  std::vector<std::size_t> order(training.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  MlpLearningCurve local;
  MlpLearningCurve* c = curve ? curve : &local;
  c->train_mse.clear();
  c->validation_mse.clear();
  const double eta = config.learning_rate, mu = config.momentum;
  for (int epoch = 1; epoch <= config.epochs; ++epoch) {
    for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);
    for (std::size_t idx : order) {
      const Eigen::Vector2d& x = xs[idx];
      h.noalias() = m.w1_ * x;
      h += m.b1_;
      for (int j = 0; j < H; ++j) h(j) = logistic(h(j));
      y.noalias() = m.w2_ * h;
      y += m.b2_;
      for (int k = 0; k < kOutputs; ++k) {
        y(k) = logistic(y(k));
        const double t = ys[idx] == k ? 1.0 : 0.0;
        dy(k) = (y(k) - t) * y(k) * (1.0 - y(k));  // dE/dnet of E = 1/2 sum (y - t)^2
      }
      dh.noalias() = m.w2_.transpose() * dy;
      for (int j = 0; j < H; ++j) dh(j) *= h(j) * (1.0 - h(j));
      dw2 = mu * dw2 - eta * dy * h.transpose();
      db2 = mu * db2 - eta * dy;
      dw1 = mu * dw1 - eta * dh * x.transpose();
      db1 = mu * db1 - eta * dh;
      m.w2_ += dw2;
      m.b2_ += db2;
      m.w1_ += dw1;
      m.b1_ += db1;
    }
    const double tm = m.mse(training);
    const double vm = validation.empty() ? std::numeric_limits<double>::quiet_NaN()
                                         : m.mse(validation);
    if (!std::isfinite(tm)) {
      setErr(err, "MLP training diverged at epoch " + std::to_string(epoch) +
                      " (lower learning_rate)");
      return false;
    }
    c->train_mse.push_back(tm);
    if (!validation.empty()) c->validation_mse.push_back(vm);
    if (progress) progress(epoch, tm, vm);
  }
  *out = std::move(m);
  return true;
}

bool TerrainMlp::save(const std::string& path, const std::map<std::string, std::string>& metadata,
                      std::string* err) const {
  if (!trained()) {
    setErr(err, "MLP save: no trained network");
    return false;
  }
  static const std::set<std::string> reserved = {
      "format",      "version",      "inputs",
      "outputs",     "hidden",       "input_names",
      "classes",     "input_clip_m", "input_offset",
      "input_scale", "w_hidden",     "b_hidden",
      "w_output",    "b_output",     "rule_high",
      "rule_low",    "key_count",    "input_asinh_scale_m"};
  KeyValueFile f;
  for (const auto& kv : metadata) {
    if (reserved.count(kv.first)) {
      setErr(err, "MLP save: metadata key '" + kv.first + "' is reserved");
      return false;
    }
    if (kv.first.empty() ||
        kv.first.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_") !=
            std::string::npos ||
        kv.second.find_first_of("\n\r#") != std::string::npos) {
      setErr(err, "MLP save: metadata '" + kv.first + "' must be [A-Za-z0-9_]+: one line, no '#'");
      return false;
    }
    f.set(kv.first, kv.second);
  }
  f.set("format", kFormat);
  f.set("version", std::to_string(asinh_scale_ > 0.0 ? kVersionAsinh : kVersionLinear));
  f.set("inputs", std::to_string(kInputs));
  f.set("outputs", std::to_string(kOutputs));
  f.set("hidden", std::to_string(hidden_));
  f.set("input_names", "abs_height_m,rel_height_m");
  f.set("classes", "navigable,partially_navigable,non_navigable");
  f.set("input_clip_m", list(clip_.data(), 2));
  f.set("input_offset", list(offset_.data(), 2));
  f.set("input_scale", list(scale_.data(), 2));
  if (asinh_scale_ > 0.0) f.set("input_asinh_scale_m", fmt(asinh_scale_));
  // Row-major: unit j's weights together.
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> w1 = w1_, w2 = w2_;
  f.set("w_hidden", list(w1.data(), static_cast<std::size_t>(w1.size())));
  f.set("b_hidden", list(b1_.data(), static_cast<std::size_t>(b1_.size())));
  f.set("w_output", list(w2.data(), static_cast<std::size_t>(w2.size())));
  f.set("b_output", list(b2_.data(), static_cast<std::size_t>(b2_.size())));
  f.set("rule_high", fmt(rule_.high));
  f.set("rule_low", fmt(rule_.low));
  f.set("key_count", std::to_string(f.values().size() + (f.has("key_count") ? 0 : 1)));
  if (!f.save(path, err)) {
    if (err) *err = "MLP save: " + *err;
    return false;
  }
  return true;
}

bool TerrainMlp::load(const std::string& path, std::string* err) {
  std::string text, why;
  if (!readFile(path, &text, &why)) {
    setErr(err, "MLP model '" + path + "': " + why);
    return false;
  }
  if (!loadFromString(text, &why)) {
    setErr(err, "MLP model '" + path + "': " + why);
    return false;
  }
  return true;
}

bool TerrainMlp::loadFromString(const std::string& text, std::string* err) {
  auto fail = [&](const std::string& m) {
    setErr(err, m);
    return false;
  };
  // The writer ends every line with '\n': without it the last value may be cut short.
  if (text.empty() || text.back() != '\n')
    return fail("file empty or not ending in a newline (truncated?)");
  KeyValueFile f;
  std::string why;
  if (!f.parse(text, &why)) return fail(why);
  std::string s;
  if (!f.getString("format", &s, &why)) return fail("not a terrain MLP file: " + why);
  if (s != kFormat) return fail("format is '" + s + "', expected " + kFormat);
  long v = 0;
  if (!f.getInt("version", &v, &why)) return fail(why);
  if (v != kVersionLinear && v != kVersionAsinh)
    return fail("version " + std::to_string(v) + " not supported (expected " +
                std::to_string(kVersionLinear) + " or " + std::to_string(kVersionAsinh) + ")");
  double asinh_scale = 0.0;
  if (v == kVersionAsinh) {
    if (!f.getDouble("input_asinh_scale_m", &asinh_scale, &why)) return fail(why);
    if (!(asinh_scale > 0.0 && std::isfinite(asinh_scale)))
      return fail("input_asinh_scale_m must be positive and finite in a version-2 model");
  } else if (f.has("input_asinh_scale_m")) {
    return fail("input_asinh_scale_m in a version-1 (linear) model");
  }
  long kc = 0;
  if (!f.getInt("key_count", &kc, &why)) return fail(why);
  if (kc != static_cast<long>(f.values().size()))
    return fail("key_count " + std::to_string(kc) + " but " + std::to_string(f.values().size()) +
                " keys (truncated or edited file)");
  long inputs = 0, outputs = 0, hidden = 0;
  if (!f.getInt("inputs", &inputs, &why) || !f.getInt("outputs", &outputs, &why) ||
      !f.getInt("hidden", &hidden, &why))
    return fail(why);
  if (inputs != kInputs) return fail("inputs must be 2, file says " + std::to_string(inputs));
  if (outputs != kOutputs) return fail("outputs must be 3, file says " + std::to_string(outputs));
  if (hidden < 1 || hidden > kMaxHidden)
    return fail("hidden must be in [1, " + std::to_string(kMaxHidden) + "], file says " +
                std::to_string(hidden));
  if (!f.getString("input_names", &s, &why) || s != "abs_height_m,rel_height_m")
    return fail("input_names must be 'abs_height_m,rel_height_m'");
  if (!f.getString("classes", &s, &why) || s != "navigable,partially_navigable,non_navigable")
    return fail("classes must be 'navigable,partially_navigable,non_navigable'");
  auto vec = [&](const char* key, std::size_t n, std::vector<double>* out) {
    if (!f.getDoubleList(key, out, &why)) return fail(why);
    if (out->size() != n)
      return fail(std::string("'") + key + "' has " + std::to_string(out->size()) +
                  " values, expected " + std::to_string(n) + " for hidden = " +
                  std::to_string(hidden));
    return true;
  };
  const std::size_t H = static_cast<std::size_t>(hidden);
  std::vector<double> clip, off, scale, w1, b1, w2, b2;
  if (!vec("input_clip_m", 2, &clip) || !vec("input_offset", 2, &off) ||
      !vec("input_scale", 2, &scale) || !vec("w_hidden", 2 * H, &w1) ||
      !vec("b_hidden", H, &b1) || !vec("w_output", kOutputs * H, &w2) ||
      !vec("b_output", kOutputs, &b2))
    return false;
  for (int i = 0; i < 2; ++i) {
    if (!(clip[i] > 0)) return fail("input_clip_m must be positive");
    if (!(scale[i] > 0)) return fail("input_scale must be positive");
  }
  MlpDecisionRule rule;
  if (!f.getDouble("rule_high", &rule.high, &why) || !f.getDouble("rule_low", &rule.low, &why))
    return fail(why);
  if (!rule.validate(&why)) return fail(why);
  TerrainMlp m;
  m.hidden_ = hidden;
  m.rule_ = rule;
  m.clip_ = Eigen::Vector2d(clip[0], clip[1]);
  m.asinh_scale_ = asinh_scale;
  m.offset_ = Eigen::Vector2d(off[0], off[1]);
  m.scale_ = Eigen::Vector2d(scale[0], scale[1]);
  m.w1_ = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      w1.data(), hidden, 2);
  m.b1_ = Eigen::Map<const Eigen::VectorXd>(b1.data(), hidden);
  m.w2_ = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      w2.data(), kOutputs, hidden);
  m.b2_ = Eigen::Map<const Eigen::VectorXd>(b2.data(), kOutputs);
  m.metadata_ = f.values();
  *this = std::move(m);
  return true;
}

}  // namespace vegetation_nav
