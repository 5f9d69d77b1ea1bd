#include "vegetation_nav/core/traversability/traversability_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace vegetation_nav {

namespace {
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr int kMaxSizeCells = 4096;  // 16.7 M cells, 335 MB: anything larger is a typo
}  // namespace

bool TraversabilityGridConfig::validate(std::string* why) const {
  auto bad = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(resolution_m >= 0.005 && resolution_m <= 1.0)) return bad("resolution_m must be in [0.005, 1]");
  if (size_cells < 8 || size_cells > kMaxSizeCells)
    return bad("size_cells must be in [8, " + std::to_string(kMaxSizeCells) + "]");
  if (!(phi_m > 0.0 && phi_m <= 10.0)) return bad("phi_m must be in (0, 10]");
  if (!(max_height_m >= 0.0 && std::isfinite(max_height_m))) return bad("max_height_m must be >= 0");
  if (!(max_range_m >= 0.0 && std::isfinite(max_range_m))) return bad("max_range_m must be >= 0");
  // The robot must stay in the interior (one cell from the edge) between scrolls.
  const double half = (size_cells / 2 - 2) * resolution_m;
  if (!(recenter_distance_m >= 0.0 && recenter_distance_m < half))
    return bad("recenter_distance_m must be in [0, " + std::to_string(half) +
               ") for this window (size_cells / 2 - 2 cells)");
  if (min_points < 1) return bad("min_points must be >= 1");
  if (!(corridor_half_width_m > 0.0 && corridor_half_width_m <= 10.0))
    return bad("corridor_half_width_m must be in (0, 10]");
  if (min_reference_points < 3) return bad("min_reference_points must be >= 3");
  if (!(reference_inlier_m > 0.0 && reference_inlier_m <= 1.0))
    return bad("reference_inlier_m must be in (0, 1]");
  if (!(max_reference_offset_m >= 0.0 && max_reference_offset_m <= 1.0))
    return bad("max_reference_offset_m must be in [0, 1]");
  if (!(max_reference_slope >= 0.0 && max_reference_slope <= 1.0))
    return bad("max_reference_slope must be in [0, 1]");
  if (!(veil_angle_deg >= 0.0 && veil_angle_deg <= 45.0))
    return bad("veil_angle_deg must be in [0, 45] (0 = off)");
  if (!(veil_min_gap_m >= 0.0 && veil_min_gap_m <= 1.0))
    return bad("veil_min_gap_m must be in [0, 1]");
  return true;
}

void TraversabilityGridConfig::visit(ConfigVisitor& v) {
  v.field("resolution_m", &resolution_m, 0.005, 1.0, "[m] cell edge (paper: 0.05)");
  v.field("size_cells", &size_cells, 8, kMaxSizeCells, "window edge in cells (robot-centred)");
  v.field("phi_m", &phi_m, 1e-6, 10.0, "[m] threshold: index 0 above it, 1 - value / phi below (paper: 0.10)");
  v.field("max_height_m", &max_height_m, 0.0, 100.0,
          "[m] ignore points higher above the robot's plane (overhangs; 0 = keep all)");
  v.field("max_range_m", &max_range_m, 0.0, 1000.0,
          "[m] ignore points farther from the robot (0 = the window)");
  v.field("recenter_distance_m", &recenter_distance_m, 0.0, 1000.0,
          "[m] scroll when the robot is this far from the window centre");
  v.field("min_points", &min_points, 1, 1000000, "points a cell needs to be known");
  v.field("line_ground_reference", &line_ground_reference,
          "per scan line, heights relative to the corridor ground ahead (unmodelled pitch/roll)");
  v.field("corridor_half_width_m", &corridor_half_width_m, 1e-3, 10.0,
          "[m] corridor either side of the heading that defines a line's ground");
  v.field("min_reference_points", &min_reference_points, 3, 100000,
          "corridor points a line needs for its ground fit");
  v.field("reference_inlier_m", &reference_inlier_m, 1e-4, 1.0,
          "[m] corridor points this close to the fit are ground");
  v.field("max_reference_offset_m", &max_reference_offset_m, 0.0, 1.0,
          "[m] larger ground offsets are refused (a wall ahead stays a wall)");
  v.field("max_reference_slope", &max_reference_slope, 0.0, 1.0,
          "larger ground slopes across the line are refused");
  v.field("veil_angle_deg", &veil_angle_deg, 0.0, 45.0,
          "[deg] drop mixed pixels: points whose segments to the adjacent beams' points lie "
          "this close to their ray (0 = off)");
  v.field("veil_min_gap_m", &veil_min_gap_m, 0.0, 1.0,
          "[m] adjacent points closer than this are not tested for a veil");
}

