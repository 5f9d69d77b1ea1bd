#pragma once
/// @file Loader for the BorealTC dataset (LaRocque et al. 2024; Husky A200, 100 Hz IMU, wheel
/// speeds ~6.5 Hz) and other recordings of the same robot: <root>/<TERRAIN>/imu_N.csv (columns
/// time, wx, wy, wz [rad/s], ax, ay, az [m/s^2]) and pro_N.csv (time, velL, velR [m/s]; motor
/// currents curL, curR and any other column are ignored). Columns are taken by header name
/// (readCsvByName), in any order. A run is the pair imu_N / pro_N with the same number N,
/// whatever its zero padding (imu_1.csv pairs with pro_01.csv).
#include <string>
#include <vector>

#include "vegetation_nav/core/vibration/vibration_features.hpp"

namespace vegetation_nav {

/// One recorded run.
struct BorealRun {
  std::string terrain;  ///< directory name, e.g. "ASPHALT"
  int index = 0;        ///< NN of imu_NN.csv
  int label = 0;        ///< 1 = soft (SANDY_LOAM, SNOW), 0 = paved (ASPHALT, FLOORING)
  std::vector<VibrationImuSample> imu;
  std::vector<VibrationOdomSample> odom;  ///< v = (velL + velR) / 2, w = (velR - velL) / track
  std::string name() const;               ///< "ASPHALT/03"
};

/// Label of a terrain directory: 0 paved, 1 soft, -1 not part of the binary task.
int borealTerrainLabel(const std::string& terrain);

/// Parses one run. A missing column (named), a malformed or non-finite row (file:line) is an
/// error.
bool loadBorealRun(const std::string& imu_csv, const std::string& pro_csv, double wheel_track,
                   BorealRun* run, std::string* err);

/// Loads every paired run of the given terrains, sorted by (terrain, index).
/// wheel_track [m]: Husky A200 = 0.555. A file without its partner (imu_4.csv but no pro_4.csv,
/// or the reverse), a file named imu_* / pro_* that is not <kind>_<number>.csv, and a terrain
/// without runs are reported in *warnings, one line each, naming the file; with
/// warnings == nullptr they are errors instead, so nothing is ever skipped in silence. Two files
/// for the same run (imu_1.csv and imu_01.csv) are an error. No run at all is an error.
bool loadBorealTc(const std::string& root, const std::vector<std::string>& terrains,
                  double wheel_track, std::vector<BorealRun>* runs, std::string* err,
                  std::vector<std::string>* warnings = nullptr);

/// The documented split BY RUN: within each terrain, runs sorted by index alternate
/// train, test, train, test, ... (the 1st, 3rd, 5th... run train). Deterministic; no window of
/// a test run is ever seen in training. Returns true for training runs.
std::vector<bool> borealTrainMask(const std::vector<BorealRun>& runs);

/// Runs a VibrationFeatureStream over one run (IMU and odometry merged in stamp order) and
/// appends one feature vector per complete window to *X. Returns the stream's counters.
VibrationStreamStats borealFeatures(const BorealRun& run, const VibrationFeatureConfig& config,
                                    std::vector<std::vector<double>>* X);

}  // namespace vegetation_nav
