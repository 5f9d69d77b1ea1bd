#pragma once
/// @file The beam footprint on low ground. A beam is a cone (`beam_divergence_deg`); at the
/// tilted laser's grazing angles its footprint is an ellipse several cm long. Where it straddles
/// a lawn edge (grass, dry grass or grass-grown tile joints on one side, pavement or soil on
/// the other) the scanner reports one echo for the whole footprint: the powers of the parts
/// add, and the range is the echo's power centroid (a mixed return). Larger height steps (curbs,
/// walls) are depth edges, which the simulator mixes between neighbouring beams instead.
#include <Eigen/Geometry>

#include "vegetation_nav/core/sim/sensor_model.hpp"
#include "vegetation_nav/core/sim/world.hpp"

namespace vegetation_nav {
namespace sim {

/// What the whole footprint returns.
struct FootprintEcho {
  double range = 0.0;  ///< [m] power centroid along the beam
  double power = 0.0;  ///< relativePower of the footprint (mean over its area)
  bool mixed = false;  ///< the footprint held vegetation and non-vegetation
};

/// The echo of the footprint of the beam `origin + t * dir` (unit `dir`) whose centre hit is
/// `centre` (from World::raycast) at `incidence` [rad]. A footprint off lawn edges, or any
/// footprint when the world's CanopyConfig::edge_mixing is off, returns the centre's values
/// with mixed = false; one across an edge casts its parts. Only ground hits mix (a normal within
/// ~37° of vertical, a ground material); parts of the footprint more than `footprint_max_step` m
/// above or below the centre's surface are left to the depth-edge model.
FootprintEcho footprintEcho(const World& world, const LaserSensorConfig& sensor,
                            const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                            const RayHit& centre, double incidence);

}  // namespace sim
}  // namespace vegetation_nav
