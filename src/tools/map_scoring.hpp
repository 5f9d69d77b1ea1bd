#pragma once
// Scoring a VegetationMap against the simulator's truth raster, as evaluate_map scores it
// (paper Sec. VI-C, vegetation = positive): every map column hit by a point within the
// classifier's range whose drivable patch is a surface on the ground (within 0.2 m of the truth
// height) and has evidence; its truth is the class of at least 3 of the 4 truth-raster cells
// it covers; cells split 2:2 by a class border are reported apart (map_tied_*). Used by
// process_bag on a bag with <scenario>_truth.grid beside it.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <unordered_set>
#include <vector>

#include "vegetation_nav/core/evaluation/border_distance.hpp"
#include "vegetation_nav/core/evaluation/confusion.hpp"
#include "vegetation_nav/core/map/vegetation_map.hpp"
#include "vegetation_nav/core/sim/world.hpp"

namespace vegetation_nav {
namespace tools {

/// Columns hit by a point within range (packed octree keys x | y << 16).
class SeenColumns {
 public:
  void add(const VegetationMap& map, double x, double y, double z) {
    octomap::OcTreeKey key;
    if (map.tree().coordToKeyChecked(x, y, z, key))
      seen_.insert(static_cast<uint32_t>(key[0]) | (static_cast<uint32_t>(key[1]) << 16));
  }
  const std::unordered_set<uint32_t>& set() const { return seen_; }

 private:
  std::unordered_set<uint32_t> seen_;
};

struct MapScore {
  BinaryConfusion cells, pure_cells, strict_cells;
  MaterialConfusion cell_materials;
  uint64_t tied_cells = 0, tied_as_vegetation = 0, surface_seen = 0, surface_no_evidence = 0;
  uint64_t obstacles_with_evidence = 0, off_ground = 0, other_cells = 0;

  std::string report() const {
    char b[2048];
    std::snprintf(
        b, sizeof(b),
        "map_cells: %llu\nmap_precision: %.6f\nmap_recall: %.6f\nmap_accuracy: %.6f\n"
        "map_false_positives: %llu\nmap_false_negatives: %llu\nmap_no_evidence_share: %.6f\n"
        "map_surface_cells_seen: %llu\nmap_pure_cells: %llu\nmap_pure_precision: %.6f\n"
        "map_pure_recall: %.6f\nmap_tied_cells: %llu\nmap_tied_cells_as_vegetation: %llu\n"
        "map_strict_precision: %.6f\nmap_strict_recall: %.6f\nmap_cells_other_material: %llu\n"
        "map_cells_off_ground: %llu\nmap_obstacle_cells_with_evidence: %llu\n",
        (unsigned long long)cells.total(), cells.precision(), cells.recall(), cells.accuracy(),
        (unsigned long long)cells.fp, (unsigned long long)cells.fn,
        surface_seen ? double(surface_no_evidence) / double(surface_seen) : 0.0,
        (unsigned long long)surface_seen, (unsigned long long)pure_cells.total(),
        pure_cells.precision(), pure_cells.recall(), (unsigned long long)tied_cells,
        (unsigned long long)tied_as_vegetation, strict_cells.precision(), strict_cells.recall(),
        (unsigned long long)other_cells, (unsigned long long)off_ground,
        (unsigned long long)obstacles_with_evidence);
    return b + cell_materials.report("map_material_");
  }
};

inline void columnTruth(const sim::World& w, double cx, double cy, double res, int* veg,
                        int* street, Material* majority) {
  int counts[static_cast<int>(Material::Count)] = {0};
  *veg = *street = 0;
  const double q = 0.25 * res;
  for (int dy = -1; dy <= 1; dy += 2)
    for (int dx = -1; dx <= 1; dx += 2) {
      const Material m = w.materialAt(cx + dx * q, cy + dy * q);
      ++counts[static_cast<int>(m)];
      if (isVegetation(m)) ++*veg;
      else if (isStreet(m)) ++*street;
    }
  int best = 0;
  *majority = Material::None;
  for (int m = 0; m < static_cast<int>(Material::Count); ++m)
    if (counts[m] > best) {
      best = counts[m];
      *majority = static_cast<Material>(m);
    }
}

inline MapScore scoreMap(const VegetationMap& map, const sim::World& world, const SeenColumns& seen) {
  MapScore r;
  if (seen.set().empty()) return r;
  int kx0 = 65535, ky0 = 65535, kx1 = 0, ky1 = 0;
  for (uint32_t c : seen.set()) {
    kx0 = std::min<int>(kx0, c & 0xFFFF);
    kx1 = std::max<int>(kx1, c & 0xFFFF);
    ky0 = std::min<int>(ky0, c >> 16);
    ky1 = std::max<int>(ky1, c >> 16);
  }
  const double res = map.tree().getResolution();
  std::vector<SurfacePatch> patches;
  for (int ty = ky0; ty <= ky1; ty += 64)
    for (int tx = kx0; tx <= kx1; tx += 64) {
      patches.clear();
      map.extractSurfacesKeys(tx, ty, tx + 63, ty + 63, &patches);
      std::size_t i = 0;
      while (i < patches.size()) {
        std::size_t j = i + 1;
        while (j < patches.size() && patches[j].kx == patches[i].kx && patches[j].ky == patches[i].ky) ++j;
        const SurfacePatch* col = &patches[i];
        const std::size_t n = j - i;
        i = j;
        const uint32_t key = static_cast<uint32_t>(col->kx) | (static_cast<uint32_t>(col->ky) << 16);
        if (!seen.set().count(key)) continue;
        ColumnState st;
        const int d = map.drivablePatch(col, n, &st);
        if (d < 0) continue;
        const SurfacePatch& s = col[d];
        if (st != ColumnState::Surface) {
          if (s.count) ++r.obstacles_with_evidence;
          continue;
        }
        int veg, street;
        Material majority;
        columnTruth(world, s.x, s.y, res, &veg, &street, &majority);
        if (std::abs(s.z - world.heightAt(s.x, s.y)) > 0.2) {
          ++r.off_ground;
          continue;
        }
        if (veg < 2 && street < 2) {
          ++r.other_cells;
          continue;
        }
        ++r.surface_seen;
        if (s.count == 0) {
          ++r.surface_no_evidence;
          continue;
        }
        const bool pred = s.p_vegetation >= 0.5f;
        r.strict_cells.add(veg >= 2, pred);
        if (veg == 2 && street == 2) {
          ++r.tied_cells;
          r.tied_as_vegetation += pred;
          continue;
        }
        r.cells.add(veg >= 3, pred);
        if (veg == 4 || street == 4) r.pure_cells.add(veg >= 3, pred);
        r.cell_materials.add(majority, pred);
      }
    }
  return r;
}

}  // namespace tools
}  // namespace vegetation_nav
