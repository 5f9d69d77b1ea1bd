#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "vegetation_nav/core/io/key_value_file.hpp"
#include "vegetation_nav/core/sim/world.hpp"

namespace vegetation_nav {
namespace sim {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kEps = 1e-9;

// Amanatides-Woo traversal of a uniform 2D grid between tstart and tend. `f(ix, iy, t0, t1,
// axis)` is called per cell in ray order (axis = face the ray entered through: 0 = x, 1 = y,
// -1 = started inside); return false from f to stop.
template <typename F>
void traverseGrid(double ox, double oy, double dx, double dy, double gx0, double gy0, double cs,
                  int gnx, int gny, double tstart, double tend, int axis, F&& f) {
  if (!(tend > tstart)) return;
  const double tm = tstart + std::min(1e-7, 0.5 * (tend - tstart));
  int ix = static_cast<int>(std::floor((ox + dx * tm - gx0) / cs));
  int iy = static_cast<int>(std::floor((oy + dy * tm - gy0) / cs));
  ix = std::min(std::max(ix, 0), gnx - 1);
  iy = std::min(std::max(iy, 0), gny - 1);
  const int sx = dx > 0 ? 1 : -1, sy = dy > 0 ? 1 : -1;
  double tmx = kInf, tmy = kInf, tdx = kInf, tdy = kInf;
  if (std::abs(dx) > kEps) {
    tmx = (gx0 + (ix + (dx > 0 ? 1 : 0)) * cs - ox) / dx;
    tdx = cs / std::abs(dx);
  }
  if (std::abs(dy) > kEps) {
    tmy = (gy0 + (iy + (dy > 0 ? 1 : 0)) * cs - oy) / dy;
    tdy = cs / std::abs(dy);
  }
  double t = tstart;
  while (t < tend) {
    const double tn = std::min(std::min(tmx, tmy), tend);
    if (!f(ix, iy, t, tn, axis)) return;
    if (tmx < tmy) {
      ix += sx;
      t = tmx;
      tmx += tdx;
      axis = 0;
    } else {
      iy += sy;
      t = tmy;
      tmy += tdy;
      axis = 1;
    }
    if (ix < 0 || iy < 0 || ix >= gnx || iy >= gny) return;
  }
}

// Ray vs 2D box [x0,x1]x[y0,y1]: parameter interval, false if missed.
bool clip2D(double ox, double oy, double dx, double dy, double x0, double y0, double x1, double y1,
            double* ta, double* tb, int* axis) {
  double t0 = 0.0, t1 = *tb;
  int ax = -1;
  const double o[2] = {ox, oy}, d[2] = {dx, dy}, lo[2] = {x0, y0}, hi[2] = {x1, y1};
  for (int k = 0; k < 2; ++k) {
    if (std::abs(d[k]) < kEps) {
      if (o[k] < lo[k] || o[k] > hi[k]) return false;
      continue;
    }
    double a = (lo[k] - o[k]) / d[k], b = (hi[k] - o[k]) / d[k];
    if (a > b) std::swap(a, b);
    if (a > t0) {
      t0 = a;
      ax = k;
    }
    t1 = std::min(t1, b);
  }
  if (t0 >= t1) return false;
  *ta = t0;
  *tb = t1;
  *axis = ax;
  return true;
}

uint64_t mix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

double latticeValue(int64_t ix, int64_t iy, uint64_t seed, int ch) {
  const uint64_t h =
      mix64(seed * 0x100000001B3ull ^ mix64(static_cast<uint64_t>(ix) * 73856093ull ^
                                            static_cast<uint64_t>(iy) * 19349663ull ^
                                            static_cast<uint64_t>(ch) * 83492791ull));
  return static_cast<double>(h >> 11) / 9007199254740992.0;
}

double valueNoise(double x, double y, double cell, uint64_t seed, int ch) {
  const double fx = x / cell, fy = y / cell;
  const double gx = std::floor(fx), gy = std::floor(fy);
  double ux = fx - gx, uy = fy - gy;
  ux = ux * ux * (3 - 2 * ux);
  uy = uy * uy * (3 - 2 * uy);
  const int64_t ix = static_cast<int64_t>(gx), iy = static_cast<int64_t>(gy);
  const double a = latticeValue(ix, iy, seed, ch), b = latticeValue(ix + 1, iy, seed, ch);
  const double c = latticeValue(ix, iy + 1, seed, ch), d = latticeValue(ix + 1, iy + 1, seed, ch);
  return (a * (1 - ux) + b * ux) * (1 - uy) + (c * (1 - ux) + d * ux) * uy;
}

bool rayBox(const Primitive& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double* t,
            Eigen::Vector3d* n) {
  const double c = std::cos(p.yaw), s = std::sin(p.yaw);
  const Eigen::Vector3d r = o - p.center;
  const Eigen::Vector3d lo(c * r.x() + s * r.y(), -s * r.x() + c * r.y(), r.z());
  const Eigen::Vector3d ld(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
  double tn = -kInf, tf = kInf;
  int ax = -1;
  double sign = 0;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(ld[k]) < kEps) {
      if (std::abs(lo[k]) > p.half[k]) return false;
      continue;
    }
    double a = (-p.half[k] - lo[k]) / ld[k], b = (p.half[k] - lo[k]) / ld[k];
    double sa = -1;
    if (a > b) {
      std::swap(a, b);
      sa = 1;
    }
    if (a > tn) {
      tn = a;
      ax = k;
      sign = sa;
    }
    tf = std::min(tf, b);
  }
  if (tn > tf || tn <= 1e-6 || ax < 0) return false;
  Eigen::Vector3d ln = Eigen::Vector3d::Zero();
  ln[ax] = sign;
  *t = tn;
  *n = Eigen::Vector3d(c * ln.x() - s * ln.y(), s * ln.x() + c * ln.y(), ln.z());
  return true;
}

bool rayCylinder(const Primitive& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double* t,
                 Eigen::Vector3d* n) {
  const double r = p.half.x();
  const double px = o.x() - p.center.x(), py = o.y() - p.center.y();
  const double ztop = p.center.z() + p.half.z(), zbot = p.center.z() - p.half.z();
  double best = kInf;
  Eigen::Vector3d bn;
  const double a = d.x() * d.x() + d.y() * d.y();
  if (a > kEps) {
    const double b = px * d.x() + py * d.y();
    const double cc = px * px + py * py - r * r;
    const double disc = b * b - a * cc;
    if (disc >= 0 && cc > 0) {
      const double th = (-b - std::sqrt(disc)) / a;
      const double z = o.z() + d.z() * th;
      if (th > 1e-6 && z >= zbot && z <= ztop) {
        best = th;
        bn = Eigen::Vector3d(px + d.x() * th, py + d.y() * th, 0.0).normalized();
      }
    }
  }
  if (d.z() < -kEps && o.z() > ztop) {
    const double th = (ztop - o.z()) / d.z();
    const double qx = px + d.x() * th, qy = py + d.y() * th;
    if (th > 1e-6 && th < best && qx * qx + qy * qy <= r * r) {
      best = th;
      bn = Eigen::Vector3d::UnitZ();
    }
  }
  if (best == kInf) return false;
  *t = best;
  *n = bn;
  return true;
}

bool rayEllipsoid(const Primitive& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double* t,
                  Eigen::Vector3d* n) {
  const double c = std::cos(p.yaw), s = std::sin(p.yaw);
  const Eigen::Vector3d r = o - p.center;
  Eigen::Vector3d lo(c * r.x() + s * r.y(), -s * r.x() + c * r.y(), r.z());
  Eigen::Vector3d ld(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
  const Eigen::Vector3d q = lo.cwiseQuotient(p.half), e = ld.cwiseQuotient(p.half);
  const double a = e.squaredNorm(), b = q.dot(e), cc = q.squaredNorm() - 1.0;
  const double disc = b * b - a * cc;
  if (cc <= 0 || disc < 0 || a < kEps) return false;
  const double th = (-b - std::sqrt(disc)) / a;
  if (th <= 1e-6) return false;
  const Eigen::Vector3d lp = lo + ld * th;
  const Eigen::Vector3d ln = lp.cwiseQuotient(p.half.cwiseProduct(p.half)).normalized();
  *t = th;
  *n = Eigen::Vector3d(c * ln.x() - s * ln.y(), s * ln.x() + c * ln.y(), ln.z());
  return true;
}

}  // namespace

// ------------------------------------------------------------------ canopy config
namespace {
std::vector<std::pair<std::string, double*>> canopyKeys(CanopyConfig* c) {
  return {{"grass_leaf_area_index", &c->grass_leaf_area_index},
          {"dry_grass_leaf_area_index", &c->dry_grass_leaf_area_index},
          {"tile_joint_grass_leaf_area_index", &c->tile_joint_grass_leaf_area_index},
          {"leaf_projection", &c->leaf_projection},
          {"profile_exponent", &c->profile_exponent},
          {"unmown_share", &c->unmown_share},
          {"unmown_height_min_m", &c->unmown_height_min_m},
          {"unmown_height_max_m", &c->unmown_height_max_m}};
}
}  // namespace

double CanopyConfig::leafAreaIndex(Material m) const {
  switch (m) {
    case Material::Grass:
      return grass_leaf_area_index;
    case Material::DryGrass:
      return dry_grass_leaf_area_index;
    case Material::TileJointGrass:
      return tile_joint_grass_leaf_area_index;
    default:
      return 0.0;
  }
}

bool CanopyConfig::validate(std::string* why) const {
  auto bad = [&](const std::string& w) {
    if (why) *why = "canopy config: " + w;
    return false;
  };
  for (double l : {grass_leaf_area_index, dry_grass_leaf_area_index,
                   tile_joint_grass_leaf_area_index})
    if (!(l >= 0 && l <= 20)) return bad("leaf area indices must be in [0, 20] m^2/m^2");
  if (!(leaf_projection > 0 && leaf_projection <= 1)) return bad("leaf_projection in (0, 1]");
  if (!(profile_exponent >= 0 && profile_exponent <= 4)) return bad("profile_exponent in [0, 4]");
  if (!(unmown_share >= 0 && unmown_share <= 1)) return bad("unmown_share in [0, 1]");
  // the raster stores canopies in mm as uint8
  if (!(unmown_height_min_m > 0 && unmown_height_min_m <= unmown_height_max_m &&
        unmown_height_max_m <= 0.25))
    return bad("unmown heights: 0 < unmown_height_min_m <= unmown_height_max_m <= 0.25 m");
  return true;
}

bool CanopyConfig::parse(const std::string& text, std::string* err) {
  KeyValueFile f;
  if (!f.parse(text, err)) return false;
  CanopyConfig next = *this;
  auto keys = canopyKeys(&next);
  std::string e;
  for (const auto& kv : f.values()) {
    if (kv.first == "volume" || kv.first == "edge_mixing") {
      bool* flag = kv.first == "volume" ? &next.volume : &next.edge_mixing;
      if (kv.second == "true" || kv.second == "1") {
        *flag = true;
      } else if (kv.second == "false" || kv.second == "0") {
        *flag = false;
      } else {
        e = kv.first + " must be true or false, not '" + kv.second + "'";
        break;
      }
      continue;
    }
    auto it = std::find_if(keys.begin(), keys.end(), [&](const std::pair<std::string, double*>& k) {
      return k.first == kv.first;
    });
    if (it == keys.end()) {
      e = "unknown key '" + kv.first + "'";
      break;
    }
    if (!f.getDouble(kv.first, it->second, &e)) break;
  }
  if (e.empty()) next.validate(&e);
  if (!e.empty()) {
    if (err) *err = e;
    return false;
  }
  *this = next;
  return true;
}

bool CanopyConfig::load(const std::string& path, std::string* err) {
  KeyValueFile f;
  std::string e;
  if (!f.load(path, &e) || !parse(f.toString(), &e)) {
    if (err) *err = path + ": " + e;
    return false;
  }
  return true;
}

std::string CanopyConfig::toString() const {
  CanopyConfig copy = *this;
  std::ostringstream os;
  os.precision(10);
  os << "volume: " << (volume ? "true" : "false") << "\n";
  os << "edge_mixing: " << (edge_mixing ? "true" : "false") << "\n";
  for (const auto& kv : canopyKeys(&copy)) os << kv.first << ": " << *kv.second << "\n";
  return os.str();
}

const char* materialName(Material m) {
  switch (m) {
    case Material::None:
      return "none";
    case Material::Asphalt:
      return "asphalt";
    case Material::ConcreteTile:
      return "concrete_tile";
    case Material::TileJointGrass:
      return "tile_joint_grass";
    case Material::Paint:
      return "paint";
    case Material::Grass:
      return "grass";
    case Material::DryGrass:
      return "dry_grass";
    case Material::Curb:
      return "curb";
    case Material::Wall:
      return "wall";
    case Material::TreeTrunk:
      return "tree_trunk";
    case Material::Bush:
      return "bush";
    case Material::Box:
      return "box";
    case Material::Column:
      return "column";
    case Material::Soil:
      return "soil";
    default:
      return "unknown";
  }
}

World::World(double x0, double y0, int nx, int ny, double resolution, Material fill)
    : x0_(x0), y0_(y0), res_(resolution), nx_(std::max(nx, 1)), ny_(std::max(ny, 1)) {
  mat_.assign(static_cast<size_t>(nx_) * ny_, fill);
  h_.assign(mat_.size(), 0.f);
  canopy_.assign(mat_.size(), 0);
}

bool World::inside(double x, double y) const {
  return x >= x0_ && y >= y0_ && x < x0_ + nx_ * res_ && y < y0_ + ny_ * res_;
}

bool World::cellOf(double x, double y, int* ix, int* iy) const {
  if (!std::isfinite(x) || !std::isfinite(y) || !inside(x, y)) return false;
  *ix = std::min(static_cast<int>((x - x0_) / res_), nx_ - 1);
  *iy = std::min(static_cast<int>((y - y0_) / res_), ny_ - 1);
  return true;
}

double World::heightAt(double x, double y) const {
  int ix, iy;
  return cellOf(x, y, &ix, &iy) ? h_[idx(ix, iy)] : 0.0;
}

double World::supportAt(double x, double y) const {
  int ix, iy;
  if (!cellOf(x, y, &ix, &iy)) return 0.0;
  return h_[idx(ix, iy)] - canopy_[idx(ix, iy)] * 0.001;
}

Material World::materialAt(double x, double y) const {
  int ix, iy;
  return cellOf(x, y, &ix, &iy) ? mat_[idx(ix, iy)] : Material::None;
}

Eigen::Vector3d World::normalAt(double x, double y) const {
  int ix, iy;
  if (!cellOf(x, y, &ix, &iy)) return Eigen::Vector3d::UnitZ();
  const double h = h_[idx(ix, iy)];
  auto nb = [&](int jx, int jy) {
    if (jx < 0 || jy < 0 || jx >= nx_ || jy >= ny_) return h;
    const double v = h_[idx(jx, jy)];
    return std::abs(v - h) > kStepThreshold ? h : v;
  };
  const double gx = (nb(ix + 1, iy) - nb(ix - 1, iy)) / (2 * res_);
  const double gy = (nb(ix, iy + 1) - nb(ix, iy - 1)) / (2 * res_);
  return Eigen::Vector3d(-gx, -gy, 1.0).normalized();
}

double World::patchField(double x, double y, int channel) const {
  static const double kCell[8] = {2.5, 7.0, 4.0, 3.0, 1.0, 9.0, 0.6, 12.0};
  const double cell = kCell[std::min(std::max(channel, 0), 7)];
  if (channel == 0) {
    // two octaves: patches of a few metres with finer mottling
    return 0.7 * valueNoise(x, y, cell, seed, 0) + 0.3 * valueNoise(x, y, cell * 0.3, seed, 100);
  }
  return valueNoise(x, y, cell, seed, channel);
}

void World::setCell(int ix, int iy, Material m, float height, float canopy) {
  if (ix < 0 || iy < 0 || ix >= nx_ || iy >= ny_) return;
  const size_t i = idx(ix, iy);
  mat_[i] = m;
  h_[i] = height;
  canopy_[i] = static_cast<uint8_t>(std::min(255.f, std::max(0.f, canopy * 1000.f + 0.5f)));
}

void World::fillRect(double x0, double y0, double x1, double y1, Material m, double height,
                     double canopy) {
  if (x1 < x0) std::swap(x0, x1);
  if (y1 < y0) std::swap(y0, y1);
  const int ix0 = std::max(0, static_cast<int>(std::ceil((x0 - x0_) / res_ - 0.5)));
  const int iy0 = std::max(0, static_cast<int>(std::ceil((y0 - y0_) / res_ - 0.5)));
  const int ix1 = std::min(nx_ - 1, static_cast<int>(std::floor((x1 - x0_) / res_ - 0.5)));
  const int iy1 = std::min(ny_ - 1, static_cast<int>(std::floor((y1 - y0_) / res_ - 0.5)));
  for (int iy = iy0; iy <= iy1; ++iy)
    for (int ix = ix0; ix <= ix1; ++ix)
      setCell(ix, iy, m, static_cast<float>(height), static_cast<float>(canopy));
}

void World::fillOrientedRect(double cx, double cy, double yaw, double length, double width,
                             Material m, double height, double canopy) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  const double ex = 0.5 * (std::abs(c) * length + std::abs(s) * width);
  const double ey = 0.5 * (std::abs(s) * length + std::abs(c) * width);
  int ix0, iy0, ix1, iy1;
  ix0 = std::max(0, static_cast<int>((cx - ex - x0_) / res_));
  iy0 = std::max(0, static_cast<int>((cy - ey - y0_) / res_));
  ix1 = std::min(nx_ - 1, static_cast<int>((cx + ex - x0_) / res_) + 1);
  iy1 = std::min(ny_ - 1, static_cast<int>((cy + ey - y0_) / res_) + 1);
  for (int iy = iy0; iy <= iy1; ++iy) {
    for (int ix = ix0; ix <= ix1; ++ix) {
      const double x = x0_ + (ix + 0.5) * res_ - cx, y = y0_ + (iy + 0.5) * res_ - cy;
      const double u = c * x + s * y, v = -s * x + c * y;
      if (std::abs(u) <= 0.5 * length && std::abs(v) <= 0.5 * width)
        setCell(ix, iy, m, static_cast<float>(height), static_cast<float>(canopy));
    }
  }
}

