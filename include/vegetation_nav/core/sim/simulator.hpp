#pragma once
/// @file The ROS-free simulated campus: build a world from (scenario, seed), drive a platform
/// through it and emit laser, IMU, odometry, tilt and localization streams to a SimSink in
/// time order. The `simulate` tool writes them to a bag; evaluate_* tools consume them in memory.
///
///   sim::SimConfig cfg;  cfg.scenario = "training";  cfg.seed = 3;
///   sim::Simulator sim(cfg);  MySink sink;  std::string err;
///   if (!sim.run(sink, nullptr, &err)) { ... }
///   const sim::World& w = sim.world();   // ground truth, valid after init()/run()
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "vegetation_nav/core/sim/scenarios.hpp"
#include "vegetation_nav/core/sim/sensor_model.hpp"
#include "vegetation_nav/core/sim/sim_events.hpp"
#include "vegetation_nav/core/sim/vibration_model.hpp"
#include "vegetation_nav/core/sim/world.hpp"

namespace vegetation_nav {
namespace sim {

/// A robot platform: geometry of the pan-tilt mount and IMU, kinematics, tilt behaviour.
struct PlatformConfig {
  std::string name = "pioneer2at";    ///< "pioneer2at", "powerbot" or "pioneer_at"
  double mount_x = 0.10;              ///< [m] tilt_link in base_link (forward)
  double mount_z = 0.50;              ///< [m] tilt_link height above base_link (H)
  double imu_x = 0.0;                 ///< [m]
  double imu_z = 0.25;                ///< [m]
  double wheel_track = 0.40;          ///< [m]
  double wheelbase = 0.30;            ///< [m] front/rear axle distance (vibration excitation)
  double max_speed = 1.2;             ///< [m/s]
  double max_yaw_rate = 1.0;          ///< [rad/s]
  double max_accel = 0.6;             ///< [m/s^2]
  std::string tilt_mode = "nodding";  ///< "nodding" or "fixed"
  double tilt_fixed = 0.0;            ///< [rad] tilt in fixed mode (positive up)
  double tilt_up = 50.0 * 3.14159265358979 / 180.0;     ///< [rad] nodding upper end
  double tilt_down = -30.0 * 3.14159265358979 / 180.0;  ///< [rad] nodding lower end
  double tilt_rate = 0.56;  ///< [rad/s] nodding speed (80 deg in ~2.5 s per sweep)

  /// Presets: Wurm's Pioneer 2AT (nodding +50..-30 deg), Wurm's Powerbot (fixed -20 deg),
  /// Hata-Wolf's Pioneer AT (fixed -10 deg at height `mount_height`).
  static PlatformConfig pioneer2at();
  static PlatformConfig powerbot();
  static PlatformConfig pioneerAT(double mount_height = 0.5);
  /// By name; false if unknown.
  static bool byName(const std::string& name, PlatformConfig* out);
  bool validate(std::string* why) const;
};

/// Everything that defines a simulation run. Same config (incl. seed) -> identical output.
struct SimConfig {
  std::string scenario = "training";  ///< one of scenarioNames()
  uint64_t seed = 1;                  ///< world layout, noise and path jitter
  std::string platform;               ///< empty = scenario default; else a PlatformConfig name
  double mount_height = 0.0;  ///< [m] override PTU height (Hata-Wolf H); 0 = platform default
  std::string sensor_file;    ///< sensor config (e.g. config/sensors/lms291.yaml); empty = `sensor`
  LaserSensorConfig sensor;   ///< used when sensor_file is empty (defaults = LMS291-S05)
  std::string canopy_file;    ///< grass canopy config (config/sim_canopy.yaml); empty = `canopy`
  CanopyConfig canopy;        ///< used when canopy_file is empty
  VibrationConfig vibration;  ///< IMU / vibration model
  double duration = 0.0;      ///< [s] stop after this much sim time; 0 = whole scenario path
  double speed = 0.0;         ///< [m/s] override the scenario's cruise speed; 0 = default
  double imu_rate = 100.0;    ///< [Hz] XSens output rate
  double odom_rate = 50.0;    ///< [Hz]
  double joint_rate = 100.0;  ///< [Hz] tilt joint_states / tf
  double localization_rate = 10.0;  ///< [Hz] map -> odom
  double odom_scale_error = 0.02;   ///< relative error of measured forward speed (1 sigma, per run)
  double odom_yaw_scale_error = 0.03;  ///< relative error of measured yaw rate (1 sigma, per run)
  double odom_yaw_bias = 0.005;        ///< [rad/s] yaw-rate bias (1 sigma, per run)
  double odom_noise = 0.01;            ///< [m/s] white noise on measured speed
  double localization_noise = 0.02;    ///< [m] SLAM position error (1 sigma)
  double world_resolution = 0.05;      ///< [m] truth raster / height field cell size
  bool laser = true;  ///< false = skip ray casting (IMU/odom-only runs, e.g. vibration training)

  bool validate(std::string* why) const;
};

struct Drive;  // internal: what moves the platform (src/core/sim/drive.hpp)
class LiveSimulator;

class Simulator {
 public:
  explicit Simulator(const SimConfig& cfg);
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  /// Validates the config, loads the sensor file and builds the world (idempotent).
  bool init(std::string* err);
  /// Runs the whole scenario (or `duration`), emitting events in non-decreasing stamp order:
  /// onPlatform first, then scans, IMU, odometry, joint, localization and truth terrain.
  /// `progress(sim_t, total)` is called about once per simulated second (may be empty).
  bool run(SimSink& sink, const std::function<void(double sim_t, double total)>& progress,
           std::string* err);

  const SimConfig& config() const { return cfg_; }
  /// Valid after init().
  const World& world() const;
  const LaserSensorConfig& sensor() const;
  const PlatformConfig& platform() const;
  const ScenarioInfo& scenario() const;
  /// The scenario's scripted path (after init()); path().front() is the start.
  const std::vector<Waypoint>& path() const;
  /// [s] simulated time run() will cover (after init()).
  double totalDuration() const;

  struct Impl;

 private:
  friend class LiveSimulator;
  /// run() with the platform moved by `drive` (nullptr = the scenario's scripted path).
  bool runDriven(SimSink& sink, Drive* drive,
                 const std::function<void(double sim_t, double total)>& progress,
                 std::string* err);
  SimConfig cfg_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sim
}  // namespace vegetation_nav