float traversabilityIndex(float value, double phi) {
  if (!(value == value)) return kNaN;
  const double v = std::fabs(static_cast<double>(value));
  if (v > phi) return 0.f;
  return static_cast<float>(1.0 - v / phi);
}

TraversabilityGrid::TraversabilityGrid(const TraversabilityGridConfig& config) : config_(config) {
  std::string why;
  if (!config_.validate(&why)) throw std::invalid_argument("TraversabilityGrid: " + why);
  const std::size_t n = static_cast<std::size_t>(config_.size_cells);
  cells_.assign(n * n, Cell());
  cells_.shrink_to_fit();
}

int64_t TraversabilityGrid::globalIndex(double v) const {
  return static_cast<int64_t>(std::floor(v / config_.resolution_m));
}

bool TraversabilityGrid::inWindow(int64_t gx, int64_t gy) const {
  const int64_t n = config_.size_cells;
  return have_window_ && gx >= ox_ && gx < ox_ + n && gy >= oy_ && gy < oy_ + n;
}

bool TraversabilityGrid::inInterior(int64_t gx, int64_t gy) const {
  const int64_t n = config_.size_cells;
  return have_window_ && gx > ox_ && gx < ox_ + n - 1 && gy > oy_ && gy < oy_ + n - 1;
}

std::size_t TraversabilityGrid::slot(int64_t gx, int64_t gy) const {
  const int64_t n = config_.size_cells;
  const int64_t sx = ((gx % n) + n) % n, sy = ((gy % n) + n) % n;
  return static_cast<std::size_t>(sy * n + sx);
}

bool TraversabilityGrid::begin(const Eigen::Isometry3d& fixed_T_base) {
  if (!fixed_T_base.matrix().allFinite()) {
    ++stats_.updates_bad_pose;
    return false;
  }
  ++stats_.updates;
  plane_origin_ = fixed_T_base.translation();
  plane_normal_ = fixed_T_base.linear().col(2);
  const double norm = plane_normal_.norm();
  if (!(norm > 1e-9)) {
    --stats_.updates;
    ++stats_.updates_bad_pose;
    return false;
  }
  plane_normal_ /= norm;
  forward_ = fixed_T_base.linear().col(0);
  forward_ -= plane_normal_ * plane_normal_.dot(forward_);
  if (forward_.norm() < 1e-9) forward_ = plane_normal_.unitOrthogonal();
  forward_.normalize();
  lateral_ = plane_normal_.cross(forward_);
  follow(plane_origin_.x(), plane_origin_.y());
  return true;
}

void TraversabilityGrid::follow(double x, double y) {
  if (!std::isfinite(x) || !std::isfinite(y)) return;
  const int64_t half = config_.size_cells / 2;
  const int64_t nx = globalIndex(x) - half, ny = globalIndex(y) - half;
  if (!have_window_) {
    ox_ = nx;
    oy_ = ny;
    have_window_ = true;
    return;
  }
  const double cx = (static_cast<double>(ox_ + half) + 0.5) * config_.resolution_m;
  const double cy = (static_cast<double>(oy_ + half) + 0.5) * config_.resolution_m;
  if (std::fabs(x - cx) > config_.recenter_distance_m ||
      std::fabs(y - cy) > config_.recenter_distance_m)
    scrollTo(nx, ny);
}

