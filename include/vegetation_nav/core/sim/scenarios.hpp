#pragma once
/// @file Procedural scenario worlds and robot paths (training, test, campus, navigation,
/// vibration, hata). Deterministic in (name, seed). Layouts: docs/simulator.md.
#include <cstdint>
#include <string>
#include <vector>

#include "vegetation_nav/core/sim/world.hpp"

namespace vegetation_nav {
namespace sim {

/// Scenario names accepted by SimConfig::scenario / buildScenario.
const std::vector<std::string>& scenarioNames();

/// A path vertex: drive to (x, y) at `speed`, then optionally halt.
struct Waypoint {
  double x = 0.0, y = 0.0;  ///< [m] map
  double speed = 0.5;       ///< [m/s] cruise speed on the segment that ends here
  /// Halt here: true = wait until one full tilt sweep was recorded while standing still
  /// (nodding platforms; fixed-tilt platforms wait `halt_time`).
  bool halt = false;
};

/// What a scenario builds besides the world.
struct ScenarioInfo {
  std::string platform = "pioneer2at";  ///< default PlatformConfig name
  double cruise_speed = 0.5;            ///< [m/s]
  bool has_goal = false;
  double goal_x = 0.0, goal_y = 0.0;  ///< [m] map frame (navigation scenario)
  double path_length = 0.0;           ///< [m]
  double halt_time = 2.0;             ///< [s] halt duration for fixed-tilt platforms
};

struct Scenario {
  World world;
  std::vector<Waypoint> path;  ///< first = start pose (heading towards the second)
  ScenarioInfo info;
};

/// Builds scenario `name` for `seed` with a raster of `resolution` m. `speed` > 0 overrides the
/// cruise speed (not the vibration scenario's speed schedule). False + *err if unknown.
bool buildScenario(const std::string& name, uint64_t seed, double resolution, double speed,
                   Scenario* out, std::string* err);

}  // namespace sim
}  // namespace vegetation_nav
