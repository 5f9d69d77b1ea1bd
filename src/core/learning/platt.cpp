#include "vegetation_nav/core/learning/platt.hpp"

#include <cmath>

namespace vegetation_nav {
namespace {
void setErr(std::string* err, const std::string& msg) {
  if (err) *err = msg;
}
}  // namespace

bool fitPlatt(const std::vector<double>& f, const std::vector<int>& y, bool fix_b_zero, double* a,
              double* b, std::string* err) {
  if (f.size() != y.size() || f.empty()) {
    setErr(err, "Platt fit: need equally many (>0) decision values and labels");
    return false;
  }
  double prior1 = 0, prior0 = 0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    if (!std::isfinite(f[i]) || (y[i] != 0 && y[i] != 1)) {
      setErr(err, "Platt fit: non-finite decision value or label other than 0/1");
      return false;
    }
    (y[i] == 1 ? prior1 : prior0) += 1;
  }
  const int max_iter = 100;
  const double min_step = 1e-10, sigma = 1e-12;
  const double hi = (prior1 + 1.0) / (prior1 + 2.0), lo = 1.0 / (prior0 + 2.0);
  const std::size_t n = f.size();
  std::vector<double> t(n);
  for (std::size_t i = 0; i < n; ++i) t[i] = y[i] == 1 ? hi : lo;
  double A = 0.0, B = fix_b_zero ? 0.0 : std::log((prior0 + 1.0) / (prior1 + 1.0));
  auto objective = [&](double A_, double B_) {
    double v = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double z = f[i] * A_ + B_;
      v +=
          z >= 0 ? t[i] * z + std::log1p(std::exp(-z)) : (t[i] - 1.0) * z + std::log1p(std::exp(z));
    }
    return v;
  };
  double fval = objective(A, B);
  for (int it = 0; it < max_iter; ++it) {
    double h11 = sigma, h22 = sigma, h21 = 0.0, g1 = 0.0, g2 = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double z = f[i] * A + B;
      double p, q;
      if (z >= 0) {
        const double e = std::exp(-z);
        p = e / (1.0 + e);
        q = 1.0 / (1.0 + e);
      } else {
        const double e = std::exp(z);
        p = 1.0 / (1.0 + e);
        q = e / (1.0 + e);
      }
      const double d2 = p * q;
      h11 += f[i] * f[i] * d2;
      h22 += d2;
      h21 += f[i] * d2;
      const double d1 = t[i] - p;
      g1 += f[i] * d1;
      g2 += d1;
    }
    if (std::fabs(g1) < 1e-5 && (fix_b_zero || std::fabs(g2) < 1e-5)) break;
    double dA, dB;
    if (fix_b_zero) {
      dA = -g1 / h11;
      dB = 0.0;
    } else {
      const double det = h11 * h22 - h21 * h21;
      dA = -(h22 * g1 - h21 * g2) / det;
      dB = -(-h21 * g1 + h11 * g2) / det;
    }
    const double gd = g1 * dA + g2 * dB;
    double step = 1.0;
    while (step >= min_step) {
      const double nA = A + step * dA, nB = B + step * dB;
      const double nf = objective(nA, nB);
      if (nf < fval + 1e-4 * step * gd) {
        A = nA;
        B = nB;
        fval = nf;
        break;
      }
      step /= 2.0;
    }
    if (step < min_step) break;  // line search failed: keep the best point found
  }
  if (!std::isfinite(A) || !std::isfinite(B)) {
    setErr(err, "Platt fit diverged");
    return false;
  }
  *a = A;
  *b = B;
  return true;
}

double plattProbability(double a, double b, double f) {
  const double z = a * f + b;
  return z >= 0 ? std::exp(-z) / (1.0 + std::exp(-z)) : 1.0 / (1.0 + std::exp(z));
}

}  // namespace vegetation_nav