void World::addPrimitive(const Primitive& p) { prims_.push_back(p); }

size_t World::applyUnmownPatches(const CanopyConfig& c) {
  if (!(c.unmown_share > 0)) return 0;
  // Channel 5 (9 m cells): blobs of a few metres at its top quantile; channel 7 (12 m) sets
  // each blob's height, so neighbouring patches differ and one patch is roughly level.
  std::vector<std::pair<float, size_t>> field;
  for (int iy = 0; iy < ny_; ++iy)
    for (int ix = 0; ix < nx_; ++ix) {
      const size_t i = idx(ix, iy);
      if (mat_[i] != Material::Grass && mat_[i] != Material::DryGrass) continue;
      field.emplace_back(static_cast<float>(patchField(x0_ + (ix + 0.5) * res_,
                                                       y0_ + (iy + 0.5) * res_, 5)),
                         i);
    }
  const size_t n = static_cast<size_t>(std::llround(c.unmown_share * field.size()));
  if (n == 0) return 0;
  size_t raised = 0;
  std::nth_element(field.begin(), field.begin() + (n - 1), field.end(),
                   [](const std::pair<float, size_t>& a, const std::pair<float, size_t>& b) {
                     return a.first > b.first || (a.first == b.first && a.second < b.second);
                   });
  for (size_t k = 0; k < n; ++k) {
    const size_t i = field[k].second;
    const int ix = static_cast<int>(i % nx_), iy = static_cast<int>(i / nx_);
    const double g = patchField(x0_ + (ix + 0.5) * res_, y0_ + (iy + 0.5) * res_, 7);
    const double hc = c.unmown_height_min_m + std::min(std::max(g, 0.0), 1.0) *
                                                  (c.unmown_height_max_m - c.unmown_height_min_m);
    const double old = canopy_[i] * 0.001;
    if (hc <= old) continue;
    canopy_[i] = static_cast<uint8_t>(std::min(255.0, hc * 1000.0 + 0.5));
    h_[i] = static_cast<float>(h_[i] - old + canopy_[i] * 0.001);
    ++raised;
  }
  return raised;
}

