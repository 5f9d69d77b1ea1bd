#pragma once
/// @file The simulator's per-beam truth (what each beam hit) matched to the points of the
/// sweeps the assembler emits, by the stamp of each scan line (Sweep::rows). One alignment for
/// process_bag (truth from /truth/material), the in-memory datasets and the rostests.
#include <cstdint>
#include <map>
#include <vector>

#include "vegetation_nav/core/sim/material.hpp"
#include "vegetation_nav/core/sweep/sweep.hpp"

namespace vegetation_nav {

class TruthRows {
 public:
  /// Truth older than `max_rows` lines behind the newest is forgotten (bounded memory). A
  /// row's ranges must agree with the sweep's valid points within `range_tolerance_m`: 1 mm
  /// when the truth carries the reported ranges (in memory), more when it carries the
  /// noise-free ones (/truth/material in a bag).
  explicit TruthRows(std::size_t max_rows = 4000, float range_tolerance_m = 1e-3f)
      : max_rows_(max_rows), tolerance_(range_tolerance_m) {}

  /// Truth of the scan line stamped `stamp` [s]: the material and the range of every beam
  /// (the range lets match() verify that a row really is that line; NaN = not checked).
  void add(double stamp, std::vector<Material> material, std::vector<float> range);

  /// Fills *truth (one per point of `sweep`, row-major) and returns true when every row of the
  /// sweep has truth with the same beam count and the same ranges at its valid points.
  /// Otherwise *truth holds Material::None for the rows that failed and false is returned.
  /// Truth of lines up to the sweep's last row is consumed.
  bool match(const Sweep& sweep, std::vector<Material>* truth);

  uint64_t rowsMatched() const { return rows_matched_; }
  uint64_t rowsWithoutTruth() const { return rows_without_truth_; }
  uint64_t rowsMismatched() const { return rows_mismatched_; }  ///< beam count or ranges differ
  std::size_t pending() const { return rows_.size(); }
  void clear() { rows_.clear(); }

 private:
  struct Row {
    std::vector<Material> material;
    std::vector<float> range;
  };
  static int64_t key(double stamp);

  std::size_t max_rows_;
  float tolerance_;
  std::map<int64_t, Row> rows_;
  uint64_t rows_matched_ = 0, rows_without_truth_ = 0, rows_mismatched_ = 0;
};

}  // namespace vegetation_nav
