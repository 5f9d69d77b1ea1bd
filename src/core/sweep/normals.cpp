#include "vegetation_nav/core/sweep/normals.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

namespace vegetation_nav {

void NormalConfig::visit(ConfigVisitor& v) {
  v.field("half_window_beams", &half_window_beams, 1, 50, "neighbours each side along a line");
  v.field("half_window_scans", &half_window_scans, 1, 50, "neighbour lines each side");
  v.field("scan_stride", &scan_stride, 0, 1000,
          "lines between neighbour lines; 0 = automatic per sweep");
  v.field("max_scan_stride", &max_scan_stride, 1, 1000, "cap of the automatic stride");
  v.field("gate_factor", &gate_factor, 0.0, 10.0,
          "neighbour gate max(min_gate, gate_factor * range)");
  v.field("min_gate", &min_gate, 0.0, 10.0, "[m] smallest neighbour gate");
  v.field("min_neighbors", &min_neighbors, 3, 10000, "fewer gated neighbours: no normal");
  v.field("min_planarity", &min_planarity, 1.0, 1e6,
          "middle / smallest eigenvalue below this: no normal");
  v.field("min_out_of_plane", &min_out_of_plane, 0.0, 1.0,
          "[m] neighbour spread out of the scan plane below this: no normal");
  v.field("max_residual", &max_residual, 0.0, 10.0,
          "[m] RMS distance of the neighbours from their plane above this (a step; at 1 m, see "
          "max_residual_far): no normal; 0 = off");
  v.field("max_residual_far", &max_residual_far, 0.0, 10.0,
          "[m] max_residual at >= 4 m, linear from max_residual at 1 m; 0 = max_residual");
  v.field("max_crease_deg", &max_crease_deg, 0.0, 90.0,
          "[deg] a half-window's plane (one side of the point along or across lines) off the "
          "window's by more than this (a step): no normal; 0 = off");
}

bool NormalConfig::validate(std::string* why) const {
  auto fail = [why](const char* msg) {
    if (why) *why = msg;
    return false;
  };
  if (half_window_beams < 0 || half_window_beams > 32)
    return fail("normals.half_window_beams must be in [0, 32]");
  if (half_window_scans < 0 || half_window_scans > 32)
    return fail("normals.half_window_scans must be in [0, 32]");
  if (half_window_beams == 0 && half_window_scans == 0)
    return fail("normals: the window needs at least one of half_window_beams/scans > 0");
  if (scan_stride < 0 || scan_stride > 256) return fail("normals.scan_stride must be in [0, 256]");
  if (max_scan_stride < 1 || max_scan_stride > 256)
    return fail("normals.max_scan_stride must be in [1, 256]");
  if (!(gate_factor > 0.0) || !std::isfinite(gate_factor))
    return fail("normals.gate_factor must be > 0");
  if (!(min_gate >= 0.0) || !std::isfinite(min_gate)) return fail("normals.min_gate must be >= 0");
  if (min_neighbors < 3) return fail("normals.min_neighbors must be >= 3");
  if (!(min_planarity >= 1.0) || !std::isfinite(min_planarity))
    return fail("normals.min_planarity must be >= 1");
  if (!(min_out_of_plane >= 0.0) || !std::isfinite(min_out_of_plane))
    return fail("normals.min_out_of_plane must be >= 0");
  if (!(max_residual >= 0.0) || !std::isfinite(max_residual))
    return fail("normals.max_residual must be >= 0");
  if (!(max_residual_far >= 0.0) || !std::isfinite(max_residual_far))
    return fail("normals.max_residual_far must be >= 0");
  if (!(max_crease_deg >= 0.0 && max_crease_deg <= 90.0))
    return fail("normals.max_crease_deg must be in [0, 90]");
  return true;
}

namespace {

// Smallest eigenpair of a symmetric 3x3 covariance without trigonometry (the closed-form
// solver's acos/atan2/sincos were half the cost of a sweep): the adjugate adj(C) has the
// eigenvalues l1*l2 >= l0*l2 >= l0*l1 on the same eigenvectors, so power iteration on it
// converges to the normal at the rate l0/l1 (tiny for a surface patch; fits with
// l1 < min_planarity * l0 are refused anyway). Returns ascending eigenvalues.
bool smallestEigen(const Eigen::Matrix3d& c, Eigen::Vector3d* eigenvalues,
                   Eigen::Vector3d* normal) {
  Eigen::Matrix3d adj;
  adj(0, 0) = c(1, 1) * c(2, 2) - c(1, 2) * c(1, 2);
  adj(1, 1) = c(0, 0) * c(2, 2) - c(0, 2) * c(0, 2);
  adj(2, 2) = c(0, 0) * c(1, 1) - c(0, 1) * c(0, 1);
  adj(0, 1) = adj(1, 0) = c(0, 2) * c(1, 2) - c(0, 1) * c(2, 2);
  adj(0, 2) = adj(2, 0) = c(0, 1) * c(1, 2) - c(0, 2) * c(1, 1);
  adj(1, 2) = adj(2, 1) = c(0, 1) * c(0, 2) - c(0, 0) * c(1, 2);
  // Start from the adjugate's longest column: already the normal for an exact plane.
  int k = 0;
  double best = adj.col(0).squaredNorm();
  for (int j = 1; j < 3; ++j) {
    const double n2 = adj.col(j).squaredNorm();
    if (n2 > best) best = n2, k = j;
  }
  if (!(best > 0.0) || !std::isfinite(best)) return false;
  Eigen::Vector3d v = adj.col(k) / std::sqrt(best);
  for (int it = 0; it < 4; ++it) {
    const Eigen::Vector3d w = adj * v;
    const double n = w.norm();
    if (!(n > 0.0)) break;
    v = w / n;
  }
  const double l0 = v.dot(c * v);
  const double tr = c.trace(), minors = adj.trace();
  const double s = tr - l0, p = minors - l0 * s;  // l1 + l2, l1 * l2
  const double d = std::sqrt(std::max(0.25 * s * s - p, 0.0));
  *eigenvalues = Eigen::Vector3d(l0, 0.5 * s - d, 0.5 * s + d);
  *normal = v;
  return true;
}

// Sums of a set of neighbours' offsets from the point (count, first and second moments).
struct Moments {
  float n = 0, sx = 0, sy = 0, sz = 0, sxx = 0, sxy = 0, sxz = 0, syy = 0, syz = 0, szz = 0;
  Moments minus(const Moments& o) const {
    Moments d;
    d.n = n - o.n, d.sx = sx - o.sx, d.sy = sy - o.sy, d.sz = sz - o.sz;
    d.sxx = sxx - o.sxx, d.sxy = sxy - o.sxy, d.sxz = sxz - o.sxz;
    d.syy = syy - o.syy, d.syz = syz - o.syz, d.szz = szz - o.szz;
    return d;
  }
  Eigen::Matrix3d covariance() const {
    const double inv = 1.0 / n;
    const double mx = sx * inv, my = sy * inv, mz = sz * inv;
    Eigen::Matrix3d c;
    c(0, 0) = sxx * inv - mx * mx, c(1, 1) = syy * inv - my * my, c(2, 2) = szz * inv - mz * mz;
    c(0, 1) = c(1, 0) = sxy * inv - mx * my;
    c(0, 2) = c(2, 0) = sxz * inv - mx * mz;
    c(1, 2) = c(2, 1) = syz * inv - my * mz;
    return c;
  }
};

constexpr int kMaxHalfWindow = 32;  // validate() bounds half_window_beams / _scans

// Moments per window column, one array per sum so the window loop stays vectorizable.
struct ColumnMoments {
  static constexpr int kSize = 2 * kMaxHalfWindow + 1;
  float n[kSize], sx[kSize], sy[kSize], sz[kSize], sxx[kSize], sxy[kSize], sxz[kSize];
  float syy[kSize], syz[kSize], szz[kSize];
  void clear(int count) {
    for (float* a : {n, sx, sy, sz, sxx, sxy, sxz, syy, syz, szz}) std::fill(a, a + count, 0.f);
  }
  void addTo(int k, Moments* m) const {
    m->n += n[k], m->sx += sx[k], m->sy += sy[k], m->sz += sz[k];
    m->sxx += sxx[k], m->sxy += sxy[k], m->sxz += sxz[k];
    m->syy += syy[k], m->syz += syz[k], m->szz += szz[k];
  }
};

// True if the plane of the half-window `m` is more than acos(min_cos) off `normal`. A half
// too small or too degenerate for a plane of its own says nothing and passes.
bool halfOffPlane(const Moments& m, const Eigen::Vector3d& normal, double min_planarity,
                  double min_cos) {
  if (m.n < 4.f) return false;
  Eigen::Vector3d ev, n;
  if (!smallestEigen(m.covariance(), &ev, &n)) return false;
  if (!(ev(1) > min_planarity * std::max(ev(0), 0.0)) || !(ev(1) > 0.0)) return false;
  return std::fabs(n.dot(normal)) < min_cos;
}

}  // namespace

int autoScanStride(const Sweep& sweep, int max_scan_stride) {
  const uint32_t S = sweep.scans, B = sweep.beams;
  if (S < 2 || B < 2) return 1;
  // About 4000 samples are plenty for a median and keep this O(1) per sweep.
  const size_t total = static_cast<size_t>(S - 1) * (B - 1);
  const size_t step = std::max<size_t>(1, total / 4000);
  std::vector<float> ratios;
  ratios.reserve(total / step + 1);
  for (size_t k = 0; k < total; k += step) {
    const uint32_t s = static_cast<uint32_t>(k / (B - 1));
    const uint32_t b = static_cast<uint32_t>(k % (B - 1));
    const SweepPoint& p = sweep.at(s, b);
    const SweepPoint& pb = sweep.at(s, b + 1);
    const SweepPoint& ps = sweep.at(s + 1, b);
    if (!p.valid() || !pb.valid() || !ps.valid()) continue;
    const float db = std::hypot(std::hypot(pb.x - p.x, pb.y - p.y), pb.z - p.z);
    const float ds = std::hypot(std::hypot(ps.x - p.x, ps.y - p.y), ps.z - p.z);
    ratios.push_back(ds > 1e-6f ? db / ds : std::numeric_limits<float>::infinity());
  }
  if (ratios.empty()) return 1;
  auto mid = ratios.begin() + ratios.size() / 2;
  std::nth_element(ratios.begin(), mid, ratios.end());
  const float r = *mid;
  if (!(r < static_cast<float>(max_scan_stride))) return max_scan_stride;
  return std::max(1, static_cast<int>(std::lround(r)));
}

void estimateNormals(const Sweep& sweep, const std::vector<Eigen::Vector3f>& scan_origins,
                     const std::vector<Eigen::Vector3f>& scan_axes, const NormalConfig& config,
                     std::vector<Eigen::Vector3f>* normals, NormalStats* stats) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const int S = static_cast<int>(sweep.scans), B = static_cast<int>(sweep.beams);
  normals->assign(sweep.points.size(), Eigen::Vector3f::Constant(nan));
  if (sweep.points.size() != static_cast<size_t>(S) * B) return;
  const int stride =
      config.scan_stride > 0 ? config.scan_stride : autoScanStride(sweep, config.max_scan_stride);
  if (stats) stats->scan_stride_used = stride;
  const int kb = config.half_window_beams, ks = config.half_window_scans;
  const float gate_factor = static_cast<float>(config.gate_factor);
  const float min_gate = static_cast<float>(config.min_gate);
  const bool have_origins = scan_origins.size() == static_cast<size_t>(S);
  const bool have_axes = scan_axes.size() == static_cast<size_t>(S);
  const double out_of_plane2 = config.min_out_of_plane * config.min_out_of_plane;
  const double max_residual2 = config.max_residual * config.max_residual;
  const bool crease = config.max_crease_deg > 0.0;
  const double min_crease_cos = std::cos(config.max_crease_deg * M_PI / 180.0);
  ColumnMoments cols;

