#include "remission_lut.hpp"

#include <algorithm>
#include <atomic>
#include <cstring>
#include <limits>
#include <thread>

namespace vegetation_nav {
namespace remission_lut {
namespace {

/// Runs fn(k) for k in [0, n) on `threads` workers.
template <class Fn>
void parallelFor(std::size_t n, int threads, const Fn& fn) {
  std::atomic<std::size_t> next{0};
  auto worker = [&]() {
    for (std::size_t k; (k = next.fetch_add(1)) < n;) fn(k);
  };
  if (threads <= 1 || n < 2) {
    worker();
    return;
  }
  std::vector<std::thread> pool;
  for (std::size_t t = 0; t < std::min(static_cast<std::size_t>(threads), n); ++t)
    pool.emplace_back(worker);
  for (auto& t : pool) t.join();
}

/// Smallest power of 2 r with err / r^2 <= tol, or max_r * 2 if even max_r is not enough.
uint32_t factorFor(double err, double tol, uint32_t max_r) {
  uint32_t r = 1;
  while (r <= max_r && err > tol * r * r) r *= 2;
  return r;
}

struct Candidate {
  uint32_t node;
  uint8_t r[3];
  bool exact, boundary, logit;
  float err;
  std::size_t nodes() const { return std::size_t(r[0] + 1) * (r[1] + 1) * (r[2] + 1); }
};

}  // namespace

float tableValue(double v) {
  float f = static_cast<float>(v);
  if (f != f) return std::numeric_limits<float>::quiet_NaN();
  if (std::fabs(f) < 1e-30f) f = f < 0 ? -1e-30f : 1e-30f;
  uint32_t bits;
  std::memcpy(&bits, &f, sizeof bits);
  bits &= ~1u;
  std::memcpy(&f, &bits, sizeof bits);
  return f;
}

RbfGrid::RbfGrid(const SvmClassifier& svm) {
  nsv_ = svm.supportVectors();
  svm.exportRbf(&sv_, &coef_, &rho_);
  gamma_ = svm.gamma();
  a_ = svm.plattA();
  b_ = svm.plattB();
  scaling_ = svm.scaling();
}

void RbfGrid::axisFactors(int j, double x, double* out) const {
  const std::size_t ju = static_cast<std::size_t>(j);
  const double xs = scaling_.scaled(ju, x);
  for (std::size_t i = 0; i < nsv_; ++i) {
    const double d = xs - sv_[i * 3 + ju];
    out[i] = std::exp(-gamma_ * d * d);
  }
}

void RbfGrid::weights(const double* e0, const double* e1, double* w) const {
  for (std::size_t i = 0; i < nsv_; ++i) w[i] = coef_[i] * e0[i] * e1[i];
}

double RbfGrid::logit(const double* w, const double* e2) const {
  double a0 = 0, a1 = 0, a2 = 0, a3 = 0;
  std::size_t i = 0;
  for (; i + 4 <= nsv_; i += 4) {
    a0 += w[i] * e2[i];
    a1 += w[i + 1] * e2[i + 1];
    a2 += w[i + 2] * e2[i + 2];
    a3 += w[i + 3] * e2[i + 3];
  }
  for (; i < nsv_; ++i) a0 += w[i] * e2[i];
  const double f = (a0 + a1) + (a2 + a3) - rho_;
  return -(a_ * f + b_);
}

void RbfGrid::eval(const double lo[3], const double step[3], const int n[3], double* out,
                   int threads) const {
  std::vector<double> e[3];  // e[j][k * nsv + i]
  for (int j = 0; j < 3; ++j) {
    e[j].resize(static_cast<std::size_t>(n[j]) * nsv_);
    for (int k = 0; k < n[j]; ++k)
      axisFactors(j, lo[j] + k * step[j], &e[j][static_cast<std::size_t>(k) * nsv_]);
  }
  const std::size_t plane = static_cast<std::size_t>(n[1]) * static_cast<std::size_t>(n[2]);
  parallelFor(static_cast<std::size_t>(n[0]), threads, [&](std::size_t ir) {
    std::vector<double> w(nsv_);
    for (int ii = 0; ii < n[1]; ++ii) {
      weights(&e[0][ir * nsv_], &e[1][static_cast<std::size_t>(ii) * nsv_], w.data());
      double* row =
          out + ir * plane + static_cast<std::size_t>(ii) * static_cast<std::size_t>(n[2]);
      for (int im = 0; im < n[2]; ++im)
        row[im] = logit(w.data(), &e[2][static_cast<std::size_t>(im) * nsv_]);
    }
  });
}

bool tableNodes(const SvmClassifier& svm, const RemissionFeatureBox& box,
                const RemissionClassifierConfig& config, int n[3]) {
  const double per_l = config.lut_nodes_per_length_scale;
  if (per_l > 0.0) {
    const double l = std::exp2(svm.log2L());
    for (std::size_t j = 0; j < 3; ++j) {
      // Nodes are evenly spaced in the feature's own units: where a transformed axis is
      // steepest (asinh near 0) they must still resolve l.
      const double scaled =
          (box.max[j] - box.min[j]) * svm.scaling().maxSlope(j, box.min[j], box.max[j]);
      const double need = std::ceil(per_l * scaled / l) + 1.0;
      if (need > 1e6) return false;
      n[j] = std::max(n[j], static_cast<int>(need));
    }
  }
  return static_cast<double>(n[0]) * n[1] * n[2] <= static_cast<double>(kMaxTableNodes);
}

void buildTable(const SvmClassifier& svm, const RemissionClassifierConfig& config,
                const RemissionCoverage& coverage, const int n[3], const double lo[3],
                const double step[3], std::vector<float>* table, Refinement* refined) {
  const RbfGrid rbf(svm);
  const bool logit = config.lut_interpolate_logit;
  const std::size_t s1 = static_cast<std::size_t>(n[2]), s0 = s1 * static_cast<std::size_t>(n[1]);
  std::vector<double> z(s0 * static_cast<std::size_t>(n[0]));
  rbf.eval(lo, step, n, z.data(), config.lut_threads);
  std::vector<float>& t = *table;
  t.resize(z.size());
  // Nodes with no training data around them hold NaN: any cell touching one interpolates to
  // NaN, which the lookup reports as Uncovered at no extra cost. A node is known if the centre
  // of any of its 8 cells lies in a covered bin, so every cell whose centre is covered stays
  // usable (the table's coverage is the bin mask grown by at most one cell).
  parallelFor(static_cast<std::size_t>(n[0]), config.lut_threads, [&](std::size_t ir) {
    for (int ii = 0; ii < n[1]; ++ii)
      for (int im = 0; im < n[2]; ++im) {
        const std::size_t k =
            ir * s0 + static_cast<std::size_t>(ii) * s1 + static_cast<std::size_t>(im);
        bool known = coverage.empty();
        for (int c = 0; c < 8 && !known; ++c)
          known = coverage.contains(
              lo[0] + (static_cast<double>(ir) + ((c & 1) ? 0.5 : -0.5)) * step[0],
              lo[1] + (ii + ((c & 2) ? 0.5 : -0.5)) * step[1],
              lo[2] + (im + ((c & 4) ? 0.5 : -0.5)) * step[2]);
        t[k] = known ? tableValue(logit ? z[k] : sigmoid(z[k]))
                     : std::numeric_limits<float>::quiet_NaN();
      }
  });
  *refined = Refinement();
  if (!config.lut_refine) return;
  const std::vector<float> zf(z.begin(), z.end());
  z = std::vector<double>();
  refineTable(rbf, config, n, lo, step, zf, table, refined);
}

void refineTable(const RbfGrid& rbf, const RemissionClassifierConfig& config, const int n[3],
                 const double lo[3], const double step[3], const std::vector<float>& z,
                 std::vector<float>* table, Refinement* out) {
  *out = Refinement();
  std::vector<float>& t = *table;
  const bool logit = config.lut_interpolate_logit;
  const int threads = config.lut_threads;
  const std::size_t nsv = rbf.supportVectors();
  const std::size_t stride[3] = {static_cast<std::size_t>(n[1]) * static_cast<std::size_t>(n[2]),
                                 static_cast<std::size_t>(n[2]), 1};
  const uint32_t max_r = static_cast<uint32_t>(config.lut_refine_max_factor);

  // The exact value at every cell centre, to compare with the table's (the corners' mean).
  const int nc[3] = {n[0] - 1, n[1] - 1, n[2] - 1};
  const double lc[3] = {lo[0] + 0.5 * step[0], lo[1] + 0.5 * step[1], lo[2] + 0.5 * step[2]};
  const std::size_t cstride[2] = {static_cast<std::size_t>(nc[1]) * static_cast<std::size_t>(nc[2]),
                                  static_cast<std::size_t>(nc[2])};
  std::vector<double> zc(cstride[0] * static_cast<std::size_t>(nc[0]));
  rbf.eval(lc, step, nc, zc.data(), threads);

  std::vector<std::vector<Candidate>> found(static_cast<std::size_t>(nc[0]));
  parallelFor(static_cast<std::size_t>(nc[0]), threads, [&](std::size_t ir) {
    for (int ii = 0; ii < nc[1]; ++ii)
      for (int im = 0; im < nc[2]; ++im) {
        const int idx[3] = {static_cast<int>(ir), ii, im};
        const std::size_t k = ir * stride[0] + static_cast<std::size_t>(ii) * stride[1] +
                              static_cast<std::size_t>(im);
        // ep: per-axis error of interpolating the table's P (the plain lookup), ez: of
        // interpolating the logit, in probability (the sub-tables' lookup).
        double sum = 0.0, zsum = 0.0, pmin = 1.0, pmax = 0.0, slope = 0.0;
        double ep[3] = {0, 0, 0}, ez[3] = {0, 0, 0};
        bool known = true;
        for (int c = 0; c < 8 && known; ++c) {
          const int b[3] = {(c >> 2) & 1, (c >> 1) & 1, c & 1};
          const std::size_t node = k + b[0] * stride[0] + b[1] * stride[1] + b[2] * stride[2];
          const double v = t[node];
          known = v == v;
          const double p = sigmoid(z[node]);
          sum += v;
          zsum += z[node];
          pmin = std::min(pmin, p);
          pmax = std::max(pmax, p);
          slope = std::max(slope, p * (1.0 - p));
          // Per axis, the second difference around this corner (clamped inside the table):
          // linear interpolation between two nodes errs by up to h^2 |f''| / 8, and the
          // second difference is h^2 f''.
          for (int j = 0; j < 3; ++j) {
            if (n[j] < 3) continue;
            const int kj = std::min(std::max(idx[j] + b[j], 1), n[j] - 2);
            const std::size_t m =
                node + (static_cast<std::size_t>(kj) - static_cast<std::size_t>(idx[j] + b[j])) *
                           stride[j];
            const double dp = std::fabs(t[m - stride[j]] - 2.0 * t[m] + t[m + stride[j]]);
            const double dz = std::fabs(z[m - stride[j]] - 2.0 * z[m] + z[m + stride[j]]);
            if (dp == dp) ep[j] = std::max(ep[j], dp / 8.0);
            if (dz == dz) ez[j] = std::max(ez[j], dz / 8.0);
          }
        }
        if (!known) continue;  // a cell touching an uncovered node gives the prior anyway
        const double zcell = zc[ir * cstride[0] + static_cast<std::size_t>(ii) * cstride[1] +
                                static_cast<std::size_t>(im)];
        const double pc = sigmoid(zcell);
        pmin = std::min(pmin, pc);
        pmax = std::max(pmax, pc);
        slope = std::max(slope, pc * (1.0 - pc));
        if (pmin < 0.5 && pmax > 0.5) slope = 0.25;  // P passes 0.5, where it is steepest
        if (logit)
          for (double& e : ep) e *= slope;
        for (double& e : ez) e *= slope;
        // The centre, exact against interpolated: what the second differences miss.
        const double ecp = std::fabs(pc - (logit ? sigmoid(sum / 8.0) : sum / 8.0));
        const double ecz = std::fabs(pc - sigmoid(zsum / 8.0));
        const double est = std::max(ep[0] + ep[1] + ep[2], ecp);
        const double margin = 2.0 * est + config.lut_refine_band;
        const bool boundary = pmin - margin < 0.5 && pmax + margin > 0.5;
        const double tol = boundary ? config.lut_refine_boundary_error : config.lut_refine_error;
        if (est <= tol) continue;
        Candidate cand;
        cand.node = static_cast<uint32_t>(k);
        cand.boundary = boundary;
        cand.err = static_cast<float>(est);
        // A sub-table holds P, or the logit when that needs fewer nodes: the RBF sum is
        // smooth on the kernel's length scale while P = sigmoid(logit) can be far steeper,
        // but a sum of many large terms can also curve more than P does. Each axis gets a
        // third of the tolerance; a centre error the second differences do not explain (a
        // feature narrower than a cell) refines every axis.
        uint32_t best_r[2][3];
        double residual[2];  // estimated error left with those factors
        for (int form = 0; form < 2; ++form) {
          const double* e = form ? ez : ep;
          const double ec = form ? ecz : ecp;
          const double esum = e[0] + e[1] + e[2];
          const uint32_t all = std::min(ec > esum ? factorFor(ec, tol, max_r) : 1, max_r);
          residual[form] = 0.0;
          for (int j = 0; j < 3; ++j) {
            best_r[form][j] = std::min(std::max(factorFor(e[j], tol / 3.0, max_r), all), max_r);
            residual[form] += e[j] / (double(best_r[form][j]) * best_r[form][j]);
          }
          if (ec > esum) residual[form] = std::max(residual[form], ec / (double(all) * all));
        }
        auto nodes = [&](int form) {
          return double(best_r[form][0] + 1) * (best_r[form][1] + 1) * (best_r[form][2] + 1);
        };
        const bool ok_p = residual[0] <= tol, ok_z = residual[1] <= tol;
        const int form = ok_p != ok_z ? (ok_z ? 1 : 0)
                         : ok_p       ? (nodes(1) < nodes(0) ? 1 : 0)
                                      : (residual[1] < residual[0] ? 1 : 0);
        cand.logit = form == 1;
        for (int j = 0; j < 3; ++j) cand.r[j] = static_cast<uint8_t>(best_r[form][j]);
        // Near the boundary a sub-table that still errs by more than the far tolerance would
        // flip labels over a sizeable region: such a cell is evaluated exactly.
        cand.exact = boundary && residual[form] > config.lut_refine_error;
        found[ir].push_back(cand);
      }
  });
  std::vector<Candidate> cand;
  for (auto& f : found) cand.insert(cand.end(), f.begin(), f.end());
  found.clear();
  // The budget goes to the label boundary first, then to the largest errors; a boundary cell
  // beyond it is evaluated exactly, any other keeps the plain table.
  std::stable_sort(cand.begin(), cand.end(), [](const Candidate& x, const Candidate& y) {
    return x.boundary != y.boundary ? x.boundary : x.err > y.err;
  });
  const double budget =
      std::min(config.lut_refine_max_mb * 1024.0 * 1024.0, 4.0 * CellCode::kMaxFloats);
  double used = 0.0;
  std::vector<Candidate> keep;
  keep.reserve(cand.size());
  for (Candidate c : cand) {
    if (!c.exact) {
      const double bytes = 4.0 * static_cast<double>((c.nodes() + 3) / 4 * 4);
      if (used + bytes > budget) {
        if (!c.boundary) continue;
        c.exact = true;
      } else {
        used += bytes;
      }
    }
    keep.push_back(c);
  }
  cand.clear();
  if (keep.empty()) return;
  std::sort(keep.begin(), keep.end(),
            [](const Candidate& x, const Candidate& y) { return x.node < y.node; });
  out->code.assign(t.size(), 0);
  std::vector<std::size_t> offset(keep.size(), 0);
  std::size_t total = 0;
  for (std::size_t q = 0; q < keep.size(); ++q) {
    int log2_r[3];
    for (int j = 0; j < 3; ++j) {
      log2_r[j] = 0;
      while ((1 << log2_r[j]) < keep[q].r[j]) ++log2_r[j];
    }
    offset[q] = total;
    out->code[keep[q].node] = CellCode::encode(total, log2_r, keep[q].exact, keep[q].logit);
    if (keep[q].exact) {
      ++out->exact;
    } else {
      total += (keep[q].nodes() + 3) / 4 * 4;
      ++out->refined;
    }
  }
  out->values.resize(total);

  // Sub-nodes lie on a per-axis grid max_r times finer than the table's: their axis factors
  // are computed once per fine coordinate that some cell needs, not once per cell (unless
  // that cache would exceed 256 MB: many support vectors and much to refine).
  std::vector<int32_t> row_of[3];
  std::vector<std::size_t> need[3];
  std::size_t cache_rows = 0;
  for (int j = 0; j < 3; ++j) {
    row_of[j].assign(static_cast<std::size_t>(n[j] - 1) * max_r + 1, -1);
    for (const Candidate& c : keep) {
      if (c.exact) continue;
      const std::size_t kj = (c.node / stride[j]) % static_cast<std::size_t>(n[j]);
      for (uint32_t s = 0; s <= c.r[j]; ++s) {
        const std::size_t g = kj * max_r + s * (max_r / c.r[j]);
        if (row_of[j][g] < 0) {
          row_of[j][g] = static_cast<int32_t>(need[j].size());
          need[j].push_back(g);
        }
      }
    }
    cache_rows += need[j].size();
  }
  const bool cached = static_cast<double>(cache_rows) * nsv * sizeof(double) <= 256.0 * 1024 * 1024;
  std::vector<double> rows[3];
  if (cached)
    for (int j = 0; j < 3; ++j) {
      rows[j].resize(need[j].size() * nsv);
      const double fine = step[j] / max_r;
      parallelFor(need[j].size(), threads, [&](std::size_t q) {
        rbf.axisFactors(j, lo[j] + static_cast<double>(need[j][q]) * fine, &rows[j][q * nsv]);
      });
    }
  parallelFor(keep.size(), threads, [&](std::size_t q) {
    const Candidate& c = keep[q];
    if (c.exact) return;
    // The factor rows of this cell's sub-nodes, per axis (from the cache, or computed here).
    std::vector<double> own[3];
    std::vector<const double*> e[3];
    for (int j = 0; j < 3; ++j) {
      const std::size_t g0 = ((c.node / stride[j]) % static_cast<std::size_t>(n[j])) * max_r;
      const uint32_t r = c.r[j], skip = max_r / r;
      if (!cached) own[j].resize((r + 1) * nsv);
      for (uint32_t s = 0; s <= r; ++s) {
        const std::size_t g = g0 + s * skip;
        if (cached) {
          e[j].push_back(&rows[j][static_cast<std::size_t>(row_of[j][g]) * nsv]);
        } else {
          rbf.axisFactors(j, lo[j] + static_cast<double>(g) * (step[j] / max_r), &own[j][s * nsv]);
          e[j].push_back(&own[j][s * nsv]);
        }
      }
    }
    // The axis with the most sub-nodes innermost: the weights of the outer two are computed
    // once per pair, so this minimizes that work.
    int ax[3] = {0, 1, 2};
    if (c.r[ax[2]] < c.r[ax[1]]) std::swap(ax[1], ax[2]);
    if (c.r[ax[2]] < c.r[ax[0]]) std::swap(ax[0], ax[2]);
    const std::size_t sub_stride[3] = {std::size_t(c.r[1] + 1) * (c.r[2] + 1),
                                       std::size_t(c.r[2] + 1), 1};
    std::vector<double> w(nsv);
    float* v = &out->values[offset[q]];
    for (std::size_t a = 0; a < e[ax[0]].size(); ++a)
      for (std::size_t b = 0; b < e[ax[1]].size(); ++b) {
        rbf.weights(e[ax[0]][a], e[ax[1]][b], w.data());
        for (std::size_t d = 0; d < e[ax[2]].size(); ++d) {
          const double z = rbf.logit(w.data(), e[ax[2]][d]);
          v[a * sub_stride[ax[0]] + b * sub_stride[ax[1]] + d * sub_stride[ax[2]]] =
              tableValue(c.logit ? z : sigmoid(z));
        }
      }
  });
  // Flag each kept cell in bit 0 of its first corner, the value the lookup reads first.
  for (const Candidate& c : keep) {
    uint32_t bits;
    std::memcpy(&bits, &t[c.node], sizeof bits);
    bits |= 1u;
    std::memcpy(&t[c.node], &bits, sizeof bits);
  }
}

}  // namespace remission_lut
}  // namespace vegetation_nav
