#include "vegetation_nav/core/remission_classifier.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <thread>

namespace vegetation_nav {
namespace {
void setErr(std::string* err, const std::string& msg) {
  if (err) *err = msg;
}
inline double sigmoid(double z) {
  return z >= 0 ? 1.0 / (1.0 + std::exp(-z)) : std::exp(z) / (1.0 + std::exp(z));
}
}  // namespace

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
  return true;
}

RemissionClassifier::RemissionClassifier(const RemissionClassifierConfig& config)
    : config_(config) {
  std::string why;
  if (!config_.validate(&why)) throw std::invalid_argument("RemissionClassifierConfig: " + why);
}
RemissionClassifier::~RemissionClassifier() = default;

std::map<std::string, std::string> RemissionClassifier::modelMetadata(const std::string& sensor,
                                                                      const std::string& mounting,
                                                                      double max_range) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.17g", max_range);
  return {{"model_type", "remission"},
          {"features", "range,incidence,remission"},
          {"sensor", sensor.empty() ? "unknown" : sensor},
          {"mounting", mounting.empty() ? "unknown" : mounting},
          {"max_range", buf}};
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
  if (!install(svm, md, &why)) {
    setErr(err, "remission model '" + prefix + "': " + why);
    return false;
  }
  return true;
}

bool RemissionClassifier::setModel(std::shared_ptr<const SvmClassifier> svm, std::string* err) {
  if (!svm) {
    setErr(err, "null model");
    return false;
  }
  return install(svm, {}, err);
}

bool RemissionClassifier::install(std::shared_ptr<const SvmClassifier> svm,
                                  const std::map<std::string, std::string>& md, std::string* err) {
  if (svm->dims() != 3) {
    setErr(err, "remission model needs 3 features, has " + std::to_string(svm->dims()));
    return false;
  }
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
  int n[3] = {config_.lut_range_nodes, config_.lut_incidence_nodes, config_.lut_remission_nodes};
  double lo[3], step[3], inv[3];
  for (int j = 0; j < 3; ++j) {
    lo[j] = box.min[j];
    step[j] = (box.max[j] - box.min[j]) / (n[j] - 1);
    inv[j] = 1.0 / step[j];
  }
  const auto t0 = std::chrono::steady_clock::now();
  if (config_.use_lut) {
    // The RBF kernel factorizes over features, exp(-g|x-s|^2) = prod_j exp(-g (x_j - s_j)^2),
    // so on a grid the per-axis factors are tabulated once and each node costs one dot
    // product over the support vectors instead of |SV| exponentials.
    const std::size_t nsv = svm->supportVectors();
    std::vector<double> sv(nsv * 3), coef(nsv);
    double rho = 0.0;
    svm->exportRbf(&sv, &coef, &rho);
    const double gamma = svm->gamma();
    std::vector<double> e[3];  // e[j][node * nsv + i]
    for (int j = 0; j < 3; ++j) {
      e[j].resize(static_cast<std::size_t>(n[j]) * nsv);
      const double span = s.max[static_cast<std::size_t>(j)] - s.min[static_cast<std::size_t>(j)];
      for (int k = 0; k < n[j]; ++k) {
        const double x = lo[j] + k * step[j];
        const double xs = span > 0 ? (x - s.min[static_cast<std::size_t>(j)]) / span : 0.0;
        for (std::size_t i = 0; i < nsv; ++i) {
          const double d = xs - sv[i * 3 + static_cast<std::size_t>(j)];
          e[j][static_cast<std::size_t>(k) * nsv + i] = std::exp(-gamma * d * d);
        }
      }
    }
    const std::size_t plane = static_cast<std::size_t>(n[1]) * n[2];
    lut.resize(static_cast<std::size_t>(n[0]) * plane);
    std::atomic<int> next{0};
    const bool logit = config_.lut_interpolate_logit;
    const double A = svm->plattA(), B = svm->plattB();
    auto worker = [&]() {
      std::vector<double> w(nsv);
      for (int ir; (ir = next.fetch_add(1)) < n[0];) {
        const double* e0 = &e[0][static_cast<std::size_t>(ir) * nsv];
        for (int ii = 0; ii < n[1]; ++ii) {
          const double* e1 = &e[1][static_cast<std::size_t>(ii) * nsv];
          for (std::size_t i = 0; i < nsv; ++i) w[i] = coef[i] * e0[i] * e1[i];
          for (int im = 0; im < n[2]; ++im) {
            const double* e2 = &e[2][static_cast<std::size_t>(im) * nsv];
            double a0 = 0, a1 = 0, a2 = 0, a3 = 0;
            std::size_t i = 0;
            for (; i + 4 <= nsv; i += 4) {
              a0 += w[i] * e2[i];
              a1 += w[i + 1] * e2[i + 1];
              a2 += w[i + 2] * e2[i + 2];
              a3 += w[i + 3] * e2[i + 3];
            }
            for (; i < nsv; ++i) a0 += w[i] * e2[i];
            const double f = (a0 + a1) + (a2 + a3) - rho;
            const double z = -(A * f + B);
            lut[static_cast<std::size_t>(ir) * plane + static_cast<std::size_t>(ii) * n[2] +
                static_cast<std::size_t>(im)] = static_cast<float>(logit ? z : sigmoid(z));
          }
        }
      }
    };
    std::vector<std::thread> pool;
    for (int t = 0; t < config_.lut_threads; ++t) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
  }
  lut_build_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  svm_ = std::move(svm);
  metadata_ = md;
  box_ = box;
  for (int j = 0; j < 3; ++j) {
    lut_lo_[j] = lo[j];
    lut_inv_step_[j] = inv[j];
    lut_lo_f_[j] = static_cast<float>(lo[j]);
    lut_inv_step_f_[j] = static_cast<float>(inv[j]);
    lut_n_[j] = n[j];
  }
  lut_.swap(lut);
  return true;
}