void TraversabilityGrid::scrollTo(int64_t nx, int64_t ny) {
  if (nx == ox_ && ny == oy_) return;
  const int64_t n = config_.size_cells;
  ++stats_.scrolls;
  if (std::llabs(nx - ox_) >= n || std::llabs(ny - oy_) >= n) {
    ++stats_.jumps;
    flush();
    ox_ = nx;
    oy_ = ny;
    return;
  }
  // Old-window cells outside the new interior: a superset of those leaving the window. Pass 1
  // reports the ones leaving the interior (their neighbours are all still stored), pass 2
  // clears the ones leaving the window.
  auto visit = [&](const std::function<void(int64_t, int64_t)>& fn) {
    for (int64_t gx = ox_; gx < ox_ + n; ++gx) {
      if (gx < nx + 1 || gx >= nx + n - 1) {
        for (int64_t gy = oy_; gy < oy_ + n; ++gy) fn(gx, gy);
      } else {
        for (int64_t gy = oy_; gy < std::min(oy_ + n, ny + 1); ++gy) fn(gx, gy);
        for (int64_t gy = std::max(oy_, ny + n - 1); gy < oy_ + n; ++gy) fn(gx, gy);
      }
    }
  };
  if (on_evict_) {
    TraversabilityCell view;
    visit([&](int64_t gx, int64_t gy) {
      const Cell& c = cells_[slot(gx, gy)];
      if (c.n < static_cast<uint32_t>(config_.min_points) || !inInterior(gx, gy)) return;
      describe(gx, gy, c, &view);
      ++stats_.cells_evicted;
      on_evict_(view);
    });
  }
  visit([&](int64_t gx, int64_t gy) {
    if (gx < nx || gx >= nx + n || gy < ny || gy >= ny + n) cells_[slot(gx, gy)] = Cell();
  });
  ox_ = nx;
  oy_ = ny;
}

void TraversabilityGrid::flush() {
  if (!have_window_) return;
  const int64_t n = config_.size_cells;
  if (on_evict_) {
    TraversabilityCell view;
    for (int64_t gy = oy_ + 1; gy < oy_ + n - 1; ++gy)
      for (int64_t gx = ox_ + 1; gx < ox_ + n - 1; ++gx) {
        const Cell& c = cells_[slot(gx, gy)];
        if (c.n < static_cast<uint32_t>(config_.min_points)) continue;
        describe(gx, gy, c, &view);
        ++stats_.cells_evicted;
        on_evict_(view);
      }
  }
  std::fill(cells_.begin(), cells_.end(), Cell());
}

bool TraversabilityGrid::setPhi(double phi_m, std::string* why) {
  TraversabilityGridConfig c = config_;
  c.phi_m = phi_m;
  if (!c.validate(why)) return false;
  config_ = c;
  return true;
}

void TraversabilityGrid::reset() {
  std::fill(cells_.begin(), cells_.end(), Cell());
  have_window_ = false;
  ox_ = oy_ = 0;
}

