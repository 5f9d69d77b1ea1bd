#include "vegetation_nav/core/planning/grid_planner.hpp"

#include <cmath>
#include <limits>
#include <queue>
#include <stdexcept>
#include <utility>

namespace vegetation_nav {
namespace planning {

bool GridPlannerConfig::validate(std::string* why) const {
  if (connectivity != 8 && connectivity != 16) {
    if (why) *why = "grid planner: connectivity must be 8 or 16";
    return false;
  }
  if (!(heuristic_weight >= 1.0 && heuristic_weight <= 10.0)) {
    if (why) *why = "grid planner: heuristic_weight must be in [1, 10]";
    return false;
  }
  return true;
}

GridPlanner::GridPlanner(const GridPlannerConfig& config) : config_(config) {
  std::string why;
  if (!config.validate(&why)) throw std::invalid_argument(why);
}

namespace {
struct Move {
  int dx, dy;
  double len;  // [cells]
  int kind;    // 0 straight, 1 diagonal, 2 knight (exact segment cost)
};

std::vector<Move> moves(int connectivity) {
  std::vector<Move> m;
  const double r2 = std::sqrt(2.0), r5 = std::sqrt(5.0);
  for (int dy = -2; dy <= 2; ++dy) {
    for (int dx = -2; dx <= 2; ++dx) {
      const int ax = std::abs(dx), ay = std::abs(dy);
      if (ax + ay == 1) m.push_back({dx, dy, 1.0, 0});
      if (ax == 1 && ay == 1) m.push_back({dx, dy, r2, 1});
      if (connectivity == 16 && ((ax == 1 && ay == 2) || (ax == 2 && ay == 1)))
        m.push_back({dx, dy, r5, 2});
    }
  }
  return m;
}
}  // namespace

GridPlanResult GridPlanner::plan(const CostField& f, const Eigen::Vector2d& start,
                                 const Eigen::Vector2d& goal) const {
  GridPlanResult r;
  int sx, sy, gx, gy;
  if (!f.cellOf(start.x(), start.y(), &sx, &sy) || f.blocked(sx, sy)) {
    r.message = "start is not a valid state";
    return r;
  }
  if (!f.cellOf(goal.x(), goal.y(), &gx, &gy) || f.blocked(gx, gy)) {
    r.message = "goal is not a valid state";
    return r;
  }
  if (f.component(sx, sy) != f.component(gx, gy)) {
    r.message = "goal is not connected to the start";
    return r;
  }
  if (sx == gx && sy == gy) {
    r.found = true;
    r.path = {start, goal};
    r.cost = f.pathCost(r.path).cost;
    return r;
  }
  const double res = f.resolution();
  const int w = f.width(), h = f.height();
  const size_t n = static_cast<size_t>(w) * h;
  const std::vector<Move> mv = moves(config_.connectivity);
  const bool octile = config_.connectivity == 8;
  const double hw = config_.heuristic_weight;
  auto heur = [&](int x, int y) {
    const double dx = std::abs(x - gx), dy = std::abs(y - gy);
    const double d = octile ? (std::max(dx, dy) + (std::sqrt(2.0) - 1.0) * std::min(dx, dy))
                            : std::sqrt(dx * dx + dy * dy);
    return hw * d * res;
  };
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> g(n, kInf);
  std::vector<int32_t> parent(n, -1);
  std::vector<uint8_t> closed(n, 0);
  using Item = std::pair<double, int32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  const size_t s = f.index(sx, sy), goal_i = f.index(gx, gy);
  g[s] = 0.0;
  open.emplace(heur(sx, sy), static_cast<int32_t>(s));
  while (!open.empty()) {
    const int32_t c = open.top().second;
    open.pop();
    if (closed[c]) continue;
    closed[c] = 1;
    ++r.expanded;
    if (static_cast<size_t>(c) == goal_i) break;
    const int cx = c % w, cy = c / w;
    const double rc = f.rate(cx, cy);
    for (const Move& m : mv) {
      const int nx = cx + m.dx, ny = cy + m.dy;
      if (!f.insideCell(nx, ny)) continue;
      const size_t j = f.index(nx, ny);
      if (closed[j] || f.blocked(nx, ny)) continue;
      double step;
      if (m.kind == 0) {
        step = 0.5 * res * (2.0 + rc + f.rate(nx, ny));
      } else if (m.kind == 1) {
        if (f.blocked(cx + m.dx, cy) || f.blocked(cx, cy + m.dy)) continue;
        step = 0.5 * m.len * res * (2.0 + rc + f.rate(nx, ny));
      } else {
        step = f.segmentJ(f.cellCenter(cx, cy), f.cellCenter(nx, ny));
        if (!std::isfinite(step)) continue;
      }
      const double ng = g[c] + step;
      if (ng < g[j]) {
        g[j] = ng;
        parent[j] = c;
        open.emplace(ng + heur(nx, ny), static_cast<int32_t>(j));
      }
    }
  }
  if (!closed[goal_i]) {
    r.message = "no path found";
    return r;
  }
  std::vector<int32_t> cells;
  for (int32_t c = static_cast<int32_t>(goal_i); c >= 0; c = parent[c]) cells.push_back(c);
  std::vector<Eigen::Vector2d> p{start};
  int pdx = 0, pdy = 0;
  for (size_t k = cells.size(); k-- > 0;) {
    const int cx = cells[k] % w, cy = cells[k] / w;
    const Eigen::Vector2d c = f.cellCenter(cx, cy);
    if (k + 1 < cells.size()) {
      const int px = cells[k + 1] % w, py = cells[k + 1] / w;
      const int dx = cx - px, dy = cy - py;
      // a straight run continues: the previous centre is not a corner, drop it
      if (dx == pdx && dy == pdy && p.size() >= 2) p.back() = c;
      else p.push_back(c);
      pdx = dx;
      pdy = dy;
    } else {
      p.push_back(c);
    }
  }
  p.push_back(goal);
  r.found = true;
  r.path = std::move(p);
  r.cost = f.pathCost(r.path).cost;
  return r;
}

}  // namespace planning
}  // namespace vegetation_nav
