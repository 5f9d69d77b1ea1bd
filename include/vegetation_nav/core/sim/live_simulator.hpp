#pragma once
/// @file The simulator in closed loop: the platform follows commanded (v, w) instead of the
/// scenario's scripted path, and time advances when asked. The very same world, sensor, IMU,
/// odometry and localization models as Simulator::run() emit their streams to the SimSink at
/// their rates. Deterministic: the same config, seed and command sequence (set at the same sim
/// times) give identical streams, however fast the caller steps.
///
///   sim::SimConfig cfg;  cfg.scenario = "navigation";  cfg.seed = 2;
///   MySink sink;
///   sim::LiveSimulator live(cfg, sink);
///   if (!live.init(&err)) ...
///   while (...) { live.setCommand(v, w);  live.step(0.1);  ... live.truth() ... }
///
/// Events are delivered with the simulator's 50 ms latency: after runUntil(t) the sink has
/// seen every event stamped up to t - latency(). Sink callbacks run on an internal thread while
/// the caller waits inside init()/runUntil(); they never run concurrently with the caller.
#include <memory>
#include <string>

#include "vegetation_nav/core/sim/simulator.hpp"

namespace vegetation_nav {
namespace sim {

/// True state of the platform (ground truth, map frame).
struct LiveState {
  double t = 0.0;                      ///< [s] sim time of the state
  double x = 0.0, y = 0.0, yaw = 0.0;  ///< [m], [rad]
  double v = 0.0, w = 0.0;             ///< [m/s], [rad/s]
};

class LiveSimulator {
 public:
  /// `sink` must outlive this object. The start pose is the scenario's start (its first
  /// waypoint, heading to the second) unless setStartPose() is called before init().
  LiveSimulator(const SimConfig& config, SimSink& sink);
  ~LiveSimulator();
  LiveSimulator(const LiveSimulator&) = delete;
  LiveSimulator& operator=(const LiveSimulator&) = delete;

  void setStartPose(double x, double y, double yaw);
  /// Builds the world and starts the clock at t = 0 (onPlatform delivered). False + *err on a
  /// bad config.
  bool init(std::string* err);
  /// Commanded forward speed [m/s] and yaw rate [rad/s], clamped to the platform's limits and
  /// reached under its acceleration limits; applies from the current sim time on. Non-finite
  /// values are treated as 0 (stop). Thread-safe.
  void setCommand(double v, double w);
  /// Advances sim time to t: every internal tick (1 ms) before t runs, so time() ends in
  /// [t, t + 1 ms), exactly t for multiples of 1 ms. No-op if t <= time(). False if not
  /// initialised or if the simulation thread failed (error() says why). Not from inside a sink
  /// callback (it would wait for itself).
  bool runUntil(double t);
  bool step(double dt) { return runUntil(time() + dt); }
  /// [s] current sim time (the time of truth()).
  double time() const;
  /// True platform state at time().
  LiveState truth() const;
  /// [s] delay between an event's stamp and its delivery.
  static double latency() { return 0.05; }
  std::string error() const;

  /// Valid after init().
  const World& world() const { return sim_.world(); }
  const PlatformConfig& platform() const { return sim_.platform(); }
  const ScenarioInfo& scenario() const { return sim_.scenario(); }
  const LaserSensorConfig& sensor() const { return sim_.sensor(); }

 private:
  struct Drive;
  Simulator sim_;
  SimSink& sink_;
  std::unique_ptr<Drive> drive_;
  bool has_start_ = false;
  double start_x_ = 0, start_y_ = 0, start_yaw_ = 0;
};

}  // namespace sim
}  // namespace vegetation_nav
