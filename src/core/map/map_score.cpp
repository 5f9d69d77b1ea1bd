#include "vegetation_nav/core/map/map_score.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace vegetation_nav {

void SeenColumns::add(const VegetationMap& map, double x, double y, double z) {
  octomap::OcTreeKey key;
  if (map.tree().coordToKeyChecked(x, y, z, key))
    seen_.insert(static_cast<uint32_t>(key[0]) | (static_cast<uint32_t>(key[1]) << 16));
}

ColumnTruth columnTruth(const sim::World& w, double cx, double cy, double res) {
  ColumnTruth t;
  int counts[static_cast<int>(Material::Count)] = {0};
  const double q = 0.25 * res;
  for (int dy = -1; dy <= 1; dy += 2)
    for (int dx = -1; dx <= 1; dx += 2) {
      const Material m = w.materialAt(cx + dx * q, cy + dy * q);
      ++counts[static_cast<int>(m)];
      if (isVegetation(m))
        ++t.veg;
      else if (isStreet(m))
        ++t.street;
      else
        ++t.other;
    }
  int best = 0;
  for (int m = 0; m < static_cast<int>(Material::Count); ++m)
    if (counts[m] > best) {
      best = counts[m];
      t.majority = static_cast<Material>(m);
    }
  return t;
}

std::string MapScore::report() const {
  char b[2048];
  std::snprintf(
      b, sizeof(b),
      "map_cells: %llu\nmap_precision: %.6f\nmap_recall: %.6f\nmap_accuracy: %.6f\n"
      "map_cells_vegetation: %llu\nmap_cells_street: %llu\n"
      "map_false_positives: %llu\nmap_false_negatives: %llu\nmap_no_evidence_share: %.6f\n"
      "map_surface_cells_seen: %llu\nmap_pure_cells: %llu\nmap_pure_precision: %.6f\n"
      "map_pure_recall: %.6f\nmap_tied_cells: %llu\nmap_tied_cells_as_vegetation: %llu\n"
      "map_strict_precision: %.6f\nmap_strict_recall: %.6f\nmap_cells_other_material: %llu\n"
      "map_cells_off_ground: %llu\nmap_obstacle_cells_with_evidence: %llu\n",
      (unsigned long long)cells.total(), cells.precision(), cells.recall(), cells.accuracy(),
      (unsigned long long)(cells.tp + cells.fn), (unsigned long long)(cells.fp + cells.tn),
      (unsigned long long)cells.fp, (unsigned long long)cells.fn,
      surface_seen ? double(surface_no_evidence) / double(surface_seen) : 0.0,
      (unsigned long long)surface_seen, (unsigned long long)pure_cells.total(),
      pure_cells.precision(), pure_cells.recall(), (unsigned long long)tied_cells,
      (unsigned long long)tied_as_vegetation, strict_cells.precision(), strict_cells.recall(),
      (unsigned long long)other_cells, (unsigned long long)off_ground,
      (unsigned long long)obstacles_with_evidence);
  return b + cell_materials.report("map_material_");
}

MapScore scoreMap(const VegetationMap& map, const sim::World& world, const SeenColumns& seen,
                  const MapScoreOptions& options, const ColumnVisitor& on_column,
                  const ScoredVisitor& on_scored) {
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
  // Tiles of 64 x 64 columns: extraction cost stays proportional to what was seen.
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
        if (on_column) on_column(s, st);
        if (st != ColumnState::Surface) {
          if (s.count) ++r.obstacles_with_evidence;
          continue;
        }
        const ColumnTruth t = columnTruth(world, s.x, s.y, res);
        if (std::abs(s.z - world.heightAt(s.x, s.y)) > 0.2) {
          ++r.off_ground;
          continue;
        }
        if (options.exclude_curb && t.majority == Material::Curb) continue;
        if (t.veg < 2 && t.street < 2) {
          ++r.other_cells;
          continue;
        }
        ++r.surface_seen;
        if (s.count == 0) {
          ++r.surface_no_evidence;
          continue;
        }
        const bool pred = s.p_vegetation >= 0.5f;
        r.strict_cells.add(t.veg >= 2, pred);
        if (t.veg == 2 && t.street == 2) {
          ++r.tied_cells;
          r.tied_as_vegetation += pred;
          continue;
        }
        const bool truth_veg = t.veg >= 3;
        r.cells.add(truth_veg, pred);
        if (t.pure()) r.pure_cells.add(truth_veg, pred);
        r.cell_materials.add(t.majority, pred);
        if (on_scored) on_scored(s, t, truth_veg, pred);
      }
    }
  return r;
}

}  // namespace vegetation_nav
