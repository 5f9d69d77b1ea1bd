#include "vegetation_nav/core/remission/remission_classifier.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "remission_lut.hpp"

namespace vegetation_nav {
namespace {
void setErr(std::string* err, const std::string& msg) {
  if (err) *err = msg;
}
using remission_lut::sigmoid;

int binOf(double v, double lo, double hi, int n) {
  const int k = static_cast<int>((v - lo) / (hi - lo) * n);
  return k < 0 ? 0 : (k >= n ? n - 1 : k);
}

bool parseTriple(const std::string& s, double out[3]) {
  char* end = nullptr;
  const char* p = s.c_str();
  for (int j = 0; j < 3; ++j) {
    out[j] = std::strtod(p, &end);
    if (end == p || !std::isfinite(out[j])) return false;
    p = end;
    if (j < 2) {
      if (*p != ',') return false;
      ++p;
    }
  }
  return *p == '\0';
}
}  // namespace

RemissionCoverage RemissionCoverage::fromSamples(const std::vector<std::vector<double>>& X,
                                                 const double lo[3], const double hi[3],
                                                 const int n[3], int min_count) {
  RemissionCoverage s;
  s.fill(X, lo, hi, n, min_count);
  return s;
}

void RemissionCoverage::fill(const std::vector<std::vector<double>>& X, const double lo[3],
                             const double hi[3], const int n[3], int min_count) {
  RemissionCoverage& s = *this;
  for (int j = 0; j < 3; ++j) {
    s.bins[j] = n[j];
    s.min[j] = lo[j];
    s.max[j] = hi[j];
  }
  s.min_samples = min_count;
  const std::size_t total = static_cast<std::size_t>(n[0]) * n[1] * n[2];
  std::vector<uint32_t> count(total, 0);
  for (const auto& x : X) {
    if (x.size() != 3 || !s.insideBox(x[0], x[1], x[2])) continue;
    ++count[s.index(x[0], x[1], x[2])];
  }
  s.occupied.resize(total);
  for (std::size_t k = 0; k < total; ++k)
    s.occupied[k] = count[k] >= static_cast<uint32_t>(std::max(1, min_count)) ? 1 : 0;
}

bool RemissionCoverageConfig::validate(std::string* why) const {
  for (int b : bins)
    if (b < 1 || b > 1024) {
      setErr(why, "coverage bins must be in [1, 1024]");
      return false;
    }
  if (static_cast<double>(bins[0]) * bins[1] * bins[2] > double(1u << 22)) {
    setErr(why, "coverage mask larger than 4M bins");
    return false;
  }
  if (min_samples < 0) {
    setErr(why, "coverage min_samples must be >= 0");
    return false;
  }
  return true;
}

RemissionCoverage RemissionCoverage::forModel(const SvmClassifier& svm,
                                              const std::vector<std::vector<double>>& X,
                                              const RemissionCoverageConfig& config) {
  if (config.min_samples <= 0 || svm.dims() != 3) return RemissionCoverage();
  double lo[3], hi[3];
  for (int j = 0; j < 3; ++j) {
    lo[j] = svm.scaling().min[static_cast<std::size_t>(j)];
    hi[j] = svm.scaling().max[static_cast<std::size_t>(j)];
    if (!(hi[j] > lo[j])) return RemissionCoverage();  // a constant feature: no usable grid
  }
  RemissionCoverage c;
  c.binLike(svm.scaling());  // before the samples are binned
  c.fill(X, lo, hi, config.bins, config.min_samples);
  return c;
}

bool RemissionCoverage::insideBox(double r, double i, double m) const {
  return r >= min[0] && r <= max[0] && i >= min[1] && i <= max[1] && m >= min[2] && m <= max[2];
}

int RemissionCoverage::bin(int j, double v) const {
  const double s = asinh_scale[j];
  return binOf(FeatureScaling::transform(v, s), FeatureScaling::transform(min[j], s),
               FeatureScaling::transform(max[j], s), bins[j]);
}

std::size_t RemissionCoverage::index(double r, double i, double m) const {
  return (static_cast<std::size_t>(bin(0, r)) * bins[1] + static_cast<std::size_t>(bin(1, i))) *
             bins[2] +
         static_cast<std::size_t>(bin(2, m));
}

void RemissionCoverage::binLike(const FeatureScaling& scaling) {
  for (int j = 0; j < 3; ++j)
    asinh_scale[j] = scaling.linear(static_cast<std::size_t>(j))
                         ? 0.0
                         : scaling.asinh_scale[static_cast<std::size_t>(j)];
}

bool RemissionCoverage::contains(double r, double i, double m) const {
  return !occupied.empty() && insideBox(r, i, m) && occupied[index(r, i, m)] != 0;
}

double RemissionCoverage::occupiedShare() const {
  if (occupied.empty()) return 0.0;
  std::size_t n = 0;
  for (uint8_t o : occupied) n += o;
  return double(n) / double(occupied.size());
}

void RemissionCoverage::toMetadata(std::map<std::string, std::string>* md) const {
  if (occupied.empty()) return;
  char buf[160];
  std::snprintf(buf, sizeof(buf), "%d,%d,%d", bins[0], bins[1], bins[2]);
  (*md)["coverage_bins"] = buf;
  std::snprintf(buf, sizeof(buf), "%.17g,%.17g,%.17g", min[0], min[1], min[2]);
  (*md)["coverage_min"] = buf;
  std::snprintf(buf, sizeof(buf), "%.17g,%.17g,%.17g", max[0], max[1], max[2]);
  (*md)["coverage_max"] = buf;
  (*md)["coverage_min_samples"] = std::to_string(min_samples);
  static const char* hex = "0123456789abcdef";
  std::vector<int> nibble((occupied.size() + 3) / 4, 0);
  for (std::size_t k = 0; k < occupied.size(); ++k)
    if (occupied[k]) nibble[k / 4] |= 1 << (k % 4);  // bin k is bit k % 4 of digit k / 4
  std::string mask;
  mask.reserve(nibble.size());
  for (int v : nibble) mask += hex[v];
  (*md)["coverage_mask"] = mask;
}

bool RemissionCoverage::fromMetadata(const std::map<std::string, std::string>& md,
                                     RemissionCoverage* out, std::string* err) {
  *out = RemissionCoverage();
  const char* keys[] = {"coverage_bins", "coverage_min", "coverage_max", "coverage_mask"};
  int present = 0;
  for (const char* k : keys) present += md.count(k) ? 1 : 0;
  if (present == 0) return true;
  if (present != 4) {
    setErr(err,
           "coverage mask: needs all of coverage_bins, coverage_min, coverage_max, coverage_mask");
    return false;
  }
  RemissionCoverage s;
  double b[3];
  if (!parseTriple(md.at("coverage_bins"), b)) {
    setErr(err, "coverage_bins must be three integers 'R,I,M'");
    return false;
  }
  std::size_t total = 1;
  for (int j = 0; j < 3; ++j) {
    if (!(b[j] >= 1 && b[j] <= 1024) || b[j] != std::floor(b[j])) {
      setErr(err, "coverage_bins must be integers in [1, 1024]");
      return false;
    }
    s.bins[j] = static_cast<int>(b[j]);
    total *= static_cast<std::size_t>(s.bins[j]);
  }
  if (total > (1u << 22)) {
    setErr(err, "coverage mask larger than 4M bins");
    return false;
  }
  if (!parseTriple(md.at("coverage_min"), s.min) || !parseTriple(md.at("coverage_max"), s.max)) {
    setErr(err, "coverage_min / coverage_max must be three finite numbers");
    return false;
  }
  for (int j = 0; j < 3; ++j)
    if (!(s.max[j] > s.min[j])) {
      setErr(err, "coverage_max must exceed coverage_min on every axis");
      return false;
    }
  const auto ms = md.find("coverage_min_samples");
  if (ms != md.end()) s.min_samples = std::atoi(ms->second.c_str());
  const std::string& mask = md.at("coverage_mask");
  if (mask.size() != (total + 3) / 4) {
    setErr(err, "coverage_mask has " + std::to_string(mask.size()) + " hex digits, expected " +
                    std::to_string((total + 3) / 4));
    return false;
  }
  s.occupied.assign(total, 0);
  for (std::size_t k = 0; k < mask.size(); ++k) {
    const char c = mask[k];
    int v;
    if (c >= '0' && c <= '9')
      v = c - '0';
    else if (c >= 'a' && c <= 'f')
      v = c - 'a' + 10;
    else {
      setErr(err, "coverage_mask must be lower-case hex");
      return false;
    }
    for (int bit = 0; bit < 4; ++bit)
      if (k * 4 + bit < total)
        s.occupied[k * 4 + bit] = (v >> bit) & 1;
      else if ((v >> bit) & 1) {
        setErr(err, "coverage_mask has bits set past its last bin");
        return false;
      }
  }
  *out = std::move(s);
  return true;
}

bool RemissionClassifierConfig::validate(std::string* why) const {
  auto fail = [&](const std::string& m) {
    setErr(why, m);
    return false;
  };
  if (!(max_range > 0.0 && max_range < 1000.0)) return fail("max_range must be in (0, 1000) m");
  if (!(prior > 0.0 && prior < 1.0)) return fail("prior must be in (0, 1)");
  for (int n : {lut_range_nodes, lut_incidence_nodes, lut_remission_nodes})
    if (n < 2 || n > 4096) return fail("lut_*_nodes must be in [2, 4096]");
  if (static_cast<double>(lut_range_nodes) * lut_incidence_nodes * lut_remission_nodes > 64e6)
    return fail("lookup table larger than 64M nodes");
  if (lut_threads < 1 || lut_threads > 256) return fail("lut_threads must be in [1, 256]");
  if (!(lut_nodes_per_length_scale >= 0.0 && lut_nodes_per_length_scale <= 64.0))
    return fail("lut_nodes_per_length_scale must be in [0, 64]");
  if (!(lut_refine_boundary_error > 0.0 && lut_refine_boundary_error < 0.5) ||
      !(lut_refine_error > 0.0 && lut_refine_error < 0.5))
    return fail("lut_refine_boundary_error and lut_refine_error must be in (0, 0.5)");
  if (!(lut_refine_band >= 0.0 && lut_refine_band < 0.5))
    return fail("lut_refine_band must be in [0, 0.5)");
  if (lut_refine_max_factor < 2 || lut_refine_max_factor > 64 ||
      (lut_refine_max_factor & (lut_refine_max_factor - 1)) != 0)
    return fail("lut_refine_max_factor must be a power of 2 in [2, 64]");
  if (!(lut_refine_max_mb >= 0.0 && lut_refine_max_mb <= 32.0))
    return fail("lut_refine_max_mb must be in [0, 32]");
  return true;
}

RemissionClassifier::RemissionClassifier(const RemissionClassifierConfig& config)
    : config_(config) {
  std::string why;
  if (!config_.validate(&why)) throw std::invalid_argument("RemissionClassifierConfig: " + why);
}
RemissionClassifier::~RemissionClassifier() = default;

std::map<std::string, std::string> RemissionClassifier::modelMetadata(
    const std::string& sensor, const std::string& mounting, double max_range,
    const RemissionCoverage* coverage) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.17g", max_range);
  std::map<std::string, std::string> md = {{"model_type", "remission"},
                                           {"features", "range,incidence,remission"},
                                           {"sensor", sensor.empty() ? "unknown" : sensor},
                                           {"mounting", mounting.empty() ? "unknown" : mounting},
                                           {"max_range", buf}};
  if (coverage) coverage->toMetadata(&md);
  return md;
}

