#include "vegetation_nav/core/traversability/grid_layer.hpp"

#include <algorithm>
#include <cmath>

namespace vegetation_nav {

namespace {

void frame(const TraversabilityGrid& grid, const std::string& frame_id, double stamp,
           GridLayer* out) {
  const uint32_t n = static_cast<uint32_t>(grid.sizeCells());
  out->frame_id = frame_id;
  out->stamp = stamp;
  out->resolution = grid.config().resolution_m;
  out->origin_x = grid.originX();
  out->origin_y = grid.originY();
  out->width = out->height = n;
  out->cells.assign(static_cast<std::size_t>(n) * n, kLayerUnknown);
}

std::size_t cellIndex(const TraversabilityGrid& grid, const TraversabilityCell& c) {
  const int64_t ix = c.gx - grid.originCellX(), iy = c.gy - grid.originCellY();
  return static_cast<std::size_t>(iy * grid.sizeCells() + ix);
}

}  // namespace

bool GridLayer::valid(std::string* why) const {
  auto bad = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(resolution > 0.0 && std::isfinite(resolution))) return bad("resolution must be > 0");
  if (!std::isfinite(origin_x) || !std::isfinite(origin_y)) return bad("origin must be finite");
  if (cells.size() != static_cast<std::size_t>(width) * height)
    return bad("cells.size() " + std::to_string(cells.size()) + " != width * height " +
               std::to_string(static_cast<std::size_t>(width) * height));
  return true;
}

void indexLayer(const TraversabilityGrid& grid, TraversabilityLayer method,
                const std::string& frame_id, double stamp, GridLayer* out) {
  frame(grid, frame_id, stamp, out);
  const bool rel = method == TraversabilityLayer::IndexRel;
  grid.forEachCell([&](const TraversabilityCell& c) {
    const float index = rel ? c.index_rel : c.index_abs;
    if (!(index == index)) return;
    const double occ = std::round(100.0 * (1.0 - std::min(1.f, std::max(0.f, index))));
    out->cells[cellIndex(grid, c)] = static_cast<int8_t>(occ);
  });
}

void classLayer(const TraversabilityGrid& grid, const TerrainMlp& mlp, const std::string& frame_id,
                double stamp, GridLayer* out, uint64_t counts[kTerrainClasses + 1]) {
  frame(grid, frame_id, stamp, out);
  if (counts) std::fill(counts, counts + kTerrainClasses + 1, 0);
  static const int8_t code[kTerrainClasses + 1] = {kClassNavigable, kClassPartiallyNavigable,
                                                   kClassNonNavigable, kLayerUnknown};
  grid.forEachCell([&](const TraversabilityCell& c) {
    const TerrainClass k = mlp.classify(c.abs_height, c.rel_height);
    const int ki = static_cast<int>(k);
    if (counts) ++counts[ki];
    out->cells[cellIndex(grid, c)] = code[ki];
  });
}

void legendImage(const TraversabilityGrid& grid, const GridLayer* classes,
                 std::vector<uint8_t>* rgb, uint32_t* width, uint32_t* height) {
  const uint32_t n = static_cast<uint32_t>(grid.sizeCells());
  *width = *height = n;
  rgb->assign(static_cast<std::size_t>(n) * n * 3, 96);  // unobserved: grey
  auto put = [&](std::size_t ix, std::size_t iy, uint8_t r, uint8_t g, uint8_t b) {
    uint8_t* p = &(*rgb)[((n - 1 - iy) * n + ix) * 3];  // north up
    p[0] = r;
    p[1] = g;
    p[2] = b;
  };
  const bool use_classes = classes && classes->width == n && classes->height == n &&
                           classes->cells.size() == static_cast<std::size_t>(n) * n;
  grid.forEachCell([&](const TraversabilityCell& c) {
    const std::size_t ix = static_cast<std::size_t>(c.gx - grid.originCellX());
    const std::size_t iy = static_cast<std::size_t>(c.gy - grid.originCellY());
    if (use_classes) {
      switch (classes->cells[iy * n + ix]) {
        case kClassNavigable: put(ix, iy, 30, 170, 40); break;
        case kClassPartiallyNavigable: put(ix, iy, 40, 80, 220); break;
        case kClassNonNavigable: put(ix, iy, 220, 30, 30); break;
        default: put(ix, iy, 0, 0, 0); break;
      }
    } else if (c.negative_obstacle) {
      put(ix, iy, 40, 80, 220);
    } else {
      const float t = std::min(1.f, std::max(0.f, c.index_abs));
      put(ix, iy, static_cast<uint8_t>(220 * (1 - t)), static_cast<uint8_t>(180 * t), 30);
    }
  });
}

}  // namespace vegetation_nav
