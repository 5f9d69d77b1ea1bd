#include "vegetation_nav/core/evaluation/truth_rows.hpp"

#include <cmath>

namespace vegetation_nav {

int64_t TruthRows::key(double stamp) { return std::llround(stamp * 1e9); }

void TruthRows::add(double stamp, std::vector<Material> material, std::vector<float> range) {
  rows_[key(stamp)] = Row{std::move(material), std::move(range)};
  while (rows_.size() > max_rows_) rows_.erase(rows_.begin());
}

bool TruthRows::match(const Sweep& sweep, std::vector<Material>* truth) {
  truth->assign(sweep.points.size(), Material::None);
  if (sweep.rows.size() != sweep.scans) {
    rows_without_truth_ += sweep.scans;
    return false;
  }
  bool all = true;
  for (uint32_t r = 0; r < sweep.scans; ++r) {
    const auto it = rows_.find(key(sweep.rows[r].stamp));
    if (it == rows_.end()) {
      ++rows_without_truth_;
      all = false;
      continue;
    }
    const Row& row = it->second;
    bool same = row.material.size() == sweep.beams && row.range.size() == sweep.beams;
    for (uint32_t b = 0; same && b < sweep.beams; ++b) {
      const SweepPoint& p = sweep.at(r, b);
      if (p.valid() && std::isfinite(row.range[b]) &&
          !(std::fabs(p.range - row.range[b]) <= tolerance_))
        same = false;
    }
    if (!same) {
      ++rows_mismatched_;
      all = false;
      continue;
    }
    for (uint32_t b = 0; b < sweep.beams; ++b)
      (*truth)[static_cast<std::size_t>(r) * sweep.beams + b] = row.material[b];
    ++rows_matched_;
  }
  // Lines up to this sweep's end are never needed again (the assembler emits in time order).
  if (!sweep.rows.empty()) rows_.erase(rows_.begin(), rows_.upper_bound(key(sweep.rows.back().stamp)));
  return all;
}

}  // namespace vegetation_nav
