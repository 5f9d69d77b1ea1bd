#include <algorithm>
#include <cmath>
#include <random>

#include "vegetation_nav/core/sim/scenarios.hpp"

namespace vegetation_nav {
namespace sim {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kCurb = 0.12;  // [m] curb height

class Builder {
 public:
  Builder(const std::string& name, uint64_t seed, double x0, double y0, double x1, double y1,
          double res)
      : w(x0, y0, static_cast<int>(std::ceil((x1 - x0) / res)),
          static_cast<int>(std::ceil((y1 - y0) / res)), res, Material::Soil),
        rng(seed * 7919 + 17) {
    w.scenario = name;
    w.seed = seed;
    // default ground: bare soil at height 0 (outside everything built)
  }
  double uni(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }

  // Grass of varying height, density and dryness on support height `support`.
  void lawn(double x0, double y0, double x1, double y1, double support, double canopy = 0.05) {
    if (x1 < x0) std::swap(x0, x1);
    if (y1 < y0) std::swap(y0, y1);
    int ix0, iy0, ix1, iy1;
    clampCells(x0, y0, x1, y1, &ix0, &iy0, &ix1, &iy1);
    for (int iy = iy0; iy <= iy1; ++iy) {
      for (int ix = ix0; ix <= ix1; ++ix) {
        const double x = cx(ix), y = cy(iy);
        const double dry = w.patchField(x, y, 3);
        const Material m = dry > 0.70 ? Material::DryGrass : Material::Grass;
        const double c = canopy * (0.6 + 0.8 * w.patchField(x, y, 2)) + jitter(ix, iy) * 0.006;
        w.setCell(ix, iy, m, static_cast<float>(support + std::max(0.01, c)),
                  static_cast<float>(std::max(0.01, c)));
      }
    }
  }
  // A lawn whose support rises linearly from h0 at y0 to h1 at y1 (driveway ramp onto a lawn).
  void lawnRampY(double x0, double x1, double y0, double y1, double h0, double h1) {
    const int n = std::max(1, static_cast<int>(std::abs(y1 - y0) / w.resolution()));
    for (int k = 0; k < n; ++k) {
      const double ya = y0 + (y1 - y0) * k / n, yb = y0 + (y1 - y0) * (k + 1) / n;
      lawn(x0, ya, x1, yb, h0 + (h1 - h0) * (k + 0.5) / n, 0.04);
    }
  }
  void paved(double x0, double y0, double x1, double y1, Material m, double h) {
    w.fillRect(x0, y0, x1, y1, m, h);
  }
  // Concrete tiles of `tile` m with grass-grown joints (one raster cell wide).
  void tiles(double x0, double y0, double x1, double y1, double h, double tile = 0.4,
             double joint_share = 0.5) {
    if (x1 < x0) std::swap(x0, x1);
    if (y1 < y0) std::swap(y0, y1);
    int ix0, iy0, ix1, iy1;
    clampCells(x0, y0, x1, y1, &ix0, &iy0, &ix1, &iy1);
    const double r = w.resolution();
    for (int iy = iy0; iy <= iy1; ++iy) {
      for (int ix = ix0; ix <= ix1; ++ix) {
        const double u = cx(ix) - x0, v = cy(iy) - y0;
        const bool joint = std::fmod(u, tile) < r || std::fmod(v, tile) < r;
        if (joint && w.patchField(cx(ix), cy(iy), 4) < joint_share) {
          w.setCell(ix, iy, Material::TileJointGrass, static_cast<float>(h + 0.01), 0.01f);
        } else {
          w.setCell(ix, iy, Material::ConcreteTile, static_cast<float>(h), 0.f);
        }
      }
    }
  }
  void curbX(double x0, double x1, double y0, double y1) {
    w.fillRect(x0, y0, x1, y1, Material::Curb, kCurb);
  }
  // Dashed centre line along x.
  void dashedX(double x0, double x1, double y, double h = 0.0) {
    for (double x = x0; x < x1; x += 6.0)
      w.fillRect(x, y - 0.06, std::min(x + 3.0, x1), y + 0.06, Material::Paint, h);
  }
  void dashedY(double y0, double y1, double x, double h = 0.0) {
    for (double y = y0; y < y1; y += 6.0)
      w.fillRect(x - 0.06, y, x + 0.06, std::min(y + 3.0, y1), Material::Paint, h);
  }
  void tree(double x, double y) {
    Primitive t;
    t.type = Primitive::Type::Cylinder;
    t.material = Material::TreeTrunk;
    const double r = uni(0.12, 0.3), hgt = uni(2.5, 4.0);
    const double g = w.heightAt(x, y);
    t.half = Eigen::Vector3d(r, r, 0.5 * hgt);
    t.center = Eigen::Vector3d(x, y, g - 0.05 + 0.5 * hgt);
    w.addPrimitive(t);
    Primitive c;
    c.type = Primitive::Type::Ellipsoid;
    c.material = Material::Bush;
    const double cr = uni(1.5, 2.8);
    c.half = Eigen::Vector3d(cr, cr * uni(0.8, 1.2), cr * 0.8);
    c.center = Eigen::Vector3d(x, y, g + hgt + 0.5 * cr);
    c.yaw = uni(0, kPi);
    w.addPrimitive(c);
  }
  void bush(double x, double y) {
    Primitive b;
    b.type = Primitive::Type::Ellipsoid;
    b.material = Material::Bush;
    const double r = uni(0.4, 1.0);
    b.half = Eigen::Vector3d(r, r * uni(0.7, 1.3), r * uni(0.5, 0.8));
    b.center = Eigen::Vector3d(x, y, w.heightAt(x, y) + 0.5 * b.half.z());
    b.yaw = uni(0, kPi);
    w.addPrimitive(b);
  }
  void box(double x, double y, double size, Material m = Material::Box, double yaw = 0.0,
           double height = -1) {
    Primitive b;
    b.type = Primitive::Type::Box;
    b.material = m;
    const double hz = height > 0 ? height : size;
    b.half = Eigen::Vector3d(0.5 * size, 0.5 * size, 0.5 * hz);
    b.center = Eigen::Vector3d(x, y, w.supportAt(x, y) + 0.5 * hz);
    b.yaw = yaw;
    w.addPrimitive(b);
  }
  void building(double x0, double y0, double x1, double y1, double height) {
    Primitive b;
    b.type = Primitive::Type::Box;
    b.material = Material::Wall;
    b.half = Eigen::Vector3d(0.5 * std::abs(x1 - x0), 0.5 * std::abs(y1 - y0), 0.5 * height);
    b.center = Eigen::Vector3d(0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.5 * height);
    w.addPrimitive(b);
  }
  void column(double x, double y, double r = 0.2, double h = 3.0) {
    Primitive c;
    c.type = Primitive::Type::Cylinder;
    c.material = Material::Column;
    c.half = Eigen::Vector3d(r, r, 0.5 * h);
    c.center = Eigen::Vector3d(x, y, w.supportAt(x, y) + 0.5 * h);
    w.addPrimitive(c);
  }
  // A negative obstacle: soil trench `depth` below 0.
  void ditch(double x0, double y0, double x1, double y1, double depth) {
    w.fillRect(x0, y0, x1, y1, Material::Soil, -depth);
  }
  // Scatter `n` trees / bushes in a rectangle, avoiding the band |y - keep_y| < keep.
  void scatter(int n, double x0, double y0, double x1, double y1, bool trees) {
    for (int i = 0; i < n; ++i) {
      const double x = uni(x0, x1), y = uni(y0, y1);
      if (trees)
        tree(x, y);
      else
        bush(x, y);
    }
  }