void World::finalize() {
  bx_ = (nx_ + kBlock - 1) / kBlock;
  by_ = (ny_ + kBlock - 1) / kBlock;
  block_max_.assign(static_cast<size_t>(bx_) * by_, -1e9f);
  terrain_max_ = -1e9;
  for (int iy = 0; iy < ny_; ++iy) {
    for (int ix = 0; ix < nx_; ++ix) {
      float& b = block_max_[static_cast<size_t>(iy / kBlock) * bx_ + ix / kBlock];
      b = std::max(b, h_[idx(ix, iy)]);
    }
  }
  for (float b : block_max_) terrain_max_ = std::max(terrain_max_, static_cast<double>(b));
  px_ = std::max(1, static_cast<int>(std::ceil(nx_ * res_ / pcell_)));
  py_ = std::max(1, static_cast<int>(std::ceil(ny_ * res_ / pcell_)));
  pgrid_.assign(static_cast<size_t>(px_) * py_, {});
  pz_max_ = -1e9;
  for (uint32_t i = 0; i < prims_.size(); ++i) {
    const Primitive& p = prims_[i];
    const double ext =
        (p.type == Primitive::Type::Cylinder) ? p.half.x() : std::hypot(p.half.x(), p.half.y());
    pz_max_ = std::max(pz_max_, p.center.z() + p.half.z());
    const int gx0 = std::max(0, static_cast<int>((p.center.x() - ext - x0_) / pcell_));
    const int gy0 = std::max(0, static_cast<int>((p.center.y() - ext - y0_) / pcell_));
    const int gx1 = std::min(px_ - 1, static_cast<int>((p.center.x() + ext - x0_) / pcell_));
    const int gy1 = std::min(py_ - 1, static_cast<int>((p.center.y() + ext - y0_) / pcell_));
    for (int gy = gy0; gy <= gy1; ++gy)
      for (int gx = gx0; gx <= gx1; ++gx) pgrid_[static_cast<size_t>(gy) * px_ + gx].push_back(i);
  }
}

