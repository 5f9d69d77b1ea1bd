#pragma once
/// @file Labelled vibration windows from the simulator (in memory): the paper's street-only
/// and vegetation-only tracks (scenario `vibration`) or any other scenario. Labels come from
/// the simulator's truth terrain under the robot; windows over mixed or non-ground terrain
/// are left out (counted).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "vegetation_nav/core/sim/sim_events.hpp"
#include "vegetation_nav/core/vibration/vibration_features.hpp"

namespace vegetation_nav {

struct VibrationDataset {
  std::vector<std::vector<double>> X;
  std::vector<int> y;          ///< 1 = vegetation, 0 = street
  std::vector<double> speed;   ///< |v_t| of each window [m/s]
  std::vector<std::uint64_t> seed;  ///< simulator seed each window came from
  std::size_t mixed = 0;       ///< windows over more than one class (or no ground class)
  VibrationStreamStats stats;  ///< accumulated over all runs
};

/// A simulated IMU sample as the vibration features take it.
inline VibrationImuSample toImuSample(const sim::SimImu& m) {
  VibrationImuSample s;
  s.stamp = m.stamp;
  for (int i = 0; i < 3; ++i) {
    s.acc[i] = m.linear_acceleration[i];
    s.gyro[i] = m.angular_velocity[i];
  }
  return s;
}

/// Simulates `scenario` with `seed` (laser off) and appends its windows to *out.
/// progress(sim_t, total) about once per simulated second (may be empty). `platform`: a
/// PlatformConfig name (its wheelbase shapes the vibration); empty = the scenario's.
bool simulateVibrationDataset(const std::string& scenario, std::uint64_t seed,
                              const VibrationFeatureConfig& features, VibrationDataset* out,
                              const std::function<void(double, double)>& progress,
                              std::string* err, const std::string& platform = std::string());

}  // namespace vegetation_nav