bool RemissionClassifier::load(const std::string& prefix, std::string* err) {
  std::map<std::string, std::string> md;
  std::string why;
  std::shared_ptr<const SvmClassifier> svm(SvmClassifier::load(prefix, &why, &md));
  if (!svm) {
    setErr(err, why);
    return false;
  }
  auto it = md.find("features");
  if (it == md.end() || it->second != "range,incidence,remission") {
    setErr(err, "remission model '" + prefix +
                    "': meta 'features' must be 'range,incidence,remission' (is this a "
                    "remission model?)");
    return false;
  }
  RemissionCoverage coverage;
  if (!RemissionCoverage::fromMetadata(md, &coverage, &why) ||
      !install(svm, md, config_.use_coverage ? coverage : RemissionCoverage(), &why)) {
    setErr(err, "remission model '" + prefix + "': " + why);
    return false;
  }
  return true;
}

bool RemissionClassifier::setModel(std::shared_ptr<const SvmClassifier> svm, std::string* err,
                                   const RemissionCoverage* coverage) {
  if (!svm) {
    setErr(err, "null model");
    return false;
  }
  return install(svm, {}, coverage && config_.use_coverage ? *coverage : RemissionCoverage(), err);
}

bool RemissionClassifier::install(std::shared_ptr<const SvmClassifier> svm,
                                  const std::map<std::string, std::string>& md,
                                  const RemissionCoverage& mask, std::string* err) {
  if (svm->dims() != 3) {
    setErr(err, "remission model needs 3 features, has " + std::to_string(svm->dims()));
    return false;
  }
  RemissionCoverage coverage = mask;
  coverage.binLike(svm->scaling());
  RemissionFeatureBox box;
  const FeatureScaling& s = svm->scaling();
  for (int j = 0; j < 3; ++j) {
    box.min[j] = s.min[static_cast<std::size_t>(j)];
    box.max[j] = s.max[static_cast<std::size_t>(j)];
  }
  box.max[0] = std::min(box.max[0], config_.max_range);
  if (!(box.max[0] > box.min[0]) || !(box.max[1] > box.min[1]) || !(box.max[2] > box.min[2])) {
    setErr(err, "feature box is empty within max_range (range " + std::to_string(box.min[0]) +
                    ".." + std::to_string(box.max[0]) + " m)");
    return false;
  }
  std::vector<float> lut;
  remission_lut::Refinement refined;
  int n[3] = {config_.lut_range_nodes, config_.lut_incidence_nodes, config_.lut_remission_nodes};
  // A table too coarse for the model's length scale would interpolate features it cannot
  // see: it gets more nodes, and a model no table within the limit resolves gets none (every
  // point is evaluated exactly).
  const bool table = config_.use_lut && remission_lut::tableNodes(*svm, box, config_, n);
  double lo[3], step[3], inv[3];
  for (int j = 0; j < 3; ++j) {
    lo[j] = box.min[j];
    step[j] = (box.max[j] - box.min[j]) / (n[j] - 1);
    inv[j] = 1.0 / step[j];
  }
  const auto t0 = std::chrono::steady_clock::now();
  if (table) remission_lut::buildTable(*svm, config_, coverage, n, lo, step, &lut, &refined);
  lut_build_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  svm_ = std::move(svm);
  metadata_ = md;
  box_ = box;
  coverage_ = coverage;
  for (int j = 0; j < 3; ++j) {
    lut_inv_step_f_[j] = static_cast<float>(inv[j]);
    lut_n_[j] = n[j];
  }
  for (int j = 0; j < 3; ++j) {
    lut_off_f_[j] = static_cast<float>(lo[j] * inv[j]);
    float fmin = static_cast<float>(box.min[j]), fmax = static_cast<float>(box.max[j]);
    if (static_cast<double>(fmin) < box.min[j]) fmin = std::nextafter(fmin, HUGE_VALF);
    if (static_cast<double>(fmax) > box.max[j]) fmax = std::nextafter(fmax, -HUGE_VALF);
    box_min_f_[j] = fmin;
    box_max_f_[j] = fmax;
  }
  lut_stride_[1] = static_cast<std::size_t>(n[2]);
  lut_stride_[0] = static_cast<std::size_t>(n[2]) * static_cast<std::size_t>(n[1]);
  lut_.swap(lut);
  lut_sub_.swap(refined.values);
  lut_sub_code_.swap(refined.code);
  lut_refined_cells_ = refined.refined;
  lut_exact_cells_ = refined.exact;
  return true;
}