bool World::raycastTerrain(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double tmax,
                           double* t_out, Eigen::Vector3d* n_out, int* hx, int* hy,
                           double* depth_out) const {
  *depth_out = 0.0;
  if (nx_ <= 0 || block_max_.empty()) return false;
  if (d.z() >= 0 && o.z() > terrain_max_) return false;
  double ta = 0.0, tb = tmax;
  int axis0 = -1;
  if (!clip2D(o.x(), o.y(), d.x(), d.y(), x0_, y0_, x0_ + nx_ * res_, y0_ + ny_ * res_, &ta, &tb,
              &axis0))
    return false;
  // A ray that never gets below the highest terrain in range cannot hit it.
  if (d.z() < 0) {
    const double t_reach = (terrain_max_ - o.z()) / d.z();
    ta = std::max(ta, t_reach > 0 ? t_reach - 1e-6 : ta);
    if (t_reach > 0) axis0 = -2;  // entered from above, not through a face
  } else {
    const double t_leave = (terrain_max_ - o.z()) / std::max(d.z(), kEps);
    tb = std::min(tb, t_leave + 1e-6);
  }
  if (ta >= tb) return false;
  bool hit = false, abort = false;
  const double bs = kBlock * res_;
  const int sx = d.x() > 0 ? 1 : -1, sy = d.y() > 0 ? 1 : -1;
  const bool volume = canopy_cfg_.volume;
  const double G = canopy_cfg_.leaf_projection, pe = canopy_cfg_.profile_exponent + 1.0;
  const double mu = std::abs(d.z());
  // Optical depth is carried across cells (a beam that grazes one lawn edge and enters the next
  // keeps what it already lost); the threshold is drawn once, where the beam enters the canopy.
  bool entered = false;
  double tau = 0.0, tau_star = 0.0, t_enter = 0.0;
  // The solid top of a cell: its support where the canopy is a volume, else the canopy top.
  auto top_of_solid = [&](size_t i) {
    return volume && canopy_[i] > 0 && canopy_cfg_.leafAreaIndex(mat_[i]) > 0
               ? h_[i] - canopy_[i] * 0.001
               : static_cast<double>(h_[i]);
  };
  auto finish = [&](int ix, int iy, double t, const Eigen::Vector3d& n, double depth) {
    *t_out = t;
    *n_out = n;
    *hx = ix;
    *hy = iy;
    *depth_out = depth;
    hit = true;
    return false;
  };
  traverseGrid(o.x(), o.y(), d.x(), d.y(), x0_, y0_, bs, bx_, by_, ta, tb, axis0,
               [&](int bix, int biy, double t0, double t1, int baxis) {
                 const double zmin = std::min(o.z() + d.z() * t0, o.z() + d.z() * t1);
                 if (zmin > block_max_[static_cast<size_t>(biy) * bx_ + bix]) return true;
                 traverseGrid(
                     o.x(), o.y(), d.x(), d.y(), x0_, y0_, res_, nx_, ny_, t0, t1, baxis,
                     [&](int ix, int iy, double c0, double c1, int axis) {
                       if (ix / kBlock != bix || iy / kBlock != biy)
                         return true;  // numerical spill
                       const size_t i = idx(ix, iy);
                       const double top = h_[i];
                       const double c = volume ? canopy_[i] * 0.001 : 0.0;
                       const double lai = c > 0 ? canopy_cfg_.leafAreaIndex(mat_[i]) : 0.0;
                       const double h = top_of_solid(i);
                       const double z0 = o.z() + d.z() * c0;
                       auto envelope_normal = [&] {
                         return normalAt(x0_ + (ix + 0.5) * res_, y0_ + (iy + 0.5) * res_);
                       };
                       if (lai > 0 && z0 >= h) {
                         // the part of [c0, c1] inside the canopy slab [h, top]
                         double a = c0, b = c1;
                         if (mu > 1e-12) {
                           double ea = (top - o.z()) / d.z(), eb = (h - o.z()) / d.z();
                           if (ea > eb) std::swap(ea, eb);
                           a = std::max(a, ea);
                           b = std::min(b, eb);
                         } else if (z0 > top) {
                           b = a;
                         }
                         if (a < b) {
                           if (!entered) {
                             entered = true;
                             t_enter = a;
                             const Eigen::Vector3d pin = o + d * a;
                             const double u = latticeValue(
                                 static_cast<int64_t>(std::floor(pin.x() / 0.003)),
                                 static_cast<int64_t>(std::floor(pin.y() / 0.003)), seed, 8);
                             tau_star = -std::log(1.0 - u);  // Exp(1): Beer-Lambert gap law
                           }
                           // cumulative leaf area from the top down to depth zeta
                           auto L = [&](double zeta) {
                             return lai * std::pow(std::min(std::max(zeta / c, 0.0), 1.0), pe);
                           };
                           const double za = top - (o.z() + d.z() * a);
                           const double zb = top - (o.z() + d.z() * b);
                           // leaf area per metre at za: only a flat beam needs it (z constant)
                           const double density =
                               mu > 1e-6 ? 0.0
                                         : lai * pe / c *
                                               std::pow(std::min(std::max(za / c, 0.0), 1.0), pe - 1);
                           const double dtau = mu > 1e-6 ? G * std::abs(L(zb) - L(za)) / mu
                                                         : G * density * (b - a);
                           if (tau + dtau >= tau_star) {
                             const double need = tau_star - tau;
                             double t;
                             if (mu > 1e-6) {
                               const double l =
                                   std::max(0.0, L(za) + (d.z() < 0 ? 1 : -1) * need * mu / G);
                               const double zeta = c * std::pow(std::min(l / lai, 1.0), 1.0 / pe);
                               t = (top - zeta - o.z()) / d.z();
                             } else {
                               t = a + need / std::max(G * density, 1e-12);
                             }
                             t = std::min(std::max(t, a), b);
                             return finish(ix, iy, t, envelope_normal(), t - t_enter);
                           }
                           tau += dtau;
                         }
                       }
                       if (z0 < h) {
                         if (axis < 0) {
                           if (axis == -2) {  // came from above the block maxima exactly at c0
                             finish(ix, iy, c0, envelope_normal(), 0.0);
                           }
                           abort = true;  // origin below the surface: no valid return
                           return false;
                         }
                         const int jx = axis == 0 ? ix - sx : ix, jy = axis == 1 ? iy - sy : iy;
                         const bool in = jx >= 0 && jy >= 0 && jx < nx_ && jy < ny_;
                         // grass canopy edges are not solid faces: only the support can form a
                         // wall (against the neighbour's solid top once the canopy is a volume)
                         const double hp = in ? top_of_solid(idx(jx, jy)) : 0.0;
                         const double hs = top - canopy_[i] * 0.001;
                         const Eigen::Vector3d n =
                             hs - hp > kStepThreshold
                                 ? (axis == 0 ? Eigen::Vector3d(-sx, 0, 0)
                                              : Eigen::Vector3d(0, -sy, 0))
                                 : envelope_normal();
                         return finish(ix, iy, c0, n, entered ? c0 - t_enter : 0.0);
                       }
                       const double z1 = o.z() + d.z() * c1;
                       if (z1 < h) {
                         const double t = (h - o.z()) / d.z();
                         return finish(ix, iy, t, envelope_normal(), entered ? t - t_enter : 0.0);
                       }
                       return true;
                     });
                 return !hit && !abort;
               });
  return hit;
}

