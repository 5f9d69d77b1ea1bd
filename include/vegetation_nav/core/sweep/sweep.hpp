#pragma once
/// @file A 3D sweep assembled from scan lines: the contract between the assembler and every
/// later stage (see docs/architecture.md for the matching PointCloud2 fields).
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace vegetation_nav {

/// One point of a sweep, in the fixed frame. Fields match the PointCloud2 field names.
struct SweepPoint {
  float x = std::numeric_limits<float>::quiet_NaN();  ///< [m] fixed frame; NaN = no valid return
  float y = std::numeric_limits<float>::quiet_NaN();  ///< [m]
  float z = std::numeric_limits<float>::quiet_NaN();  ///< [m]
  float remission = 0.0f;  ///< raw scanner remission, unnormalized
  float range = 0.0f;      ///< [m] measured range
  float incidence = std::numeric_limits<float>::quiet_NaN();  ///< [rad] beam vs surface normal
  uint32_t beam = 0;       ///< beam index within its scan line
  uint32_t scan = 0;       ///< scan-line index within the sweep

  bool valid() const { return x == x; }
};

/// One scan line of a sweep: when it began and where the laser was, so later stages can cast
/// rays from the true viewpoint of every line (the robot moves during a sweep).
struct SweepRow {
  double stamp = 0.0;                ///< [s] first beam of the line
  float origin[3] = {0.f, 0.f, 0.f};  ///< [m] laser position in the fixed frame at `stamp`
};

/// An organized sweep: `scans` rows of `beams` points, row-major (point = scan * beams + beam).
struct Sweep {
  double stamp_begin = 0.0;  ///< [s] first scan line
  double stamp_end = 0.0;    ///< [s] last scan line
  uint32_t scans = 0;
  uint32_t beams = 0;
  std::string frame_id;      ///< fixed frame the points are in (default "odom")
  std::vector<SweepPoint> points;
  /// One per scan line (rows.size() == scans), or empty when unknown (a cloud read from a
  /// message that does not carry viewpoints).
  std::vector<SweepRow> rows;

  const SweepPoint& at(uint32_t scan, uint32_t beam) const { return points[scan * beams + beam]; }
  SweepPoint& at(uint32_t scan, uint32_t beam) { return points[scan * beams + beam]; }
};

}  // namespace vegetation_nav