void TraversabilityGrid::insert(float x, float y, float z_raw, double offset) {
  const float z = static_cast<float>(z_raw - offset);
  ++stats_.points_received;
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z_raw)) {
    ++stats_.points_invalid;
    return;
  }
  const Eigen::Vector3d d(x - plane_origin_.x(), y - plane_origin_.y(),
                          z_raw - plane_origin_.z());
  const double dz = plane_normal_.dot(d) - offset;
  if (config_.max_height_m > 0.0 && dz > config_.max_height_m) {
    ++stats_.points_too_high;
    return;
  }
  if (config_.max_range_m > 0.0 &&
      d.x() * d.x() + d.y() * d.y() > config_.max_range_m * config_.max_range_m) {
    ++stats_.points_beyond_range;
    return;
  }
  const int64_t gx = globalIndex(x), gy = globalIndex(y);
  if (!inWindow(gx, gy)) {
    ++stats_.points_outside;
    return;
  }
  Cell& c = cells_[slot(gx, gy)];
  const float fdz = static_cast<float>(dz);
  if (c.n == 0) {
    c.z_max = c.z_min = z;
    c.max_dz = c.min_dz = fdz;
  } else {
    c.z_max = std::max(c.z_max, z);
    c.z_min = std::min(c.z_min, z);
    c.max_dz = std::max(c.max_dz, fdz);
    c.min_dz = std::min(c.min_dz, fdz);
  }
  if (c.n < std::numeric_limits<uint32_t>::max()) ++c.n;
  ++stats_.points_inserted;
}

bool TraversabilityGrid::fitLineGround(const std::vector<SweepPoint>& points, std::size_t first,
                                       std::size_t n, double* a, double* b) {
  fit_lat_.clear();
  fit_dz_.clear();
  const double hw = config_.corridor_half_width_m;
  const double range2 = config_.max_range_m > 0 ? config_.max_range_m * config_.max_range_m
                                                : std::numeric_limits<double>::infinity();
  for (std::size_t k = first; k < first + n; ++k) {
    const SweepPoint& p = points[k];
    if (!p.valid() || !std::isfinite(p.y) || !std::isfinite(p.z) || veiled_[k - first]) continue;
    const Eigen::Vector3d d(p.x - plane_origin_.x(), p.y - plane_origin_.y(),
                            p.z - plane_origin_.z());
    const double lat = lateral_.dot(d), fwd = forward_.dot(d);
    if (std::fabs(lat) > hw || fwd <= 0.0 || fwd * fwd + lat * lat > range2) continue;
    fit_lat_.push_back(lat);
    fit_dz_.push_back(plane_normal_.dot(d));
  }
  const std::size_t m = fit_dz_.size();
  if (m < static_cast<std::size_t>(config_.min_reference_points)) return false;
  // Median first (a box in the corridor must not drag the fit), then two least-squares passes
  // over the points near the current estimate.
  fit_tmp_ = fit_dz_;
  std::nth_element(fit_tmp_.begin(), fit_tmp_.begin() + m / 2, fit_tmp_.end());
  double ca = fit_tmp_[m / 2], cb = 0.0;
  for (int pass = 0; pass < 2; ++pass) {
    double s1 = 0, sl = 0, sll = 0, sz = 0, slz = 0;
    for (std::size_t i = 0; i < m; ++i) {
      if (std::fabs(fit_dz_[i] - (ca + cb * fit_lat_[i])) > config_.reference_inlier_m) continue;
      s1 += 1;
      sl += fit_lat_[i];
      sll += fit_lat_[i] * fit_lat_[i];
      sz += fit_dz_[i];
      slz += fit_lat_[i] * fit_dz_[i];
    }
    if (s1 < config_.min_reference_points) return false;
    const double var = sll / s1 - (sl / s1) * (sl / s1);
    if (var > 0.04) {  // lateral spread above 0.2 m: the roll is observable
      cb = (slz / s1 - (sl / s1) * (sz / s1)) / var;
      ca = sz / s1 - cb * sl / s1;
    } else {
      cb = 0.0;
      ca = sz / s1;
    }
  }
  *a = ca;
  *b = cb;
  return true;
}

