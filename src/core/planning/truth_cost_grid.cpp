#include "vegetation_nav/core/planning/truth_cost_grid.hpp"

#include <algorithm>
#include <cmath>

namespace vegetation_nav {
namespace planning {

bool TruthCostConfig::validate(std::string* why) const {
  auto bad = [&](const std::string& w) {
    if (why) *why = "truth cost grid: " + w;
    return false;
  };
  if (!std::isfinite(origin_x) || !std::isfinite(origin_y)) return bad("origin must be finite");
  if (!(resolution >= 0.01 && resolution <= 10)) return bad("resolution in [0.01, 10] m");
  if (!(size_x_m >= resolution && size_y_m >= resolution)) return bad("size below one cell");
  if (size_x_m / resolution >= 32767 || size_y_m / resolution >= 32767)
    return bad("more than 32767 cells per side");
  if (samples < 1 || samples > 8) return bad("samples in [1, 8]");
  if (!(min_obstacle_height_m >= 0 && robot_height_m > min_obstacle_height_m))
    return bad("need 0 <= min_obstacle_height_m < robot_height_m");
  return true;
}

namespace {
// Horizontal footprint of a primitive where it intersects the height band [z0, z1] (map z):
// a point test, or empty.
struct Footprint {
  const sim::Primitive* p = nullptr;
  double scale = 0.0;  // cross-section scale of an ellipsoid (1 = equator)
  double c = 1.0, s = 0.0;
  bool empty = true;
  double xmin = 0, xmax = 0, ymin = 0, ymax = 0;  // bounding box
  bool contains(double x, double y) const {
    const double dx = x - p->center.x(), dy = y - p->center.y();
    switch (p->type) {
      case sim::Primitive::Type::Cylinder:
        return dx * dx + dy * dy <= p->half.x() * p->half.x();
      case sim::Primitive::Type::Box: {
        const double u = c * dx + s * dy, v = -s * dx + c * dy;
        return std::abs(u) <= p->half.x() && std::abs(v) <= p->half.y();
      }
      case sim::Primitive::Type::Ellipsoid: {
        const double u = (c * dx + s * dy) / (p->half.x() * scale);
        const double v = (-s * dx + c * dy) / (p->half.y() * scale);
        return u * u + v * v <= 1.0;
      }
    }
    return false;
  }
};

Footprint footprint(const sim::Primitive& p, double z0, double z1) {
  Footprint f;
  f.p = &p;
  f.c = std::cos(p.yaw);
  f.s = std::sin(p.yaw);
  const double lo = p.center.z() - p.half.z(), hi = p.center.z() + p.half.z();
  if (hi < z0 || lo > z1) return f;
  f.scale = 1.0;
  if (p.type == sim::Primitive::Type::Ellipsoid) {
    // widest cross-section inside the band
    const double zc = std::min(std::max(p.center.z(), z0), z1);
    const double t = (zc - p.center.z()) / p.half.z();
    f.scale = std::sqrt(std::max(0.0, 1.0 - t * t));
    if (f.scale <= 0) return f;
  }
  const double r = std::max(p.half.x(), p.half.y()) *
                   (p.type == sim::Primitive::Type::Box ? std::sqrt(2.0) : 1.0);
  f.xmin = p.center.x() - r;
  f.xmax = p.center.x() + r;
  f.ymin = p.center.y() - r;
  f.ymax = p.center.y() + r;
  f.empty = false;
  return f;
}
}  // namespace

bool truthCostGrid(const sim::World& world, const TruthCostConfig& c, CostGrid* out,
                   std::string* why) {
  if (!c.validate(why)) return false;
  const int w = static_cast<int>(std::round(c.size_x_m / c.resolution));
  const int h = static_cast<int>(std::round(c.size_y_m / c.resolution));
  CostGrid g(c.origin_x, c.origin_y, c.resolution, w, h, CostGrid::kUnknown);
  const int k = c.samples;
  const double step = c.resolution / k;
  for (int iy = 0; iy < h; ++iy) {
    for (int ix = 0; ix < w; ++ix) {
      int veg = 0, known = 0;
      for (int sy = 0; sy < k; ++sy) {
        for (int sx = 0; sx < k; ++sx) {
          const double x = c.origin_x + ix * c.resolution + (sx + 0.5) * step;
          const double y = c.origin_y + iy * c.resolution + (sy + 0.5) * step;
          const Material m = world.materialAt(x, y);
          if (m == Material::None) continue;
          ++known;
          if (isVegetation(m)) ++veg;
        }
      }
      if (known > 0) g.at(ix, iy) = static_cast<float>(veg) / static_cast<float>(known);
    }
  }
  for (const sim::Primitive& p : world.primitives()) {
    const double ground = world.supportAt(p.center.x(), p.center.y());
    const Footprint f =
        footprint(p, ground + c.min_obstacle_height_m, ground + c.robot_height_m);
    if (f.empty) continue;
    const int x0 = std::max(0, static_cast<int>(std::floor((f.xmin - c.origin_x) / c.resolution)));
    const int x1 = std::min(w - 1, static_cast<int>(std::floor((f.xmax - c.origin_x) / c.resolution)));
    const int y0 = std::max(0, static_cast<int>(std::floor((f.ymin - c.origin_y) / c.resolution)));
    const int y1 = std::min(h - 1, static_cast<int>(std::floor((f.ymax - c.origin_y) / c.resolution)));
    for (int iy = y0; iy <= y1; ++iy) {
      for (int ix = x0; ix <= x1; ++ix) {
        bool hit = false;
        for (int sy = 0; sy < k && !hit; ++sy)
          for (int sx = 0; sx < k && !hit; ++sx)
            hit = f.contains(c.origin_x + ix * c.resolution + (sx + 0.5) * step,
                             c.origin_y + iy * c.resolution + (sy + 0.5) * step);
        if (hit) g.at(ix, iy) = CostGrid::kLethal;
      }
    }
  }
  *out = std::move(g);
  return true;
}

}  // namespace planning
}  // namespace vegetation_nav