std::size_t RemissionClassifier::lutCells() const {
  return lut_.empty() ? 0
                      : static_cast<std::size_t>(lut_n_[0] - 1) * (lut_n_[1] - 1) * (lut_n_[2] - 1);
}

RemissionOutcome RemissionClassifier::gate(double r, double i, double m) const {
  if (!std::isfinite(r) || !std::isfinite(i) || !std::isfinite(m)) return RemissionOutcome::Invalid;
  if (r > config_.max_range) return RemissionOutcome::BeyondRange;
  if (!box_.contains(r, i, m)) return RemissionOutcome::OutsideBox;
  if (!coverage_.empty() && !coverage_.contains(r, i, m)) return RemissionOutcome::Uncovered;
  return RemissionOutcome::Classified;
}

double RemissionClassifier::probabilityExact(double range, double incidence, double remission,
                                             RemissionOutcome* outcome) const {
  const RemissionOutcome o = svm_ ? gate(range, incidence, remission) : RemissionOutcome::Invalid;
  if (outcome) *outcome = o;
  if (o != RemissionOutcome::Classified) return config_.prior;
  const double x[3] = {range, incidence, remission};
  return svm_->probability(x);
}

// Trilinear interpolation in the table; the point must lie inside the table's box (no NaN).
// Inside the box u_j is in [0, n_j - 1] up to rounding, so only the cell index needs a clamp
// (a weight a few ulps outside [0, 1] extrapolates by nothing measurable).
inline float RemissionClassifier::lutInside(float range, float incidence, float remission) const {
  const float u0 = range * lut_inv_step_f_[0] - lut_off_f_[0];
  const float u1 = incidence * lut_inv_step_f_[1] - lut_off_f_[1];
  const float u2 = remission * lut_inv_step_f_[2] - lut_off_f_[2];
  const int k0 = std::max(0, std::min(static_cast<int>(u0), lut_n_[0] - 2));
  const int k1 = std::max(0, std::min(static_cast<int>(u1), lut_n_[1] - 2));
  const int k2 = std::max(0, std::min(static_cast<int>(u2), lut_n_[2] - 2));
  const float w0 = u0 - static_cast<float>(k0), w1 = u1 - static_cast<float>(k1),
              w2 = u2 - static_cast<float>(k2);
  const std::size_t s1 = lut_stride_[1], s0 = lut_stride_[0];
  const float* c = lut_.data() + static_cast<std::size_t>(k0) * s0 +
                   static_cast<std::size_t>(k1) * s1 + static_cast<std::size_t>(k2);
  uint32_t flag;
  std::memcpy(&flag, c, sizeof flag);
  if (__builtin_expect(flag & 1u, 0))
    return lutFine(static_cast<std::size_t>(c - lut_.data()), w0, w1, w2, range, incidence,
                   remission);
  const float c00 = c[0] + w2 * (c[1] - c[0]);
  const float c01 = c[s1] + w2 * (c[s1 + 1] - c[s1]);
  const float c10 = c[s0] + w2 * (c[s0 + 1] - c[s0]);
  const float c11 = c[s0 + s1] + w2 * (c[s0 + s1 + 1] - c[s0 + s1]);
  const float c0 = c00 + w1 * (c01 - c00);
  const float c1 = c10 + w1 * (c11 - c10);
  const float val = c0 + w0 * (c1 - c0);
  return config_.lut_interpolate_logit ? 1.0f / (1.0f + std::exp(-val)) : val;
}

