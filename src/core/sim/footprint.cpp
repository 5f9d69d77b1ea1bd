#include "vegetation_nav/core/sim/footprint.hpp"

#include <cmath>

namespace vegetation_nav {
namespace sim {

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr int kRing = 8;  // samples on a ring at 70 % of the cone's radius, plus the centre

bool mixesOnGround(Material m) { return isVegetation(m) || isStreet(m) || m == Material::Soil; }
}  // namespace

FootprintEcho footprintEcho(const World& world, const LaserSensorConfig& s,
                            const Eigen::Vector3d& o, const Eigen::Vector3d& d, const RayHit& c,
                            double incidence) {
  FootprintEcho e;
  e.range = c.range;
  e.power = relativePower(
      s, effectiveReflectance(s.of(c.material), incidence, c.variation, c.wetness), c.range);
  const double half_angle = 0.5 * s.beam_divergence_deg * kDeg;
  if (!world.canopy().edge_mixing || !(s.footprint_max_step > 0 && half_angle > 0) ||
      c.normal.z() < 0.8 || !mixesOnGround(c.material) || d.z() > -1e-3)
    return e;
  const Eigen::Vector3d p = o + d * c.range;
  const Eigen::Vector3d e1 = d.unitOrthogonal(), e2 = d.cross(e1);
  const double r = 0.7 * std::tan(half_angle);
  Eigen::Vector3d dirs[kRing];
  // Cheap test first: where the ring's sub-beams cross the centre's level, is there grass on one
  // side and none on the other? Most footprints lie on one material. Only lawn edges mix: the
  // canopy's cell-to-cell roughness stays the centre's (what the raster resolves), and other
  // material edges (paint lines on asphalt) are not modelled.
  bool candidate = false;
  for (int k = 0; k < kRing; ++k) {
    const double a = 2.0 * 3.14159265358979323846 * k / kRing;
    dirs[k] = (d + r * (std::cos(a) * e1 + std::sin(a) * e2)).normalized();
    if (candidate || dirs[k].z() > -1e-3) continue;
    const Eigen::Vector3d q = o + dirs[k] * ((p.z() - o.z()) / dirs[k].z());
    const Material m = world.materialAt(q.x(), q.y());
    candidate = mixesOnGround(m) && isVegetation(m) != isVegetation(c.material);
  }
  if (!candidate) return e;
  // The footprint straddles an edge: cast its parts (occlusion by the canopy's front included).
  const double max_range = c.range + 1.0 + 2.0 * s.footprint_max_step / std::max(-d.z(), 0.05);
  double sum_p = e.power, sum_pr = e.power * c.range;
  int n = 1;
  for (int k = 0; k < kRing; ++k) {
    RayHit h;
    if (!world.raycast(o, dirs[k], max_range, &h)) continue;
    if (!mixesOnGround(h.material) || h.normal.z() < 0.8) continue;
    const double z = o.z() + dirs[k].z() * h.range;
    if (std::fabs(z - p.z()) > s.footprint_max_step) continue;  // a depth edge, not a mix
    if (isVegetation(h.material) != isVegetation(c.material)) e.mixed = true;
    const double inc = std::acos(std::min(1.0, std::abs(h.normal.dot(dirs[k]))));
    const double pk = relativePower(
        s, effectiveReflectance(s.of(h.material), inc, h.variation, h.wetness), h.range);
    sum_p += pk;
    sum_pr += pk * h.range;
    ++n;
  }
  if (!e.mixed || !(sum_p > 0)) return e;
  e.power = sum_p / n;
  e.range = sum_pr / sum_p;
  return e;
}

}  // namespace sim
}  // namespace vegetation_nav
