#include "vegetation_nav/core/planning/cost_grid.hpp"

#include <algorithm>

namespace vegetation_nav {
namespace planning {

namespace {
constexpr int kMaxSide = 1 << 15;
}

CostGrid::CostGrid(double ox, double oy, double res, int w, int h, float fill)
    : origin_x(ox), origin_y(oy), resolution(res), width(w), height(h) {
  cost.assign(static_cast<size_t>(std::max(w, 0)) * static_cast<size_t>(std::max(h, 0)), fill);
}

bool CostGrid::cellOf(double x, double y, int* ix, int* iy) const {
  if (!(resolution > 0) || !std::isfinite(x) || !std::isfinite(y)) return false;
  const double u = (x - origin_x) / resolution, v = (y - origin_y) / resolution;
  if (!(u >= 0 && v >= 0 && u < width && v < height)) return false;
  *ix = std::min(width - 1, static_cast<int>(u));
  *iy = std::min(height - 1, static_cast<int>(v));
  return true;
}

bool CostGrid::inside(double x, double y) const {
  int ix, iy;
  return cellOf(x, y, &ix, &iy);
}

bool CostGrid::validate(std::string* why) const {
  auto bad = [&](const std::string& w) {
    if (why) *why = "cost grid: " + w;
    return false;
  };
  if (!std::isfinite(origin_x) || !std::isfinite(origin_y)) return bad("origin must be finite");
  if (!(resolution > 0 && std::isfinite(resolution))) return bad("resolution must be > 0");
  if (width <= 0 || height <= 0 || width >= kMaxSide || height >= kMaxSide)
    return bad("width and height must be in [1, 32767], got " + std::to_string(width) + " x " +
               std::to_string(height));
  if (cost.size() != static_cast<size_t>(width) * static_cast<size_t>(height))
    return bad("has " + std::to_string(cost.size()) + " values for " + std::to_string(width) +
               " x " + std::to_string(height) + " cells");
  for (size_t i = 0; i < cost.size(); ++i) {
    const float c = cost[i];
    if (isLethal(c) || isUnknown(c)) continue;
    if (c > 1.0f)
      return bad("cell " + std::to_string(i) + " has cost " + std::to_string(c) +
                 " (valid: [0, 1], kUnknown, kLethal)");
  }
  return true;
}

CostGrid CostGrid::extendedTo(double min_x, double min_y, double max_x, double max_y,
                             float fill) const {
  if (!(std::isfinite(min_x) && std::isfinite(min_y) && std::isfinite(max_x) &&
        std::isfinite(max_y)) ||
      !(resolution > 0) || min_x > max_x || min_y > max_y)
    return *this;
  // cells below/left of the origin to add, and the new sizes (whole cells on the lattice)
  const int add_x0 = std::max(0, static_cast<int>(std::ceil((origin_x - min_x) / resolution - 1e-9)));
  const int add_y0 = std::max(0, static_cast<int>(std::ceil((origin_y - min_y) / resolution - 1e-9)));
  const int add_x1 = std::max(0, static_cast<int>(std::ceil((max_x - maxX()) / resolution - 1e-9)));
  const int add_y1 = std::max(0, static_cast<int>(std::ceil((max_y - maxY()) / resolution - 1e-9)));
  if (add_x0 + add_y0 + add_x1 + add_y1 == 0) return *this;
  CostGrid out(origin_x - add_x0 * resolution, origin_y - add_y0 * resolution, resolution,
               width + add_x0 + add_x1, height + add_y0 + add_y1, fill);
  for (int iy = 0; iy < height; ++iy)
    std::copy(cost.begin() + index(0, iy), cost.begin() + index(0, iy) + width,
              out.cost.begin() + out.index(add_x0, iy + add_y0));
  return out;
}

bool CostGrid::fromOccupancy(double ox, double oy, double res, int w, int h,
                             const std::vector<int8_t>& data, CostGrid* out, std::string* why,
                             int full_cost_value, int lethal_value) {
  auto bad = [&](const std::string& m) {
    if (why) *why = "occupancy grid: " + m;
    return false;
  };
  if (lethal_value < 1 || lethal_value > 127) return bad("lethal_value must be 1..127");
  if (full_cost_value < 1 || full_cost_value > lethal_value)
    return bad("full_cost_value must be in [1, lethal_value]");
  if (w <= 0 || h <= 0 || w >= kMaxSide || h >= kMaxSide) return bad("bad width / height");
  if (data.size() != static_cast<size_t>(w) * static_cast<size_t>(h))
    return bad("has " + std::to_string(data.size()) + " values for " + std::to_string(w) + " x " +
               std::to_string(h) + " cells");
  CostGrid g(ox, oy, res, w, h, kUnknown);
  const float scale = 1.0f / static_cast<float>(full_cost_value);
  for (size_t i = 0; i < data.size(); ++i) {
    const int v = data[i];
    if (v < 0)
      g.cost[i] = kUnknown;
    else if (v >= lethal_value)
      g.cost[i] = kLethal;
    else
      g.cost[i] = std::min(1.0f, static_cast<float>(v) * scale);
  }
  std::string w2;
  if (!g.validate(&w2)) return bad(w2);
  *out = std::move(g);
  return true;
}

}  // namespace planning
}  // namespace vegetation_nav