RemissionOutcome RemissionClassifier::gate(double r, double i, double m) const {
  if (!std::isfinite(r) || !std::isfinite(i) || !std::isfinite(m)) return RemissionOutcome::Invalid;
  if (r > config_.max_range) return RemissionOutcome::BeyondRange;
  if (!box_.contains(r, i, m)) return RemissionOutcome::OutsideBox;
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

double RemissionClassifier::probabilityLut(double range, double incidence, double remission,
                                           RemissionOutcome* outcome) const {
  if (lut_.empty()) return probabilityExact(range, incidence, remission, outcome);
  const RemissionOutcome o = gate(range, incidence, remission);
  if (outcome) *outcome = o;
  if (o != RemissionOutcome::Classified) return config_.prior;
  // Single precision is plenty here (the table holds floats) and about twice as fast.
  const float v[3] = {static_cast<float>(range), static_cast<float>(incidence),
                      static_cast<float>(remission)};
  std::size_t i0[3];
  float w[3];
  for (int j = 0; j < 3; ++j) {
    const float u = (v[j] - lut_lo_f_[j]) * lut_inv_step_f_[j];
    int k = static_cast<int>(u);
    k = k < 0 ? 0 : (k > lut_n_[j] - 2 ? lut_n_[j] - 2 : k);
    i0[j] = static_cast<std::size_t>(k);
    const float f = u - static_cast<float>(k);
    w[j] = f < 0.0f ? 0.0f : (f > 1.0f ? 1.0f : f);
  }
  const std::size_t s2 = 1, s1 = static_cast<std::size_t>(lut_n_[2]),
                    s0 = s1 * static_cast<std::size_t>(lut_n_[1]);
  const float* c = &lut_[i0[0] * s0 + i0[1] * s1 + i0[2]];
  const float c00 = c[0] + w[2] * (c[s2] - c[0]);
  const float c01 = c[s1] + w[2] * (c[s1 + s2] - c[s1]);
  const float c10 = c[s0] + w[2] * (c[s0 + s2] - c[s0]);
  const float c11 = c[s0 + s1] + w[2] * (c[s0 + s1 + s2] - c[s0 + s1]);
  const float c0 = c00 + w[1] * (c01 - c00);
  const float c1 = c10 + w[1] * (c11 - c10);
  const float val = c0 + w[0] * (c1 - c0);
  return config_.lut_interpolate_logit ? 1.0f / (1.0f + std::exp(-val)) : val;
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
  for (std::size_t k = 0; k < sweep.points.size(); ++k) {
    const SweepPoint& pt = sweep.points[k];
    ++local.points;
    RemissionOutcome o = RemissionOutcome::Invalid;
    double prob = config_.prior;
    if (pt.valid()) prob = probability(pt.range, pt.incidence, pt.remission, &o);
    (*p)[k] = static_cast<float>(prob);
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
    }
  }
  if (stats) {
    stats->sweeps += local.sweeps;
    stats->points += local.points;
    stats->invalid += local.invalid;
    stats->beyond_range += local.beyond_range;
    stats->outside_box += local.outside_box;
    stats->classified += local.classified;
    stats->vegetation += local.vegetation;
  }
}

}  // namespace vegetation_nav