  // Packed coordinates (NaN = invalid): the window loop reads 12 of SweepPoint's 32 bytes.
  const size_t N = sweep.points.size();
  std::vector<float> xs(N), ys(N), zs(N);
  for (size_t i = 0; i < N; ++i) {
    const SweepPoint& p = sweep.points[i];
    xs[i] = p.x;
    ys[i] = p.y;
    zs[i] = p.z;
  }
  // The crease test's extra sums are compiled out of the default path (a template flag).
  auto estimate = [&](auto crease_flag) {
    constexpr bool kCrease = decltype(crease_flag)::value;
    for (int s = 0; s < S; ++s) {
      const int s_lo = std::max(0, s - ks * stride), s_hi = std::min(S - 1, s + ks * stride);
      // Step from s so the window stays aligned on the stride grid around the point.
      const int s_first = s - ((s - s_lo) / stride) * stride;
      for (int b = 0; b < B; ++b) {
        const size_t i = static_cast<size_t>(s) * B + b;
        const SweepPoint& p = sweep.points[i];
        if (!p.valid()) continue;
        const float px = xs[i], py = ys[i], pz = zs[i];
        const float gate = std::max(min_gate, gate_factor * p.range);
        const float gate2 = gate * gate;
        const int b_lo = std::max(0, b - kb), b_hi = std::min(B - 1, b + kb);
        // Moments relative to p: small numbers, so float accumulation is exact enough.
        // Branch-free so the compiler can vectorize; the comparison is false for NaN.
        // With the crease test, also per window column (cols) and per line (rows' partials).
        float n = 0, sx = 0, sy = 0, sz = 0, sxx = 0, sxy = 0, sxz = 0, syy = 0, syz = 0, szz = 0;
        if constexpr (kCrease) cols.clear(b_hi - b_lo + 1);
        Moments lines_before_s, lines_upto_s, all_lines;  // cumulative over the window's lines
        for (int s2 = s_first; s2 <= s_hi; s2 += stride) {
          const size_t row = static_cast<size_t>(s2) * B;
          const float* rx = &xs[row];
          const float* ry = &ys[row];
          const float* rz = &zs[row];
          for (int b2 = b_lo; b2 <= b_hi; ++b2) {
            const float ex = rx[b2] - px, ey = ry[b2] - py, ez = rz[b2] - pz;
            const bool in = ex * ex + ey * ey + ez * ez <= gate2;
            const float dx = in ? ex : 0.f, dy = in ? ey : 0.f, dz = in ? ez : 0.f;
            n += in ? 1.f : 0.f;
            sx += dx, sy += dy, sz += dz;
            sxx += dx * dx, sxy += dx * dy, sxz += dx * dz;
            syy += dy * dy, syz += dy * dz, szz += dz * dz;
            if constexpr (kCrease) {
              const int k = b2 - b_lo;
              cols.n[k] += in ? 1.f : 0.f;
              cols.sx[k] += dx, cols.sy[k] += dy, cols.sz[k] += dz;
              cols.sxx[k] += dx * dx, cols.sxy[k] += dx * dy, cols.sxz[k] += dx * dz;
              cols.syy[k] += dy * dy, cols.syz[k] += dy * dz, cols.szz[k] += dz * dz;
            }
          }
          if constexpr (kCrease) {
            const Moments so_far{n, sx, sy, sz, sxx, sxy, sxz, syy, syz, szz};
            if (s2 < s) lines_before_s = so_far;
            if (s2 == s) lines_upto_s = so_far;
            all_lines = so_far;
          }
        }
        if (n < static_cast<float>(config.min_neighbors)) {
          if (stats) ++stats->few_neighbors;
          continue;
        }
        const Eigen::Matrix3d cov =
            Moments{n, sx, sy, sz, sxx, sxy, sxz, syy, syz, szz}.covariance();
        Eigen::Vector3d ev, normal_d;
        if (!smallestEigen(cov, &ev, &normal_d)) {
          if (stats) ++stats->degenerate;
          continue;
        }
        if (!(ev(1) > config.min_planarity * std::max(ev(0), 0.0)) || !(ev(1) > 0.0)) {
          if (stats) ++stats->degenerate;
          continue;
        }
        // ev(0): variance of the neighbours along the normal = mean squared plane residual.
        double limit2 = max_residual2;
        if (config.max_residual_far > 0.0) {
          const double f = std::min(std::max((p.range - 1.0) / 3.0, 0.0), 1.0);
          const double limit =
              config.max_residual + f * (config.max_residual_far - config.max_residual);
          limit2 = limit * limit;
        }
        if (config.max_residual > 0.0 && !(ev(0) <= limit2)) {
          if (stats) ++stats->rough;
          continue;
        }
        if (have_axes && config.min_out_of_plane > 0.0) {
          const Eigen::Vector3d z = scan_axes[s].cast<double>();
          if (!(z.dot(cov * z) >= out_of_plane2)) {
            if (stats) ++stats->in_scan_plane;
            continue;
          }
        }
        if constexpr (kCrease) {
          // Halves along the line: columns <= b and >= b; across lines: lines <= s and >= s.
          // A half needs a column (line) besides the point's own: one column of points is a
          // curve, and its "plane" is any plane through it.
          Moments left, right;
          bool left_wide = false, right_wide = false;
          for (int b2 = b_lo; b2 <= b_hi; ++b2) {
            const int k = b2 - b_lo;
            if (b2 <= b) cols.addTo(k, &left);
            if (b2 >= b) cols.addTo(k, &right);
            if (b2 < b && cols.n[k] > 0.f) left_wide = true;
            if (b2 > b && cols.n[k] > 0.f) right_wide = true;
          }
          const Moments lines_from_s = all_lines.minus(lines_before_s);
          const bool before_wide = lines_before_s.n > 0.f;
          const bool after_wide = all_lines.n > lines_upto_s.n;
          const double mp = config.min_planarity;
          if ((left_wide && halfOffPlane(left, normal_d, mp, min_crease_cos)) ||
              (right_wide && halfOffPlane(right, normal_d, mp, min_crease_cos)) ||
              (before_wide && halfOffPlane(lines_upto_s, normal_d, mp, min_crease_cos)) ||
              (after_wide && halfOffPlane(lines_from_s, normal_d, mp, min_crease_cos))) {
            if (stats) ++stats->creased;
            continue;
          }
        }
        Eigen::Vector3f normal = normal_d.cast<float>();
        const float len = normal.norm();
        if (!(len > 0.5f)) {
          if (stats) ++stats->degenerate;
          continue;
        }
        normal /= len;
        if (have_origins) {
          const Eigen::Vector3f to_sensor = scan_origins[s] - Eigen::Vector3f(px, py, pz);
          if (normal.dot(to_sensor) < 0.f) normal = -normal;
        }
        (*normals)[i] = normal;
        if (stats) ++stats->estimated;
      }
    }
  };
  if (crease)
    estimate(std::true_type());
  else
    estimate(std::false_type());
}

void computeIncidence(const std::vector<Eigen::Vector3f>& scan_origins,
                      const std::vector<Eigen::Vector3f>& normals, Sweep* sweep) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const uint32_t S = sweep->scans, B = sweep->beams;
  const bool ok = scan_origins.size() == S && normals.size() == sweep->points.size() &&
                  sweep->points.size() == static_cast<size_t>(S) * B;
  for (uint32_t s = 0; s < S; ++s) {
    for (uint32_t b = 0; b < B; ++b) {
      const size_t i = static_cast<size_t>(s) * B + b;
      SweepPoint& p = sweep->points[i];
      p.incidence = nan;
      if (!ok || !p.valid()) continue;
      const Eigen::Vector3f& n = normals[i];
      if (!(n.x() == n.x())) continue;
      const Eigen::Vector3f beam = Eigen::Vector3f(p.x, p.y, p.z) - scan_origins[s];
      const float len = beam.norm();
      if (!(len > 0.f)) continue;
      const float c = std::min(1.f, std::fabs(beam.dot(n)) / len);
      p.incidence = std::acos(c);
    }
  }
}

}  // namespace vegetation_nav