bool World::raycastPrims(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double tmax,
                         double* t_out, Eigen::Vector3d* n_out, Material* m_out) const {
  if (prims_.empty() || pgrid_.empty()) return false;
  if (d.z() >= 0 && o.z() > pz_max_) return false;
  double ta = 0.0, tb = tmax;
  int axis0 = -1;
  if (!clip2D(o.x(), o.y(), d.x(), d.y(), x0_, y0_, x0_ + px_ * pcell_, y0_ + py_ * pcell_, &ta,
              &tb, &axis0))
    return false;
  double best = tmax;
  bool hit = false;
  traverseGrid(o.x(), o.y(), d.x(), d.y(), x0_, y0_, pcell_, px_, py_, ta, tb, axis0,
               [&](int gx, int gy, double, double t1, int) {
                 for (uint32_t i : pgrid_[static_cast<size_t>(gy) * px_ + gx]) {
                   const Primitive& p = prims_[i];
                   double t;
                   Eigen::Vector3d n;
                   bool ok = false;
                   switch (p.type) {
                     case Primitive::Type::Box:
                       ok = rayBox(p, o, d, &t, &n);
                       break;
                     case Primitive::Type::Cylinder:
                       ok = rayCylinder(p, o, d, &t, &n);
                       break;
                     case Primitive::Type::Ellipsoid:
                       ok = rayEllipsoid(p, o, d, &t, &n);
                       break;
                   }
                   if (ok && t < best) {
                     best = t;
                     *n_out = n;
                     *m_out = p.material;
                     hit = true;
                   }
                 }
                 return !(hit && best <= t1);
               });
  if (hit) *t_out = best;
  return hit;
}

