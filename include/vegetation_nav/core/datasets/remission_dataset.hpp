#pragma once
/// @file Simulated, ground-truth-labelled sweeps for the remission tools (evaluate, bench,
/// plot): runs the simulator in memory, assembles sweeps with the SweepAssembler in the odom
/// frame (wheel odometry interpolated per beam, tilt from the joint stream) and hands each
/// sweep to a callback together with the true material of every point.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "vegetation_nav/core/sim/material.hpp"
#include "vegetation_nav/core/sim/sim_events.hpp"
#include "vegetation_nav/core/sim/world.hpp"
#include "vegetation_nav/core/sweep/sweep.hpp"
#include "vegetation_nav/core/sweep/sweep_assembler.hpp"

namespace vegetation_nav {

struct SimSweepConfig {
  std::string scenario = "training";
  uint64_t seed = 1;
  std::string platform;            ///< a PlatformConfig name; empty = the scenario's
  std::string canopy_file;         ///< grass canopy (config/sim_canopy*.yaml); empty = built-in
  std::string sensor_file;         ///< laser model (config/sensors/*.yaml); empty = built-in LMS291
  double duration = 0.0;           ///< [s] 0 = the whole scenario
  std::size_t max_sweeps = 0;      ///< stop handing out sweeps after this many (0 = all)
  SweepAssemblerConfig assembler;  ///< the scan front end's assembler settings
  bool mode_from_platform = true;  ///< true: assembler.mode = the platform's tilt mode
  /// Optional taps on the raw streams, called in stamp order (a stream's odometry reaches
  /// on_odom before the sweeps it completes reach the sweep callback).
  std::function<void(const sim::SimPlatformInfo&)> on_platform;
  std::function<void(const sim::SimImu&)> on_imu;
  std::function<void(const sim::SimOdom&)> on_odom;
  /// Localization (map -> odom, to put sweeps into the map frame) and the true pose (truth:
  /// evaluation only, never for the pipeline).
  std::function<void(const sim::SimLocalization&)> on_localization;
  /// The truth world, once, before the first event (valid only during the call: copy it).
  std::function<void(const sim::World&)> on_world;
  std::function<void(double sim_t, double total)> progress;  ///< about once per sim second
};

struct SimSweepInfo {
  std::string sensor;    ///< sensor config name
  std::string platform;  ///< platform name
  std::string tilt_mode;
  double wheel_track = 0.0, wheelbase = 0.0;      ///< [m] platform footprint
  double angle_min = 0.0, angle_increment = 0.0;  ///< [rad] of the scan lines
  uint64_t scans = 0, sweeps = 0;
  uint64_t sweeps_misaligned = 0;  ///< sweeps whose rows could not be matched to truth (dropped)
  /// returns whose footprint straddled a lawn edge: no single truth, given Material::None
  uint64_t returns_mixed_footprint = 0;
};

/// Receives one sweep and, per point, the material its beam truly hit (None where the
/// footprint straddled a lawn edge: such a return belongs to neither class).
using SimSweepCallback = std::function<void(const Sweep&, const std::vector<Material>&)>;

bool simulateSweeps(const SimSweepConfig& config, const SimSweepCallback& on_sweep,
                    SimSweepInfo* info, std::string* err);

/// A labelled point for evaluation: label 1 = vegetation, 0 = street.
struct LabelledPoint {
  float range, incidence, remission;
  float roughness;  ///< range-difference baseline feature (valid if roughness_valid)
  bool roughness_valid;
  int label;
  Material material;  ///< ground truth (for error breakdowns)
};

/// Points of a sweep that are valid, within max_range, have finite incidence and remission
/// and truly hit vegetation (isVegetation) or street (isStreet); other materials are skipped.
void collectLabelledPoints(const Sweep& sweep, const std::vector<Material>& truth, double angle_min,
                           double angle_increment, double max_range,
                           std::vector<LabelledPoint>* out);

}  // namespace vegetation_nav
