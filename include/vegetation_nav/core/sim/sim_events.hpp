#pragma once
/// @file What the simulated robot emits, in time order, to a SimSink. The simulate tool turns
/// these into a bag; evaluate_* / bench_* tools consume them in memory. Frames (REP 105):
/// map -> odom -> base_link -> tilt_link -> laser. base_link sits on the ground under the
/// robot centre (z = 0 on flat ground), x forward. tilt_link is the pan-tilt head (fixed on
/// base_link at mount height H). laser = tilt_link rotated about y by -tilt, so a positive
/// tilt looks UP and the Hata-Wolf mount (-10 deg) looks down.
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "vegetation_nav/core/sweep/laser_scan.hpp"
#include "vegetation_nav/core/sim/material.hpp"

namespace vegetation_nav {
namespace sim {

/// One LMS scan line plus the ground truth a real robot would not have.
struct SimScan {
  LaserScan scan;                        ///< what the scanner reports
  double tilt = 0.0;                     ///< [rad] tilt joint at scan.stamp (positive = up)
  std::vector<Material> truth_material;  ///< per beam: what the beam hit (None = no return)
  std::vector<float> truth_range;        ///< [m] per beam: noise-free range (NaN = no hit)
  std::vector<float> truth_incidence;    ///< [rad] per beam: true angle beam vs surface normal
  /// per beam: 1 = the footprint straddled a lawn edge: the return mixes both sides, so
  /// truth_material (the centre's) is not the whole story (core/sim/footprint.hpp)
  std::vector<uint8_t> truth_mixed_footprint;
};

/// The per-beam truth code of /truth/material (bags, sim_live): the Material id, plus
/// kTruthMixedFlag when the footprint was mixed (truth_mixed_footprint). Bags written before
/// the flag carry the id alone and decode as unmixed.
constexpr int kTruthMixedFlag = 128;
static_assert(static_cast<int>(Material::Count) < kTruthMixedFlag,
              "material ids must fit in 7 bits");
inline float encodeTruthMaterial(Material m, bool mixed) {
  return static_cast<float>(static_cast<int>(m) + (mixed ? kTruthMixedFlag : 0));
}
/// None for codes that are no material (negative, NaN, out of range).
inline Material decodeTruthMaterial(float code, bool* mixed) {
  if (mixed) *mixed = false;
  if (!(code >= 0.f && code < 2.f * kTruthMixedFlag)) return Material::None;
  int c = static_cast<int>(code);
  if (c >= kTruthMixedFlag) {
    c -= kTruthMixedFlag;
    if (mixed) *mixed = true;
  }
  return c < static_cast<int>(Material::Count) ? static_cast<Material>(c) : Material::None;
}

/// XSens MTi sample in base_link-aligned axes (z up, gravity included: a_z ~ +9.81 at rest).
struct SimImu {
  double stamp = 0.0;                ///< [s]
  Eigen::Vector3d linear_acceleration = Eigen::Vector3d::Zero();  ///< [m/s^2]
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();     ///< [rad/s]
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  ///< in odom
};

/// Wheel odometry (drifting), as the robot base publishes it.
struct SimOdom {
  double stamp = 0.0;                                        ///< [s]
  Eigen::Isometry3d odom_T_base = Eigen::Isometry3d::Identity();
  double v = 0.0;  ///< [m/s] forward speed (measured)
  double w = 0.0;  ///< [rad/s] yaw rate (measured)
};

/// Tilt joint sample (sensor_msgs/JointState "tilt_joint") and its tf.
struct SimJoint {
  double stamp = 0.0;     ///< [s]
  double tilt = 0.0;      ///< [rad] positive up
  double velocity = 0.0;  ///< [rad/s]
};

/// Localization output (map -> odom) and the true pose (map -> base_link, truth only).
struct SimLocalization {
  double stamp = 0.0;
  Eigen::Isometry3d map_T_odom = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d map_T_base_true = Eigen::Isometry3d::Identity();  ///< truth only
};

/// Static geometry of the platform (published once on /tf_static).
struct SimPlatformInfo {
  std::string name;                                        ///< e.g. "pioneer2at"
  Eigen::Isometry3d base_T_tilt = Eigen::Isometry3d::Identity();  ///< PTU mount
  Eigen::Isometry3d base_T_imu = Eigen::Isometry3d::Identity();
  double wheel_track = 0.0;  ///< [m]
  double wheelbase = 0.0;    ///< [m] front-rear axle distance
  std::string tilt_mode;     ///< "nodding" or "fixed"
};

/// Receives the simulated streams in non-decreasing stamp order.
class SimSink {
 public:
  virtual ~SimSink() = default;
  virtual void onPlatform(const SimPlatformInfo&) {}
  virtual void onScan(const SimScan&) {}
  virtual void onImu(const SimImu&) {}
  virtual void onOdom(const SimOdom&) {}
  virtual void onJoint(const SimJoint&) {}
  virtual void onLocalization(const SimLocalization&) {}
  /// @param terrain the true terrain class under the robot now (truth only, for labels).
  virtual void onTruthTerrain(double /*stamp*/, Material /*terrain*/) {}
};

/// Laser pose in base_link for a given tilt (the one formula shared by simulator and tests).
inline Eigen::Isometry3d tiltToLaser(double tilt) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(-tilt, Eigen::Vector3d::UnitY()).toRotationMatrix();
  return t;
}

}  // namespace sim
}  // namespace vegetation_nav