bool World::raycast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_range,
                    RayHit* hit) const {
  const double len = dir.norm();
  if (!(len > kEps) || !origin.allFinite() || !std::isfinite(len) || !(max_range > 0)) return false;
  const Eigen::Vector3d d = dir / len;
  double tp = kInf, tt = kInf;
  Eigen::Vector3d np, nt;
  Material mp = Material::None;
  int hx = 0, hy = 0;
  const bool hp = raycastPrims(origin, d, max_range, &tp, &np, &mp);
  double depth = 0.0;
  const bool ht = raycastTerrain(origin, d, hp ? tp : max_range, &tt, &nt, &hx, &hy, &depth);
  if (!hp && !ht) return false;
  if (ht && (!hp || tt <= tp)) {
    hit->range = tt;
    hit->normal = nt;
    hit->material = mat_[idx(hx, hy)];
    hit->canopy_depth = depth;
  } else {
    hit->range = tp;
    hit->normal = np;
    hit->material = mp;
    hit->canopy_depth = 0.0;
  }
  if (hit->normal.dot(d) > 0) hit->normal = -hit->normal;
  const Eigen::Vector3d p = origin + d * hit->range;
  hit->variation = patchField(p.x(), p.y(), 0);
  hit->wetness = patchField(p.x(), p.y(), 1);
  return true;
}

