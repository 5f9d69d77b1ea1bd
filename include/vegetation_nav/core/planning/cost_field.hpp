#pragma once
/// @file The one cost function every planner and every evaluation here uses. A path's cost is
///
///   J = length + vegetation_weight * (integral of the vegetation cost along the path)
///              + unknown_cost * (length over unknown cells),
///
/// i.e. the integral of a per-cell density (1 + rate(cell)) [m/m] along the path, computed
/// exactly: a segment is split at every cell edge it crosses (Amanatides-Woo traversal), so a
/// thin strip of grass or a curb is never stepped over. A state is valid when it lies on the
/// grid and its cell is not within robot_radius_m of a lethal cell; a segment is valid when
/// every cell it touches is (a segment through a cell corner touches both side cells).
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "vegetation_nav/core/io/config_fields.hpp"
#include "vegetation_nav/core/planning/cost_grid.hpp"

namespace vegetation_nav {
namespace planning {

/// How a CostGrid becomes a cost density (nodelet parameters carry the same names).
struct CostModelConfig {
  /// w: extra cost per metre driven on vegetation cost 1, in metres (10: one metre of lawn
  /// costs as much as eleven metres of street).
  double vegetation_weight = 10.0;
  /// Extra cost per metre over unknown cells. Small = optimistic exploration (the paper's
  /// robot had no map); it must stay below vegetation_weight or unknown ground would be
  /// preferred to a known lawn for the wrong reason.
  double unknown_cost = 0.5;
  /// [m] lethal cells are grown by this radius (a disk): the robot's footprint.
  double robot_radius_m = 0.4;
  /// [m] the vegetation cost is max-filtered over a disk of this radius, so that the whole
  /// footprint, not only the robot's centre, stays off grass. 0 = off.
  double vegetation_inflation_m = 0.0;
  /// [m] an unknown cell within this distance (a square) of known vegetation costs as much as
  /// the most vegetated of those cells: a lawn goes on beyond what the laser saw of it. A robot
  /// that sees ~2 m ahead otherwise meets the near edge of a lawn, finds it only 2 m deep and
  /// unknown behind, and drives on over it. 0 = off (unknown cells cost unknown_cost).
  double unknown_vegetation_reach_m = 2.0;

  void visit(ConfigVisitor& v);
  bool validate(std::string* why) const;
};

/// Cost split of a path (all [m]).
struct PathCost {
  double cost = 0.0;        ///< J (+inf when invalid)
  double length_m = 0.0;    ///< geometric length
  double vegetation_m = 0.0;  ///< integral of the (inflated) vegetation cost: metres on grass
  double unknown_m = 0.0;   ///< length over unknown cells
  bool valid = true;        ///< false: leaves the grid or touches a blocked cell
};

/// A CostGrid prepared for planning (inflated obstacles, per-cell rates). Immutable after
/// construction; safe to share between threads for reading.
class CostField {
 public:
  using Vec2 = Eigen::Vector2d;

  /// @throws std::invalid_argument if the grid or the config does not validate.
  CostField(const CostGrid& grid, const CostModelConfig& config);

  const CostModelConfig& config() const { return config_; }
  double originX() const { return ox_; }
  double originY() const { return oy_; }
  double resolution() const { return res_; }
  int width() const { return w_; }
  int height() const { return h_; }
  size_t index(int ix, int iy) const { return static_cast<size_t>(iy) * w_ + ix; }
  bool insideCell(int ix, int iy) const { return ix >= 0 && iy >= 0 && ix < w_ && iy < h_; }
  bool cellOf(double x, double y, int* ix, int* iy) const;
  Vec2 cellCenter(int ix, int iy) const {
    return Vec2(ox_ + (ix + 0.5) * res_, oy_ + (iy + 0.5) * res_);
  }

  /// Cell kinds after preparation.
  bool blocked(int ix, int iy) const { return blocked_[index(ix, iy)] != 0; }
  bool lethal(int ix, int iy) const { return kind_[index(ix, iy)] == kLethalKind; }
  bool unknown(int ix, int iy) const { return kind_[index(ix, iy)] == kUnknownKind; }
  /// Extra cost per metre of the cell (w * vegetation or unknown_cost); +inf if blocked.
  float rate(int ix, int iy) const { return rate_[index(ix, iy)]; }
  /// The (inflated) vegetation cost in [0, 1] of a known cell; for an unknown one 0, or what
  /// unknown_vegetation_reach_m carries into it.
  float vegetation(int ix, int iy) const { return veg_[index(ix, iy)]; }

  /// On the grid and not blocked.
  bool valid(double x, double y) const;
  /// Connected-component label of a cell (4-connected free cells; -1 blocked). Two free cells
  /// are joined by a valid path iff they carry the same label.
  int32_t component(int ix, int iy) const { return label_[index(ix, iy)]; }