void TraversabilityGrid::markVeiled(const Sweep& sweep, uint32_t r) {
  veiled_.assign(sweep.beams, 0);
  if (!(config_.veil_angle_deg > 0.0)) return;
  const double cos_max = std::cos(config_.veil_angle_deg * M_PI / 180.0);
  const double min_gap = config_.veil_min_gap_m;
  const SweepPoint* line = &sweep.points[static_cast<std::size_t>(r) * sweep.beams];
  for (uint32_t k = 0; k < sweep.beams; ++k) {
    const SweepPoint& p = line[k];
    if (!p.valid() || !(p.range > 0.f)) continue;
    // Two beams of a line share the laser's origin, so the ranges and the points' distance fix
    // the triangle: the angle at p between its ray (continued) and the segment to q has
    // cos = (rq^2 - rp^2 - g^2) / (2 rp g). No viewpoint needed (clouds from messages have none).
    // A veil lies along the segments to both its neighbours (the near and the far surface); a
    // true surface point beside a veil still has its own surface on the other side.
    int along = 0, across = 0;
    for (int side = -1; side <= 1; side += 2) {
      const int64_t j = static_cast<int64_t>(k) + side;
      if (j < 0 || j >= static_cast<int64_t>(sweep.beams)) continue;
      const SweepPoint& q = line[j];
      if (!q.valid() || !(q.range > 0.f)) continue;
      const double g = std::sqrt(double(q.x - p.x) * (q.x - p.x) + double(q.y - p.y) * (q.y - p.y) +
                                 double(q.z - p.z) * (q.z - p.z));
      if (!(g > min_gap)) continue;
      const double rp = p.range, rq = q.range;
      const double c = (rq * rq - rp * rp - g * g) / (2.0 * rp * g);
      if (std::fabs(c) > cos_max)
        ++along;
      else
        ++across;
    }
    veiled_[k] = along > 0 && across == 0;
  }
}

bool TraversabilityGrid::update(const Sweep& sweep, const Eigen::Isometry3d& fixed_T_base) {
  if (!begin(fixed_T_base)) return false;
  const bool organized = sweep.scans > 0 && sweep.beams > 0 &&
                         static_cast<std::size_t>(sweep.scans) * sweep.beams == sweep.points.size();
  if (!organized) {
    for (const SweepPoint& p : sweep.points) {
      if (!p.valid()) continue;  // no return: not a point of the cloud
      insert(p.x, p.y, p.z);
    }
    return true;
  }
  for (uint32_t r = 0; r < sweep.scans; ++r) {
    const std::size_t first = static_cast<std::size_t>(r) * sweep.beams;
    markVeiled(sweep, r);
    double a = 0.0, b = 0.0;
    if (!config_.line_ground_reference) {
      // the odometry plane alone
    } else if (!fitLineGround(sweep.points, first, sweep.beams, &a, &b)) {
      ++stats_.lines_unreferenced;
    } else if (std::fabs(a) > config_.max_reference_offset_m ||
               std::fabs(b) > config_.max_reference_slope) {
      ++stats_.lines_implausible;
      a = b = 0.0;
    } else {
      ++stats_.lines_referenced;
    }
    for (std::size_t k = first; k < first + sweep.beams; ++k) {
      const SweepPoint& p = sweep.points[k];
      if (!p.valid()) continue;
      if (veiled_[k - first]) {
        ++stats_.points_received;
        ++stats_.points_veiled;
        continue;
      }
      double offset = 0.0;
      if (a != 0.0 || b != 0.0) {
        const Eigen::Vector3d d(p.x - plane_origin_.x(), p.y - plane_origin_.y(),
                                p.z - plane_origin_.z());
        offset = a + b * lateral_.dot(d);
      }
      insert(p.x, p.y, p.z, offset);
    }
  }
  return true;
}

bool TraversabilityGrid::update(const std::vector<Eigen::Vector3f>& points,
                                const Eigen::Isometry3d& fixed_T_base) {
  if (!begin(fixed_T_base)) return false;
  for (const Eigen::Vector3f& p : points) insert(p.x(), p.y(), p.z());
  return true;
}