bool World::raycast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_range,
                    double* range, Eigen::Vector3d* normal, Material* material) const {
  RayHit h;
  if (!raycast(origin, dir, max_range, &h)) return false;
  if (range) *range = h.range;
  if (normal) *normal = h.normal;
  if (material) *material = h.material;
  return true;
}

// ------------------------------------------------------------------ truth file
namespace {
const char* kMagic = "VEGNAV_TRUTH";
const char* kPrimType[3] = {"box", "cylinder", "ellipsoid"};
}  // namespace

bool World::writeTruth(const std::string& path, std::string* err) const {
  std::ostringstream hdr;
  hdr.precision(10);
  hdr << kMagic << " 1\n";
  hdr << "# vegetation_nav simulator ground truth. After the line 'end_header': size_x*size_y\n"
      << "# uint8 material ids, then size_x*size_y float32 (little endian) surface heights [m],\n"
      << "# both row major with x fastest; cell (ix,iy) covers origin + [ix,ix+1)*resolution.\n";
  hdr << "scenario: " << scenario << "\nseed: " << seed << "\n";
  hdr << "origin_x: " << x0_ << "\norigin_y: " << y0_ << "\nresolution: " << res_ << "\n";
  hdr << "size_x: " << nx_ << "\nsize_y: " << ny_ << "\n";
  hdr << "frame: map\n";
  if (has_goal) hdr << "goal_x: " << goal_x << "\ngoal_y: " << goal_y << "\n";
  for (int m = 0; m < static_cast<int>(Material::Count); ++m) {
    const Material mm = static_cast<Material>(m);
    hdr << "material_" << m << ": " << materialName(mm)
        << (isVegetation(mm) ? " vegetation"
            : isStreet(mm)   ? " street"
                             : " other")
        << "\n";
  }
  hdr << "primitives: " << prims_.size() << "\n";
  for (const Primitive& p : prims_) {
    hdr << "primitive: " << kPrimType[static_cast<int>(p.type)] << " "
        << static_cast<int>(p.material) << " " << p.center.x() << " " << p.center.y() << " "
        << p.center.z() << " " << p.half.x() << " " << p.half.y() << " " << p.half.z() << " "
        << p.yaw << "\n";
  }
  hdr << "end_header\n";
  std::string data = hdr.str();
  const size_t n = mat_.size();
  const size_t off = data.size();
  data.resize(off + n + n * 4);
  std::memcpy(&data[off], mat_.data(), n);
  for (size_t i = 0; i < n; ++i) {
    uint32_t u;
    std::memcpy(&u, &h_[i], 4);
    char* q = &data[off + n + 4 * i];
    q[0] = static_cast<char>(u & 0xff);
    q[1] = static_cast<char>((u >> 8) & 0xff);
    q[2] = static_cast<char>((u >> 16) & 0xff);
    q[3] = static_cast<char>((u >> 24) & 0xff);
  }
  return writeFileAtomic(path, data, err);
}

