#pragma once
// Internal to the simulator (not installed): what moves the simulated platform. The scripted
// waypoint controller (simulator.cpp) and the live, commanded drive (live_simulator.cpp) both
// implement it; Simulator::runDriven() runs the same sensor and noise models over either.
namespace vegetation_nav {
namespace sim {

struct Drive {
  virtual ~Drive() = default;
  /// Advances the true planar state from t to t + dt (noise free). False ends the run at once
  /// (no final flush of queued events).
  virtual bool step(double t, double dt) = 0;
  double x = 0.0, y = 0.0, yaw = 0.0;  ///< [m], [rad] true pose in the map frame
  double v = 0.0, w = 0.0;             ///< [m/s], [rad/s] true speeds
};

}  // namespace sim
}  // namespace vegetation_nav