int RemissionClassifier::lutCellKind(float range, float incidence, float remission) const {
  if (lut_.empty() || !insideBoxF(range, incidence, remission)) return -1;
  const float u[3] = {range * lut_inv_step_f_[0] - lut_off_f_[0],
                      incidence * lut_inv_step_f_[1] - lut_off_f_[1],
                      remission * lut_inv_step_f_[2] - lut_off_f_[2]};
  std::size_t node = 0;
  for (int j = 0; j < 3; ++j) {
    const int k = std::max(0, std::min(static_cast<int>(u[j]), lut_n_[j] - 2));
    node += static_cast<std::size_t>(k) * (j == 0 ? lut_stride_[0] : j == 1 ? lut_stride_[1] : 1);
  }
  uint32_t flag;
  std::memcpy(&flag, &lut_[node], sizeof flag);
  if (!(flag & 1u)) return 0;
  return (lut_sub_code_[node] & remission_lut::CellCode::kExact) ? 2 : 1;
}

// A refined cell (see lut_refine): trilinear interpolation in its sub-table, or the SVM.
float RemissionClassifier::lutFine(std::size_t node, float w0, float w1, float w2, float range,
                                   float incidence, float remission) const {
  using remission_lut::CellCode;
  const uint32_t code = lut_sub_code_[node];
  if (code & CellCode::kExact) {
    const double x[3] = {range, incidence, remission};
    return static_cast<float>(svm_->probability(x));
  }
  const int r0 = CellCode::r(code, 0), r1 = CellCode::r(code, 1), r2 = CellCode::r(code, 2);
  const float u0 = w0 * static_cast<float>(r0), u1 = w1 * static_cast<float>(r1),
              u2 = w2 * static_cast<float>(r2);
  const int k0 = std::max(0, std::min(static_cast<int>(u0), r0 - 1));
  const int k1 = std::max(0, std::min(static_cast<int>(u1), r1 - 1));
  const int k2 = std::max(0, std::min(static_cast<int>(u2), r2 - 1));
  const float v0 = u0 - static_cast<float>(k0), v1 = u1 - static_cast<float>(k1),
              v2 = u2 - static_cast<float>(k2);
  const std::size_t s1 = static_cast<std::size_t>(r2) + 1,
                    s0 = s1 * (static_cast<std::size_t>(r1) + 1);
  const float* c = lut_sub_.data() + CellCode::offset(code) + static_cast<std::size_t>(k0) * s0 +
                   static_cast<std::size_t>(k1) * s1 + static_cast<std::size_t>(k2);
  const float c00 = c[0] + v2 * (c[1] - c[0]);
  const float c01 = c[s1] + v2 * (c[s1 + 1] - c[s1]);
  const float c10 = c[s0] + v2 * (c[s0 + 1] - c[s0]);
  const float c11 = c[s0 + s1] + v2 * (c[s0 + s1 + 1] - c[s0 + s1]);
  const float e0 = c00 + v1 * (c01 - c00);
  const float e1 = c10 + v1 * (c11 - c10);
  const float val = e0 + v0 * (e1 - e0);
  return (code & CellCode::kLogit) ? 1.0f / (1.0f + std::exp(-val)) : val;
}