  World w;
  std::mt19937_64 rng;

 private:
  double cx(int ix) const { return w.originX() + (ix + 0.5) * w.resolution(); }
  double cy(int iy) const { return w.originY() + (iy + 0.5) * w.resolution(); }
  void clampCells(double x0, double y0, double x1, double y1, int* ix0, int* iy0, int* ix1,
                  int* iy1) const {
    const double r = w.resolution();
    *ix0 = std::max(0, static_cast<int>(std::ceil((x0 - w.originX()) / r - 0.5)));
    *iy0 = std::max(0, static_cast<int>(std::ceil((y0 - w.originY()) / r - 0.5)));
    *ix1 = std::min(w.sizeX() - 1, static_cast<int>(std::floor((x1 - w.originX()) / r - 0.5)));
    *iy1 = std::min(w.sizeY() - 1, static_cast<int>(std::floor((y1 - w.originY()) / r - 0.5)));
  }
  double jitter(int ix, int iy) const {
    uint64_t h = (static_cast<uint64_t>(ix) * 0x9E3779B97F4A7C15ull) ^
                 (static_cast<uint64_t>(iy) * 0xC2B2AE3D27D4EB4Full) ^
                 (w.seed * 0x165667B19E3779F9ull);
    h ^= h >> 29;
    h *= 0xBF58476D1CE4E5B9ull;
    h ^= h >> 32;
    return static_cast<double>(h & 0xFFFF) / 65535.0 * 2.0 - 1.0;
  }
};

// Appends a straight leg to (x, y), split into pieces of about `halt_every` m with a halt at
// the end of each piece (0 = no halts). The first waypoint of `path` must exist.
void leg(std::vector<Waypoint>* path, double x, double y, double speed, double halt_every,
         bool halt_at_end = false) {
  const Waypoint a = path->back();
  const double d = std::hypot(x - a.x, y - a.y);
  const int n = halt_every > 0 ? std::max(1, static_cast<int>(std::round(d / halt_every))) : 1;
  for (int k = 1; k <= n; ++k) {
    Waypoint p;
    p.x = a.x + (x - a.x) * k / n;
    p.y = a.y + (y - a.y) * k / n;
    p.speed = speed;
    p.halt = halt_every > 0 || (halt_at_end && k == n);
    path->push_back(p);
  }
}

void start(std::vector<Waypoint>* path, double x, double y) {
  Waypoint p;
  p.x = x;
  p.y = y;
  p.speed = 0.0;
  path->push_back(p);
}

// Training (paper Fig. 5a): a straight street (6 m asphalt, 12 cm curbs, dashed centre line)
// with a lawn beside it; the robot halts every ~4 m for a sweep and leaves the street for the
// lawn via one lowered curb and comes back via another, so its wheels traverse both classes.
void buildTraining(Builder& b, Scenario* s, double v, bool test_variant) {
  (void)test_variant;
  const double lawn_w = b.uni(14, 20);
  const double xa = b.uni(8, 12), xb = xa + b.uni(20, 24);
  const double xt = b.uni(44, 50);  // the street turns into a tiled pedestrian zone here
  b.paved(-15, -3, xt, 3, Material::Asphalt, 0.0);
  // Clean joints where the wheels roll: like the paper's training area (street and lawn), so
  // that a paved vibration label never lands on grass growing between tiles. The joint-share
  // draw is kept so that the rest of the layout stays the same for a seed.
  const double tile = b.uni(0.3, 0.5);
  (void)b.uni(0.3, 0.7);
  b.tiles(xt, -3, 75, 3, 0.0, tile, 0.0);
  b.dashedX(-15 + b.uni(0, 3), xt - 1, 0.0);
  b.curbX(-15, 75, -3.15, -3.0);
  b.tiles(-15, -5.5, 75, -3.15, kCurb);
  for (double x = -12; x < 72; x += b.uni(12, 20))
    b.building(x, -12, x + b.uni(8, 11), -6.5, b.uni(4, 9));
  b.curbX(-15, 75, 3.0, 3.15);
  b.lawn(-15, 3.15, 75, 3.0 + lawn_w, kCurb);
  for (double x : {xa, xb}) {  // lowered curb: the lawn ramps down to the street
    b.lawnRampY(x, x + 3.0, 3.0, 4.4, 0.0, kCurb);
    // zebra crossing leading to it: 0.5 m bars across the street, the robot drives over them
    for (double y = -2.75; y < 2.8; y += 1.0)
      b.paved(x - 0.5, y, x + 3.5, y + 0.5, Material::Paint, 0.0);
  }
  b.scatter(8, -12, 11.5, 72, 3.0 + lawn_w - 1, true);
  b.scatter(10, -12, 10.5, 72, 3.0 + lawn_w - 1, false);
  for (int i = 0; i < 4; ++i) b.box(b.uni(-10, 70), b.uni(-5.0, -4.0), b.uni(0.4, 0.7));
  const double dx = b.uni(-10, 60);
  b.ditch(dx, 3.0 + lawn_w - 1.4, dx + 6.0, 3.0 + lawn_w - 0.8, 0.3);
  auto& p = s->path;
  const double ys = -1.2 + b.uni(-0.2, 0.2), yl = 7.0 + b.uni(-0.5, 0.5);
  start(&p, -10, ys);
  leg(&p, xa + 1.5, ys, v, 4.0);
  leg(&p, xa + 1.5, yl, v, 4.0);
  leg(&p, xb + 1.5, yl, v, 4.0);
  leg(&p, xb + 1.5, ys, v, 4.0);
  leg(&p, 70, ys, v, 4.0);
  s->info.platform = "pioneer2at";
}

// Test (paper Fig. 5b): a different place: a tiled footpath through lawns, an asphalt car park
// with white parking markings, benches and columns.
void buildTest(Builder& b, Scenario* s, double v) {
  const double py = b.uni(-1.8, -1.2);
  b.lawn(-10, -20, 70, 20, 0.0, 0.05);
  b.tiles(-10, py, 70, py + 3.0, 0.0, b.uni(0.3, 0.5), b.uni(0.3, 0.7));
  const double cx0 = b.uni(28, 32);
  b.paved(cx0, -18, cx0 + 26, py - 1.0, Material::Asphalt, 0.0);
  for (double x = cx0 + 1; x < cx0 + 26; x += 2.5)  // parking bays
    b.paved(x, -18 + 1, x + 0.12, -18 + 6, Material::Paint, 0.0);
  b.paved(cx0, py - 1.0, cx0 + 26, py - 0.85, Material::Curb, 0.0);
  b.scatter(10, -8, 9, 68, 19, true);
  b.scatter(12, -8, 8, 68, 19, false);
  b.scatter(4, -8, -19, cx0 - 3, -10, true);
  for (int i = 0; i < 5; ++i) b.column(b.uni(0, 60), py + 3.6, 0.2, 3.0);
  for (int i = 0; i < 4; ++i) b.box(b.uni(0, 25), py - 0.8, 0.5, Material::Box, 0, 0.45);
  b.building(-8, -19, 20, -12, 7);
  auto& p = s->path;
  const double yc = py + 1.5;
  const double x1 = b.uni(16, 20), x2 = x1 + b.uni(16, 20), x3 = cx0 + 22;
  start(&p, -6, yc);
  leg(&p, x1, yc, v, 4.0);
  leg(&p, x1, 6.0, v, 4.0);
  leg(&p, x2, 6.0, v, 4.0);
  leg(&p, x2, yc, v, 4.0);
  leg(&p, x3, yc, v, 4.0);
  leg(&p, x3, py - 5.5, v, 4.0);
  leg(&p, cx0 + 3, py - 5.5, v, 4.0);
  s->info.platform = "pioneer2at";
}

// Vibration: a 50 m street-only track (25 m asphalt, 25 m tiles) and a 50 m vegetation-only
// track, driven in laps at several speeds; asphalt connectors at both ends.
void buildVibration(Builder& b, Scenario* s) {
  b.lawn(-10, 5.5, 60, 16, 0.0, 0.05);
  b.paved(-10, -1.5, 25, 1.5, Material::Asphalt, 0.0);
  b.tiles(25, -1.5, 60, 1.5, 0.0, 0.4, 0.4);
  b.paved(-8, 1.5, -2, 8.5, Material::Asphalt, 0.0);
  b.paved(52, 1.5, 58, 8.5, Material::Asphalt, 0.0);
  b.paved(-10, 8.5, -2, 11.5, Material::Asphalt, 0.0);
  b.paved(52, 8.5, 60, 11.5, Material::Asphalt, 0.0);
  b.scatter(6, 0, 13, 50, 16, true);
  auto& p = s->path;
  start(&p, -5, 0.0);
  const double conn = 0.4;
  for (double v : {0.2, 0.4, 0.6, 0.8, 1.0, 1.2}) {
    leg(&p, 0, 0.0, conn, 0);
    leg(&p, 50, 0.0, v, 0);  // street track
    leg(&p, 55, 0.0, conn, 0);
    leg(&p, 55, 10.0, conn, 0);
    leg(&p, 50, 10.0, conn, 0);
    leg(&p, 0, 10.0, v, 0);  // vegetation track
    leg(&p, -5, 10.0, conn, 0);
    leg(&p, -5, 0.0, conn, 0);
  }
  s->info.platform = "pioneer2at";
}

// Campus (paper Sec. VI-C): a ~490 m loop of 6 m streets with curbs, sidewalks, lawns, trees
// and buildings; Powerbot at a fixed -20 deg tilt.
void buildCampus(Builder& b, Scenario* s, double v) {
  const double hx = 77.5 + b.uni(-2, 2), hy = 49.5 + b.uni(-1.5, 1.5);
  // outside: lawns, then buildings
  b.lawn(-hx - 18, -hy - 18, hx + 18, hy + 18, kCurb, 0.05);
  // streets (asphalt ring) with curbs and sidewalks both sides
  auto ring = [&](double o, double o2, Material m, double h, bool tiled) {
    const double rects[4][4] = {{-hx - o2, -hy - o2, hx + o2, -hy - o},
                                {-hx - o2, hy + o, hx + o2, hy + o2},
                                {-hx - o2, -hy - o2, -hx - o, hy + o2},
                                {hx + o, -hy - o2, hx + o2, hy + o2}};
    for (const auto& r : rects) {
      if (tiled)
        b.tiles(r[0], r[1], r[2], r[3], h, 0.4, 0.4);
      else
        b.paved(r[0], r[1], r[2], r[3], m, h);
    }
  };
  ring(5.3, 7.3, Material::ConcreteTile, kCurb, true);  // outer sidewalk
  b.paved(-hx - 3, -hy - 3, hx + 3, hy + 3, Material::Asphalt, 0.0);
  b.lawn(-hx + 3.15, -hy + 3.15, hx - 3.15, hy - 3.15, kCurb, 0.05);
  b.tiles(-20, -10, 20, 10, kCurb, 0.5, 0.5);
  // curbs: outer and inner edge of the street
  b.paved(-hx - 3.15, -hy - 3.15, hx + 3.15, -hy - 3.0, Material::Curb, kCurb);
  b.paved(-hx - 3.15, hy + 3.0, hx + 3.15, hy + 3.15, Material::Curb, kCurb);
  b.paved(-hx - 3.15, -hy - 3.15, -hx - 3.0, hy + 3.15, Material::Curb, kCurb);
  b.paved(hx + 3.0, -hy - 3.15, hx + 3.15, hy + 3.15, Material::Curb, kCurb);
  b.paved(-hx + 3.0, -hy + 3.0, hx - 3.0, -hy + 3.15, Material::Curb, kCurb);
  b.paved(-hx + 3.0, hy - 3.15, hx - 3.0, hy - 3.0, Material::Curb, kCurb);
  b.paved(-hx + 3.0, -hy + 3.0, -hx + 3.15, hy - 3.0, Material::Curb, kCurb);
  b.paved(hx - 3.15, -hy + 3.0, hx - 3.0, hy - 3.0, Material::Curb, kCurb);
  b.dashedX(-hx + 3, hx - 3, -hy);
  b.dashedX(-hx + 3, hx - 3, hy);
  b.dashedY(-hy + 3, hy - 3, -hx);
  b.dashedY(-hy + 3, hy - 3, hx);
  b.ditch(30, 15, 45, 16.5, 0.3);
  // trees along the inner lawn, bushes, benches, columns at the plaza
  for (double x = -hx + 10; x < hx - 8; x += b.uni(9, 14)) {
    b.tree(x, -hy + 7 + b.uni(0, 2));
    b.tree(x + b.uni(-2, 2), hy - 7 - b.uni(0, 2));
  }
  b.scatter(25, -hx + 10, -hy + 12, hx - 10, hy - 12, false);
  for (int i = 0; i < 8; ++i) b.column(-18 + i * 5, 11.5, 0.25, 3.5);
  for (int i = 0; i < 6; ++i) b.box(b.uni(-15, 15), b.uni(-8, 8), 0.6, Material::Box, b.uni(0, 1));
  // buildings outside the loop
  for (double x = -hx; x < hx - 10; x += b.uni(22, 30)) {
    b.building(x, -hy - 17, x + b.uni(12, 18), -hy - 10, b.uni(6, 15));
    b.building(x + 5, hy + 10, x + 5 + b.uni(12, 18), hy + 17, b.uni(6, 15));
  }
  b.building(-hx - 17, -20, -hx - 10, 20, 10);
  b.building(hx + 10, -25, hx + 17, 15, 12);
  // counter-clockwise loop on the right lane (1.5 m inside the centre line), rounded corners
  auto& p = s->path;
  const double lx = hx - 1.5, ly = hy - 1.5, r = 5.0;
  start(&p, -lx + r, -ly);
  const double cxs[4] = {lx - r, lx - r, -lx + r, -lx + r};
  const double cys[4] = {-ly + r, ly - r, ly - r, -ly + r};
  const double a0[4] = {-kPi / 2, 0, kPi / 2, kPi};
  for (int c = 0; c < 4; ++c) {
    leg(&p, cxs[c] + r * std::cos(a0[c]), cys[c] + r * std::sin(a0[c]), v, 0);
    for (int k = 1; k <= 6; ++k) {
      const double a = a0[c] + kPi / 2 * k / 6;
      leg(&p, cxs[c] + r * std::cos(a), cys[c] + r * std::sin(a), v, 0);
    }
  }
  s->info.platform = "powerbot";
}

// The navigation street's centreline: the corners of `corners` rounded with radius `r` (arcs
// sampled every ~0.5 m).
std::vector<Eigen::Vector2d> roundedPolyline(const std::vector<Eigen::Vector2d>& corners,
                                             double r) {
  std::vector<Eigen::Vector2d> out{corners.front()};
  for (size_t i = 1; i + 1 < corners.size(); ++i) {
    const Eigen::Vector2d d1 = (corners[i] - corners[i - 1]).normalized();
    const Eigen::Vector2d d2 = (corners[i + 1] - corners[i]).normalized();
    const double turn = std::atan2(d1.x() * d2.y() - d1.y() * d2.x(), d1.dot(d2));  // left > 0
    const Eigen::Vector2d a = corners[i] - r * std::tan(0.5 * std::abs(turn)) * d1;
    const Eigen::Vector2d c = a + (turn > 0 ? r : -r) * Eigen::Vector2d(-d1.y(), d1.x());
    const double a0 = std::atan2(a.y() - c.y(), a.x() - c.x());
    const int n = std::max(2, static_cast<int>(std::ceil(r * std::abs(turn) / 0.5)));
    for (int k = 0; k <= n; ++k) {
      const double t = a0 + turn * k / n;
      out.push_back(c + r * Eigen::Vector2d(std::cos(t), std::sin(t)));
    }
  }
  out.push_back(corners.back());
  return out;
}

// A street along a polyline: asphalt within `half_width` of the centreline (a dashed paint
// line on it), a curb band of `curb` m beyond; the lawn (support kCurb) stays outside.
void streetAlong(Builder& b, const std::vector<Eigen::Vector2d>& line, double half_width,
                 double curb) {
  World& w = b.w;
  const double res = w.resolution(), reach = half_width + curb;
  Eigen::Vector2d lo = line.front(), hi = line.front();
  for (const auto& q : line) {
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  const int ix0 = std::max(0, static_cast<int>((lo.x() - reach - w.originX()) / res));
  const int iy0 = std::max(0, static_cast<int>((lo.y() - reach - w.originY()) / res));
  const int ix1 = std::min(w.sizeX() - 1, static_cast<int>((hi.x() + reach - w.originX()) / res));
  const int iy1 = std::min(w.sizeY() - 1, static_cast<int>((hi.y() + reach - w.originY()) / res));
  if (ix1 < ix0 || iy1 < iy0) return;
  const int nx = ix1 - ix0 + 1, ny = iy1 - iy0 + 1;
  // distance of each cell centre to the centreline and the arc length of its closest point
  std::vector<float> dist(static_cast<size_t>(nx) * ny, 1e9f), arc(dist.size(), 0.f);
  double s0 = 0.0;
  for (size_t k = 0; k + 1 < line.size(); ++k) {
    const Eigen::Vector2d a = line[k], d = line[k + 1] - line[k];
    const double len = d.norm();
    const Eigen::Vector2d slo = a.cwiseMin(line[k + 1]), shi = a.cwiseMax(line[k + 1]);
    const int jx0 = std::max(ix0, static_cast<int>((slo.x() - reach - w.originX()) / res));
    const int jy0 = std::max(iy0, static_cast<int>((slo.y() - reach - w.originY()) / res));
    const int jx1 = std::min(ix1, static_cast<int>((shi.x() + reach - w.originX()) / res) + 1);
    const int jy1 = std::min(iy1, static_cast<int>((shi.y() + reach - w.originY()) / res) + 1);
    for (int iy = jy0; iy <= jy1; ++iy) {
      for (int ix = jx0; ix <= jx1; ++ix) {
        const Eigen::Vector2d q(w.originX() + (ix + 0.5) * res, w.originY() + (iy + 0.5) * res);
        const double t = len > 0 ? std::min(1.0, std::max(0.0, (q - a).dot(d) / (len * len))) : 0.0;
        const double e = (a + t * d - q).norm();
        const size_t i = static_cast<size_t>(iy - iy0) * nx + (ix - ix0);
        if (e < dist[i]) {
          dist[i] = static_cast<float>(e);
          arc[i] = static_cast<float>(s0 + t * len);
        }
      }
    }
    s0 += len;
  }
  for (int iy = iy0; iy <= iy1; ++iy) {
    for (int ix = ix0; ix <= ix1; ++ix) {
      const size_t i = static_cast<size_t>(iy - iy0) * nx + (ix - ix0);
      if (dist[i] > reach) continue;
      if (dist[i] > half_width)
        w.setCell(ix, iy, Material::Curb, static_cast<float>(kCurb));
      else if (dist[i] < 0.06 && std::fmod(arc[i], 6.0) < 3.0)
        w.setCell(ix, iy, Material::Paint, 0.f);
      else
        w.setCell(ix, iy, Material::Asphalt, 0.f);
    }
  }
}

// Distance from q to a polyline.
double distanceToPolyline(const std::vector<Eigen::Vector2d>& line, const Eigen::Vector2d& q) {
  double best = 1e18;
  for (size_t k = 0; k + 1 < line.size(); ++k) {
    const Eigen::Vector2d a = line[k], d = line[k + 1] - line[k];
    const double l2 = d.squaredNorm();
    const double t = l2 > 0 ? std::min(1.0, std::max(0.0, (q - a).dot(d) / l2)) : 0.0;
    best = std::min(best, (a + t * d - q).norm());
  }
  return best;
}

// Navigation (paper Fig. 8): the robot starts on a 6 m street heading east, the goal is 80 m
// straight ahead on the same street. Between them the street bends north around an
// obstacle-free lawn (by h = 12-15 m, slopes of 35-45 degrees, corners rounded with a 10 m
// radius) and comes back, so the straight line crosses the lawn while the street around it is
// only ~10-15 % longer (a vegetation-aware plan can be within 1.3x of the shortest path). The
// ground outside the street is lawn (kerbed), with trees and bushes off the straight line and
// off the street, buildings beyond. The robot drives the street.
void buildNavigation(Builder& b, Scenario* s, double v) {
  const double gy = b.uni(-1, 1);
  b.lawn(-15, -30, 95, 42, kCurb);
  const double a = b.uni(6, 10), c = b.uni(6, 10), h = b.uni(20, 24);
  const double k1 = std::tan(b.uni(45, 55) * kPi / 180), k2 = std::tan(b.uni(45, 55) * kPi / 180);
  const std::vector<Eigen::Vector2d> corners = {
      {-15, gy}, {a, gy}, {a + h / k1, gy + h}, {80 - c - h / k2, gy + h}, {80 - c, gy}, {95, gy}};
  const std::vector<Eigen::Vector2d> line = roundedPolyline(corners, 10.0);
  streetAlong(b, line, 3.0, 0.15);
  // trees and bushes: off the straight line (obstacle-free lawn) and off the street
  auto place = [&](int n, double x0, double y0, double x1, double y1, double clear_street,
                   double clear_line, bool tree) {
    for (int i = 0, tries = 0; i < n && tries < 50 * n; ++tries) {
      const Eigen::Vector2d q(b.uni(x0, x1), b.uni(y0, y1));
      if (distanceToPolyline(line, q) < clear_street || std::abs(q.y() - gy) < clear_line)
        continue;
      if (tree)
        b.tree(q.x(), q.y());
      else
        b.bush(q.x(), q.y());
      ++i;
    }
  };
  place(5, a + 6, gy + 2, 80 - c - 6, gy + h, 5.5, 3.0, true);  // the lawn in between
  place(8, -12, -22, 92, gy - 5, 5.5, 5.0, true);               // south of the street
  place(6, -12, gy + h + 5, 92, gy + h + 8, 5.5, 5.0, true);    // north of it
  place(12, -12, -22, 92, gy + h + 8, 5.0, 3.5, false);
  for (double x = -10; x < 90; x += 18) {
    b.building(x, gy + h + 9, x + 12, gy + h + 15, b.uni(6, 12));
    b.building(x + 6, -28, x + 16, -24, b.uni(6, 12));
  }
  auto& p = s->path;
  start(&p, 0, gy);
  for (const auto& q : line)
    if (q.x() > 0.5 && q.x() < 79.5) leg(&p, q.x(), q.y(), v, 0);
  leg(&p, 80, gy, v, 0);
  s->info.platform = "powerbot";
  s->info.has_goal = true;
  s->info.goal_x = 80;
  s->info.goal_y = gy;
  s->world.has_goal = true;
}

// Hata-Wolf: a street with curbs and boxes on it, then a narrow path with low grass beside and
// a ditch; Pioneer AT at a fixed -10 deg tilt.
void buildHata(Builder& b, Scenario* s, double v) {
  b.lawn(-10, -12, 95, 12, 0.0, 0.025);
  b.paved(-10, -2.5, 42, 2.5, Material::Asphalt, 0.0);
  b.paved(-10, -2.65, 42, -2.5, Material::Curb, kCurb + b.uni(0, 0.03));
  b.paved(-10, 2.5, 42, 2.65, Material::Curb, kCurb + b.uni(0, 0.03));
  b.tiles(-10, -5, 42, -2.65, kCurb);
  b.tiles(-10, 2.65, 42, 5, kCurb);
  for (int i = 0; i < 6; ++i) {
    const double y = (i % 2 ? 1 : -1) * b.uni(1.0, 2.0);
    b.box(b.uni(3, 38), y, b.uni(0.3, 0.6), Material::Box, b.uni(0, 1.5));
  }
  b.paved(42, -1.0, 90, 1.0, Material::Asphalt, 0.0);
  b.ditch(55 + b.uni(0, 10), 2.0, 70 + b.uni(0, 5), 2.8, 0.3);
  b.building(-8, 7, 30, 10, 5);
  b.scatter(5, 45, 4, 88, 10, true);
  auto& p = s->path;
  start(&p, -6, 0.0);
  leg(&p, 88, 0.0, v, 0);
  s->info.platform = "pioneer_at";
}
}  // namespace

const std::vector<std::string>& scenarioNames() {
  static const std::vector<std::string> n = {"training",   "test",      "campus",
                                             "navigation", "vibration", "hata"};
  return n;
}

bool buildScenario(const std::string& name, uint64_t seed, double resolution, double speed,
                   Scenario* out, std::string* err) {
  if (!(resolution >= 0.01 && resolution <= 1.0)) {
    if (err) *err = "world resolution must be in [0.01, 1] m";
    return false;
  }
  if (!(speed >= 0.0 && speed <= 3.0)) {
    if (err) *err = "speed must be in [0, 3] m/s";
    return false;
  }
  Scenario s;
  auto make = [&](double x0, double y0, double x1, double y1) {
    return Builder(name, seed, x0, y0, x1, y1, resolution);
  };
  if (name == "training" || name == "test") {
    const double v = speed > 0 ? speed : 0.4;
    Builder b = name == "training" ? make(-15, -15, 75, 25) : make(-10, -20, 70, 20);
    if (name == "training")
      buildTraining(b, &s, v, false);
    else
      buildTest(b, &s, v);
    s.info.cruise_speed = v;
    s.world = std::move(b.w);
  } else if (name == "vibration") {
    Builder b = make(-10, -4, 60, 16);
    buildVibration(b, &s);
    s.info.cruise_speed = 0.7;
    s.world = std::move(b.w);
  } else if (name == "campus") {
    const double v = speed > 0 ? speed : 0.55;
    Builder b = make(-96, -68, 96, 68);
    buildCampus(b, &s, v);
    s.info.cruise_speed = v;
    s.world = std::move(b.w);
  } else if (name == "navigation") {
    const double v = speed > 0 ? speed : 0.6;
    Builder b = make(-15, -30, 95, 42);
    buildNavigation(b, &s, v);
    s.info.cruise_speed = v;
    s.world = std::move(b.w);
  } else if (name == "hata") {
    const double v = speed > 0 ? speed : 0.3;
    Builder b = make(-10, -12, 95, 12);
    buildHata(b, &s, v);
    s.info.cruise_speed = v;
    s.world = std::move(b.w);
  } else {
    if (err) {
      *err = "unknown scenario '" + name + "' (known:";
      for (const auto& n : scenarioNames()) *err += " " + n;
      *err += ")";
    }
    return false;
  }
  s.world.has_goal = s.info.has_goal;
  s.world.goal_x = s.info.goal_x;
  s.world.goal_y = s.info.goal_y;
  s.info.path_length = 0;
  for (size_t i = 1; i < s.path.size(); ++i)
    s.info.path_length += std::hypot(s.path[i].x - s.path[i - 1].x, s.path[i].y - s.path[i - 1].y);
  s.world.finalize();
  *out = std::move(s);
  return true;
}

}  // namespace sim
}  // namespace vegetation_nav
