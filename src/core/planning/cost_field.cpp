#include "vegetation_nav/core/planning/cost_field.hpp"

#include <deque>
#include <random>
#include <stdexcept>

namespace vegetation_nav {
namespace planning {

void CostModelConfig::visit(ConfigVisitor& v) {
  v.field("vegetation_weight", &vegetation_weight, 0.0, 1e6,
          "extra cost per metre on vegetation cost 1, in metres (10: 1 m of lawn = 11 m of street)");
  v.field("unknown_cost", &unknown_cost, 0.0, 1e6,
          "extra cost per metre over unknown cells (small = optimistic exploration; < vegetation_weight)");
  v.field("robot_radius_m", &robot_radius_m, 0.0, 10.0, "[m] lethal cells are grown by this radius");
  v.field("vegetation_inflation_m", &vegetation_inflation_m, 0.0, 10.0,
          "[m] vegetation cost max-filtered over this radius (0 = off)");
  v.field("unknown_vegetation_reach_m", &unknown_vegetation_reach_m, 0.0, 10.0,
          "[m] unknown cells this close to known vegetation cost as much as it (0 = off)");
}

void SimplifyConfig::visit(ConfigVisitor& v) {
  v.field("random_shortcuts", &random_shortcuts, 0, 1000000,
          "shortcut attempts between random points of the path");
  v.field("max_failures", &max_failures, 0, 1000000,
          "stop after this many consecutive attempts without gain");
  std::size_t s = seed;
  v.field("seed", &s, 0, std::numeric_limits<std::size_t>::max(),
          "seed of the (deterministic) shortcut attempts");
  seed = s;
}

bool CostModelConfig::validate(std::string* why) const {
  auto bad = [&](const std::string& w) {
    if (why) *why = "cost model: " + w;
    return false;
  };
  if (!(vegetation_weight >= 0 && vegetation_weight < 1e6))
    return bad("vegetation_weight must be in [0, 1e6)");
  if (!(unknown_cost >= 0 && unknown_cost < 1e6)) return bad("unknown_cost must be in [0, 1e6)");
  if (!(robot_radius_m >= 0 && robot_radius_m <= 10)) return bad("robot_radius_m in [0, 10]");
  if (!(vegetation_inflation_m >= 0 && vegetation_inflation_m <= 10))
    return bad("vegetation_inflation_m in [0, 10]");
  if (!(unknown_vegetation_reach_m >= 0 && unknown_vegetation_reach_m <= 10))
    return bad("unknown_vegetation_reach_m in [0, 10]");
  return true;
}

namespace {
// Cell offsets of a disk of radius r [cells] (centre-to-centre distance <= r).
std::vector<std::pair<int, int>> disk(double r) {
  std::vector<std::pair<int, int>> d;
  const int n = static_cast<int>(std::floor(r + 1e-9));
  for (int dy = -n; dy <= n; ++dy)
    for (int dx = -n; dx <= n; ++dx)
      if (dx * dx + dy * dy <= r * r + 1e-9) d.emplace_back(dx, dy);
  return d;
}
// out[i] = max of in[j], |j - i| <= k, over n non-negative values `stride` apart. Padded
// with zeros (neutral for them) every window is 2k + 1 long; blocks of that length carry prefix
// and suffix maxima, and a window spans at most two blocks.
void slidingMax(const float* in, int stride, int n, int k, float* out) {
  if (n <= 0) return;
  const int b = 2 * k + 1, m = n + 2 * k;
  std::vector<float> pad(m, 0.f), pre(m), suf(m);
  for (int i = 0; i < n; ++i) pad[i + k] = in[i * stride];
  for (int i = 0; i < m; ++i) pre[i] = (i % b == 0) ? pad[i] : std::max(pre[i - 1], pad[i]);
  for (int i = m - 1; i >= 0; --i)
    suf[i] = (i == m - 1 || (i + 1) % b == 0) ? pad[i] : std::max(suf[i + 1], pad[i]);
  for (int i = 0; i < n; ++i) out[i * stride] = std::max(suf[i], pre[i + 2 * k]);
}
}  // namespace

CostField::CostField(const CostGrid& grid, const CostModelConfig& config) : config_(config) {
  std::string why;
  if (!config.validate(&why)) throw std::invalid_argument(why);
  if (!grid.validate(&why)) throw std::invalid_argument(why);
  ox_ = grid.origin_x;
  oy_ = grid.origin_y;
  res_ = grid.resolution;
  w_ = grid.width;
  h_ = grid.height;
  const size_t n = grid.cost.size();
  kind_.assign(n, kKnownKind);
  blocked_.assign(n, 0);
  veg_.assign(n, 0.f);
  std::vector<float> raw(n, 0.f);
  for (size_t i = 0; i < n; ++i) {
    const float c = grid.cost[i];
    if (CostGrid::isLethal(c))
      kind_[i] = kLethalKind;
    else if (CostGrid::isUnknown(c))
      kind_[i] = kUnknownKind;
    else
      raw[i] = c;
  }
  // Obstacles grown by the robot radius: stamp a disk around every lethal cell on the border
  // of an obstacle (interior cells add nothing).
  const auto rdisk = disk(config.robot_radius_m / res_);
  for (int iy = 0; iy < h_; ++iy) {
    for (int ix = 0; ix < w_; ++ix) {
      const size_t i = index(ix, iy);
      if (kind_[i] != kLethalKind) continue;
      blocked_[i] = 1;
      bool border = false;
      for (const auto& o : {std::make_pair(1, 0), std::make_pair(-1, 0), std::make_pair(0, 1),
                            std::make_pair(0, -1)}) {
        const int jx = ix + o.first, jy = iy + o.second;
        if (insideCell(jx, jy) && kind_[index(jx, jy)] != kLethalKind) border = true;
      }
      if (!border) continue;
      for (const auto& o : rdisk) {
        const int jx = ix + o.first, jy = iy + o.second;
        if (insideCell(jx, jy)) blocked_[index(jx, jy)] = 1;
      }
    }
  }
  // Vegetation cost max-filtered over the footprint (known cells only carry vegetation).
  if (config.vegetation_inflation_m > 0) {
    const auto vdisk = disk(config.vegetation_inflation_m / res_);
    for (int iy = 0; iy < h_; ++iy) {
      for (int ix = 0; ix < w_; ++ix) {
        float m = 0.f;
        for (const auto& o : vdisk) {
          const int jx = ix + o.first, jy = iy + o.second;
          if (insideCell(jx, jy)) m = std::max(m, raw[index(jx, jy)]);
        }
        veg_[index(ix, iy)] = m;
      }
    }
  } else {
    veg_ = raw;
  }
  // Known vegetation extrapolated into the unknown: a separable square max filter of the raw
  // known costs (van Herk / Gil-Werman: O(cells), whatever the reach), kept on unknown cells
  // only, so a known street keeps its own cost.
  if (config.unknown_vegetation_reach_m > 0) {
    const int k = static_cast<int>(std::floor(config.unknown_vegetation_reach_m / res_ + 1e-9));
    std::vector<float> rows(n, 0.f), cols(n, 0.f);
    for (int iy = 0; iy < h_; ++iy)
      slidingMax(&raw[index(0, iy)], 1, w_, k, &rows[index(0, iy)]);
    for (int ix = 0; ix < w_; ++ix) slidingMax(&rows[index(ix, 0)], w_, h_, k, &cols[index(ix, 0)]);
    for (size_t i = 0; i < n; ++i)
      if (kind_[i] == kUnknownKind) veg_[i] = std::max(veg_[i], cols[i]);
  }
  const float w = static_cast<float>(config.vegetation_weight);
  const float u = static_cast<float>(config.unknown_cost);
  rate_.assign(n, 0.f);
  for (size_t i = 0; i < n; ++i) {
    if (blocked_[i])
      rate_[i] = std::numeric_limits<float>::infinity();
    else if (kind_[i] == kUnknownKind)
      rate_[i] = std::max(u, w * veg_[i]);
    else
      rate_[i] = w * veg_[i];
  }
  // 4-connected components of the free cells (a straight segment through a corner touches
  // both side cells, so two free cells meeting only at a corner are not connected).
  label_.assign(n, -1);
  int32_t next = 0;
  std::vector<size_t> stack;
  for (size_t s = 0; s < n; ++s) {
    if (blocked_[s] || label_[s] >= 0) continue;
    label_[s] = next;
    stack.assign(1, s);
    while (!stack.empty()) {
      const size_t c = stack.back();
      stack.pop_back();
      const int cx = static_cast<int>(c % w_), cy = static_cast<int>(c / w_);
      const int nx[4] = {cx + 1, cx - 1, cx, cx}, ny[4] = {cy, cy, cy + 1, cy - 1};
      for (int k = 0; k < 4; ++k) {
        if (!insideCell(nx[k], ny[k])) continue;
        const size_t j = index(nx[k], ny[k]);
        if (blocked_[j] || label_[j] >= 0) continue;
        label_[j] = next;
        stack.push_back(j);
      }
    }
    ++next;
  }
}

bool CostField::cellOf(double x, double y, int* ix, int* iy) const {
  if (!std::isfinite(x) || !std::isfinite(y)) return false;
  const double u = (x - ox_) / res_, v = (y - oy_) / res_;
  if (!(u >= 0 && v >= 0 && u < w_ && v < h_)) return false;
  *ix = std::min(w_ - 1, static_cast<int>(u));
  *iy = std::min(h_ - 1, static_cast<int>(v));
  return true;
}

bool CostField::valid(double x, double y) const {
  int ix, iy;
  return cellOf(x, y, &ix, &iy) && !blocked_[index(ix, iy)];
}

bool CostField::segmentValid(const Vec2& a, const Vec2& b) const {
  return traverse(a, b, [&](int ix, int iy, double) { return !blocked_[index(ix, iy)]; });
}

double CostField::segmentJ(const Vec2& a, const Vec2& b) const {
  double j = 0.0;
  const bool ok = traverse(a, b, [&](int ix, int iy, double len) {
    const size_t i = index(ix, iy);
    if (blocked_[i]) return false;
    j += len * (1.0 + rate_[i]);
    return true;
  });
  return ok ? j : std::numeric_limits<double>::infinity();
}

PathCost CostField::segmentCost(const Vec2& a, const Vec2& b) const {
  PathCost c;
  const bool ok = traverse(a, b, [&](int ix, int iy, double len) {
    const size_t i = index(ix, iy);
    if (blocked_[i]) return false;
    c.cost += len * (1.0 + rate_[i]);
    c.length_m += len;
    c.vegetation_m += len * veg_[i];
    if (kind_[i] == kUnknownKind) c.unknown_m += len;
    return true;
  });
  if (!ok) {
    c.valid = false;
    c.cost = std::numeric_limits<double>::infinity();
  }
  return c;
}

PathCost CostField::pathCost(const std::vector<Vec2>& path) const {
  PathCost total;
  if (path.size() == 1 && !valid(path[0].x(), path[0].y())) total.valid = false;
  for (size_t i = 1; i < path.size(); ++i) {
    const PathCost s = segmentCost(path[i - 1], path[i]);
    total.cost += s.cost;
    total.length_m += s.length_m;
    total.vegetation_m += s.vegetation_m;
    total.unknown_m += s.unknown_m;
    total.valid = total.valid && s.valid;
  }
  if (!total.valid) total.cost = std::numeric_limits<double>::infinity();
  return total;
}

// ------------------------------------------------------------------ simplification
namespace {
using Vec2 = Eigen::Vector2d;

// Greedy string pulling: from an anchor, extend the straight segment vertex by vertex as long
// as it stays valid and no more expensive than the piece of path it replaces.
int pullString(const CostField& f, std::vector<Vec2>* path) {
  std::vector<Vec2>& p = *path;
  if (p.size() < 3) return 0;
  std::vector<double> seg(p.size() - 1);
  for (size_t i = 0; i + 1 < p.size(); ++i) seg[i] = f.segmentJ(p[i], p[i + 1]);
  std::vector<Vec2> out{p[0]};
  int removed = 0;
  size_t i = 0;
  while (i + 1 < p.size()) {
    size_t j = i + 1;
    double along = seg[i];
    while (j + 1 < p.size()) {
      const double along_next = along + seg[j];
      const double direct = f.segmentJ(p[i], p[j + 1]);
      if (!(direct <= along_next * (1 + 1e-12))) break;
      along = direct;  // the replaced piece now costs `direct`
      ++j;
      ++removed;
    }
    out.push_back(p[j]);
    i = j;
  }
  p.swap(out);
  return removed;
}
}  // namespace

int simplifyPath(const CostField& f, const SimplifyConfig& config, std::vector<Vec2>* path) {
  std::vector<Vec2>& p = *path;
  if (p.size() < 3) return 0;
  int accepted = 0;
  if (pullString(f, path) > 0) ++accepted;
  std::mt19937_64 rng(config.seed * 0x9E3779B97F4A7C15ull + 7);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  int failures = 0;
  for (int attempt = 0; attempt < config.random_shortcuts && failures < config.max_failures &&
                        p.size() >= 2;
       ++attempt) {
    // arc-length parameterisation of the current path
    std::vector<double> s(p.size(), 0.0), seg(p.size() - 1);
    for (size_t i = 1; i < p.size(); ++i) {
      s[i] = s[i - 1] + (p[i] - p[i - 1]).norm();
      seg[i - 1] = f.segmentJ(p[i - 1], p[i]);
    }
    const double total = s.back();
    if (!(total > 0)) break;
    double s1 = u01(rng) * total, s2 = u01(rng) * total;
    if (s1 > s2) std::swap(s1, s2);
    const size_t a = std::upper_bound(s.begin(), s.end(), s1) - s.begin() - 1;
    const size_t b = std::upper_bound(s.begin(), s.end(), s2) - s.begin() - 1;
    if (a >= p.size() - 1 || b >= p.size() - 1 || a == b) {
      ++failures;
      continue;
    }
    auto at = [&](size_t k, double sk) {
      const double l = s[k + 1] - s[k];
      const double t = l > 0 ? (sk - s[k]) / l : 0.0;
      return Vec2(p[k] + t * (p[k + 1] - p[k]));
    };
    const Vec2 q1 = at(a, s1), q2 = at(b, s2);
    double along = f.segmentJ(q1, p[a + 1]) + f.segmentJ(p[b], q2);
    for (size_t k = a + 1; k < b; ++k) along += seg[k];
    const double direct = f.segmentJ(q1, q2);
    if (!(direct < along - 1e-9 * std::max(1.0, along))) {
      ++failures;
      continue;
    }
    std::vector<Vec2> out(p.begin(), p.begin() + a + 1);
    if ((q1 - p[a]).squaredNorm() > 1e-18) out.push_back(q1);
    if ((q2 - p[b + 1]).squaredNorm() > 1e-18) out.push_back(q2);
    out.insert(out.end(), p.begin() + b + 1, p.end());
    p.swap(out);
    ++accepted;
    failures = 0;
  }
  pullString(f, path);
  return accepted;
}

}  // namespace planning
}  // namespace vegetation_nav