void TraversabilityGrid::describe(int64_t gx, int64_t gy, const Cell& c,
                                  TraversabilityCell* out) const {
  const double r = config_.resolution_m;
  out->gx = gx;
  out->gy = gy;
  out->x = (static_cast<double>(gx) + 0.5) * r;
  out->y = (static_cast<double>(gy) + 0.5) * r;
  out->points = c.n;
  out->z_max = c.z_max;
  out->z_min = c.z_min;
  out->max_dz = c.max_dz;
  out->min_dz = c.min_dz;
  out->abs_height = std::max(std::fabs(c.max_dz), std::fabs(c.min_dz));
  float rel = 0.f;
  int nb = 0;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      if (dx == 0 && dy == 0) continue;
      if (!inWindow(gx + dx, gy + dy)) continue;
      const Cell& o = cells_[slot(gx + dx, gy + dy)];
      if (o.n < static_cast<uint32_t>(config_.min_points)) continue;
      rel = std::max(rel, std::fabs(c.z_max - o.z_max));
      ++nb;
    }
  out->neighbours = nb;
  out->rel_height = nb > 0 ? rel : kNaN;
  out->negative_obstacle = c.min_dz < -config_.phi_m;
  out->index_abs = traversabilityIndex(out->abs_height, config_.phi_m);
  out->index_rel = traversabilityIndex(out->rel_height, config_.phi_m);
}

bool TraversabilityGrid::cell(int64_t gx, int64_t gy, TraversabilityCell* out) const {
  if (!inWindow(gx, gy)) return false;
  const Cell& c = cells_[slot(gx, gy)];
  if (c.n < static_cast<uint32_t>(config_.min_points)) return false;
  describe(gx, gy, c, out);
  return true;
}

bool TraversabilityGrid::cellAt(double x, double y, TraversabilityCell* out) const {
  return cell(globalIndex(x), globalIndex(y), out);
}

void TraversabilityGrid::forEachCell(const CellCallback& cb) const {
  if (!have_window_) return;
  const int64_t n = config_.size_cells;
  TraversabilityCell view;
  for (int64_t gy = oy_; gy < oy_ + n; ++gy)
    for (int64_t gx = ox_; gx < ox_ + n; ++gx) {
      const Cell& c = cells_[slot(gx, gy)];
      if (c.n < static_cast<uint32_t>(config_.min_points)) continue;
      describe(gx, gy, c, &view);
      cb(view);
    }
}

std::size_t TraversabilityGrid::observedCells() const {
  std::size_t k = 0;
  for (const Cell& c : cells_) k += c.n >= static_cast<uint32_t>(config_.min_points);
  return k;
}

void TraversabilityGrid::exportLayer(TraversabilityLayer layer, std::vector<float>* out) const {
  const int64_t n = config_.size_cells;
  out->assign(static_cast<std::size_t>(n * n), kNaN);
  if (!have_window_) return;
  TraversabilityCell v;
  for (int64_t iy = 0; iy < n; ++iy)
    for (int64_t ix = 0; ix < n; ++ix) {
      const int64_t gx = ox_ + ix, gy = oy_ + iy;
      const Cell& c = cells_[slot(gx, gy)];
      if (c.n < static_cast<uint32_t>(config_.min_points)) continue;
      describe(gx, gy, c, &v);
      float value = kNaN;
      switch (layer) {
        case TraversabilityLayer::AbsHeight: value = v.abs_height; break;
        case TraversabilityLayer::RelHeight: value = v.rel_height; break;
        case TraversabilityLayer::IndexAbs: value = v.index_abs; break;
        case TraversabilityLayer::IndexRel: value = v.index_rel; break;
        case TraversabilityLayer::NegativeObstacle: value = v.negative_obstacle ? 1.f : 0.f; break;
        case TraversabilityLayer::Points: value = static_cast<float>(v.points); break;
      }
      (*out)[static_cast<std::size_t>(iy * n + ix)] = value;
    }
}

}  // namespace vegetation_nav