// The box in single precision, rounded inwards so that for float inputs the test is exactly
// box_.contains() (which works in double): v >= dmin <=> v >= (smallest float >= dmin).
inline bool RemissionClassifier::insideBoxF(float r, float i, float m) const {
  return r >= box_min_f_[0] && r <= box_max_f_[0] && i >= box_min_f_[1] && i <= box_max_f_[1] &&
         m >= box_min_f_[2] && m <= box_max_f_[2];
}

double RemissionClassifier::probabilityLut(double range, double incidence, double remission,
                                           RemissionOutcome* outcome) const {
  if (lut_.empty()) return probabilityExact(range, incidence, remission, outcome);
  const RemissionOutcome o = gate(range, incidence, remission);
  if (outcome) *outcome = o;
  if (o != RemissionOutcome::Classified) return config_.prior;
  // Single precision is plenty here (the table holds floats) and about twice as fast.
  const float p = lutInside(static_cast<float>(range), static_cast<float>(incidence),
                            static_cast<float>(remission));
  if (p != p) {  // a cell at the edge of the training coverage (see install)
    if (outcome) *outcome = RemissionOutcome::Uncovered;
    return config_.prior;
  }
  return p;
}

void RemissionClassifier::probabilityLut(const float* rim, std::size_t n, float* p) const {
  if (lut_.empty()) {
    for (std::size_t k = 0; k < n; ++k)
      p[k] = static_cast<float>(probabilityExact(rim[3 * k], rim[3 * k + 1], rim[3 * k + 2]));
    return;
  }
  const float prior = static_cast<float>(config_.prior);
  for (std::size_t k = 0; k < n; ++k) {
    const float r = rim[3 * k], i = rim[3 * k + 1], m = rim[3 * k + 2];
    // The box test also rejects NaN (every comparison with NaN is false) and +-inf.
    const float v = insideBoxF(r, i, m) ? lutInside(r, i, m) : prior;
    p[k] = v == v ? v : prior;
  }
}