bool World::readTruth(const std::string& path, std::string* err) {
  auto fail = [&](const std::string& why) {
    if (err) *err = path + ": " + why;
    return false;
  };
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail("cannot open");
  std::string line;
  if (!std::getline(in, line) || line.rfind(kMagic, 0) != 0) return fail("not a truth file");
  std::string kv;
  std::vector<Primitive> prims;
  bool ended = false;
  while (std::getline(in, line)) {
    if (line == "end_header") {
      ended = true;
      break;
    }
    if (line.rfind("primitive: ", 0) == 0) {
      std::istringstream ss(line.substr(11));
      std::string type;
      int m;
      Primitive p;
      if (!(ss >> type >> m >> p.center.x() >> p.center.y() >> p.center.z() >> p.half.x() >>
            p.half.y() >> p.half.z() >> p.yaw) ||
          m < 0 || m >= static_cast<int>(Material::Count))
        return fail("bad primitive line: " + line);
      if (type == "box")
        p.type = Primitive::Type::Box;
      else if (type == "cylinder")
        p.type = Primitive::Type::Cylinder;
      else if (type == "ellipsoid")
        p.type = Primitive::Type::Ellipsoid;
      else
        return fail("bad primitive type: " + type);
      p.material = static_cast<Material>(m);
      prims.push_back(p);
      continue;
    }
    if (line.rfind("material_", 0) == 0) continue;
    kv += line + "\n";
  }
  if (!ended) return fail("truncated header");
  KeyValueFile f;
  std::string e;
  if (!f.parse(kv, &e)) return fail(e);
  double x0, y0, res;
  long nx, ny, sd = 0;
  if (!f.getDouble("origin_x", &x0, &e) || !f.getDouble("origin_y", &y0, &e) ||
      !f.getDouble("resolution", &res, &e) || !f.getInt("size_x", &nx, &e) ||
      !f.getInt("size_y", &ny, &e))
    return fail(e);
  if (!(res > 0) || nx <= 0 || ny <= 0 || nx * ny > 400000000L) return fail("bad raster size");
  f.getInt("seed", &sd, &e);
  World w(x0, y0, static_cast<int>(nx), static_cast<int>(ny), res, Material::None);
  w.seed = static_cast<uint64_t>(sd);
  f.getString("scenario", &w.scenario, &e);
  if (f.has("goal_x")) {
    w.has_goal = f.getDouble("goal_x", &w.goal_x, &e) && f.getDouble("goal_y", &w.goal_y, &e);
  }
  const size_t n = w.mat_.size();
  std::string buf(n * 5, '\0');
  in.read(&buf[0], static_cast<std::streamsize>(buf.size()));
  if (static_cast<size_t>(in.gcount()) != buf.size()) return fail("truncated raster data");
  for (size_t i = 0; i < n; ++i) {
    const uint8_t m = static_cast<uint8_t>(buf[i]);
    if (m >= static_cast<uint8_t>(Material::Count)) return fail("bad material id in raster");
    w.mat_[i] = static_cast<Material>(m);
    const unsigned char* q = reinterpret_cast<const unsigned char*>(&buf[n + 4 * i]);
    const uint32_t u = q[0] | (q[1] << 8) | (q[2] << 16) | (static_cast<uint32_t>(q[3]) << 24);
    float h;
    std::memcpy(&h, &u, 4);
    if (!std::isfinite(h)) return fail("non-finite height in raster");
    w.h_[i] = h;
  }
  for (const Primitive& p : prims) w.addPrimitive(p);
  w.finalize();
  *this = std::move(w);
  return true;
}

}  // namespace sim
}  // namespace vegetation_nav