  /// Validity of the straight segment a-b (exact, every touched cell).
  bool segmentValid(const Vec2& a, const Vec2& b) const;
  /// Cost of the straight segment a-b; cost = +inf and valid = false when invalid.
  PathCost segmentCost(const Vec2& a, const Vec2& b) const;
  /// J of the segment only (the hot path of the OMPL objective): +inf when invalid.
  double segmentJ(const Vec2& a, const Vec2& b) const;
  /// Cost of a polyline (sum over its segments).
  PathCost pathCost(const std::vector<Vec2>& path) const;

  /// Calls f(ix, iy, length_m) for every cell the segment a-b touches, in order (cells only
  /// touched at a corner get length 0). Stops early and returns false if f returns false or
  /// the segment leaves the grid.
  template <class F>
  bool traverse(const Vec2& a, const Vec2& b, F&& f) const;

 private:
  static constexpr uint8_t kKnownKind = 0, kUnknownKind = 1, kLethalKind = 2;
  CostModelConfig config_;
  double ox_ = 0, oy_ = 0, res_ = 0.1;
  int w_ = 0, h_ = 0;
  std::vector<uint8_t> kind_;
  std::vector<uint8_t> blocked_;
  std::vector<float> veg_;
  std::vector<float> rate_;
  std::vector<int32_t> label_;
};

/// Cost-aware shortcutting of a polyline: a shortcut replaces a piece of the path only if it
/// is valid AND its cost (the same CostField integral) is not higher than the piece's, so a
/// shortcut never cuts across grass or obstacles to save length. Endpoints are kept.
struct SimplifyConfig {
  int random_shortcuts = 300;  ///< shortcut attempts between random points along the path
  int max_failures = 100;      ///< stop after this many consecutive attempts without gain
  uint64_t seed = 1;           ///< the attempts are pseudo-random but deterministic
  void visit(ConfigVisitor& v);
};
/// Returns the number of accepted shortcuts; *path is never made more expensive.
int simplifyPath(const CostField& field, const SimplifyConfig& config,
                 std::vector<Eigen::Vector2d>* path);

// ------------------------------------------------------------------ implementation
template <class F>
bool CostField::traverse(const Vec2& a, const Vec2& b, F&& f) const {
  const double u0 = (a.x() - ox_) / res_, v0 = (a.y() - oy_) / res_;
  const double u1 = (b.x() - ox_) / res_, v1 = (b.y() - oy_) / res_;
  if (!(u0 >= 0 && v0 >= 0 && u0 <= w_ && v0 <= h_ && u1 >= 0 && v1 >= 0 && u1 <= w_ &&
        v1 <= h_))
    return false;  // also rejects NaN
  int ix = std::min(w_ - 1, static_cast<int>(u0)), iy = std::min(h_ - 1, static_cast<int>(v0));
  const int ex = std::min(w_ - 1, static_cast<int>(u1)), ey = std::min(h_ - 1, static_cast<int>(v1));
  const double du = u1 - u0, dv = v1 - v0;
  const double len = std::sqrt(du * du + dv * dv) * res_;
  const int sx = du > 0 ? 1 : (du < 0 ? -1 : 0), sy = dv > 0 ? 1 : (dv < 0 ? -1 : 0);
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double tdx = sx ? std::abs(1.0 / du) : kInf, tdy = sy ? std::abs(1.0 / dv) : kInf;
  double tmx = sx > 0 ? (ix + 1 - u0) / du : (sx < 0 ? (ix - u0) / du : kInf);
  double tmy = sy > 0 ? (iy + 1 - v0) / dv : (sy < 0 ? (iy - v0) / dv : kInf);
  double t = 0.0;
  const int max_steps = std::abs(ex - ix) + std::abs(ey - iy) + 4;
  for (int step = 0; step <= max_steps; ++step) {
    const double tn = std::min(std::min(tmx, tmy), 1.0);
    if (!f(ix, iy, (tn - t) * len)) return false;
    if (tn >= 1.0) return true;
    t = tn;
    constexpr double kCorner = 1e-9;
    if (std::abs(tmx - tmy) <= kCorner) {
      // Through a corner: both side cells are touched (length 0), then the diagonal one.
      if (insideCell(ix + sx, iy) && !f(ix + sx, iy, 0.0)) return false;
      if (insideCell(ix, iy + sy) && !f(ix, iy + sy, 0.0)) return false;
      ix += sx;
      iy += sy;
      tmx += tdx;
      tmy += tdy;
    } else if (tmx < tmy) {
      ix += sx;
      tmx += tdx;
    } else {
      iy += sy;
      tmy += tdy;
    }
    if (!insideCell(ix, iy)) return false;
  }
  return true;
}

}  // namespace planning
}  // namespace vegetation_nav