double RemissionClassifier::probability(double range, double incidence, double remission,
                                        RemissionOutcome* outcome) const {
  return config_.use_lut ? probabilityLut(range, incidence, remission, outcome)
                         : probabilityExact(range, incidence, remission, outcome);
}

void RemissionClassifier::classify(const Sweep& sweep, std::vector<float>* p,
                                   RemissionStats* stats) const {
  p->resize(sweep.points.size());
  RemissionStats local;
  local.sweeps = 1;
  local.points = sweep.points.size();
  const bool fast = config_.use_lut && !lut_.empty();
  const float prior = static_cast<float>(config_.prior);
  for (std::size_t k = 0; k < sweep.points.size(); ++k) {
    const SweepPoint& pt = sweep.points[k];
    // Hot path: a valid point inside the box (within max_range) goes straight to the table.
    if (fast && pt.valid() && insideBoxF(pt.range, pt.incidence, pt.remission)) {
      const float prob = lutInside(pt.range, pt.incidence, pt.remission);
      if (prob == prob) {
        (*p)[k] = prob;
        ++local.classified;
        local.vegetation += prob >= 0.5f;
      } else {
        (*p)[k] = prior;
        ++local.uncovered;
      }
      continue;
    }
    RemissionOutcome o = RemissionOutcome::Invalid;
    double prob = config_.prior;
    if (pt.valid()) prob = probability(pt.range, pt.incidence, pt.remission, &o);
    (*p)[k] = o == RemissionOutcome::Classified ? static_cast<float>(prob) : prior;
    switch (o) {
      case RemissionOutcome::Classified:
        ++local.classified;
        if (prob >= 0.5) ++local.vegetation;
        break;
      case RemissionOutcome::Invalid:
        ++local.invalid;
        break;
      case RemissionOutcome::BeyondRange:
        ++local.beyond_range;
        break;
      case RemissionOutcome::OutsideBox:
        ++local.outside_box;
        break;
      case RemissionOutcome::Uncovered:
        ++local.uncovered;
        break;
    }
  }
  if (stats) *stats += local;
}

}  // namespace vegetation_nav
