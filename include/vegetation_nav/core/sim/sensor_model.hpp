#pragma once
/// @file Laser scanner model: beam geometry, range noise, dropouts, mixed pixels, and raw
/// remission as a monotone saturating function of the received power
///   P = rho_eff(material, patch, wetness, alpha) * N(R) / R^2,
///   N(R) = (R/Rn)^k / (1 + (R/Rn)^k)              (near-range response of the receiver)
///   remission = I_max * (1 - exp(-gain * P / P_ref)) (detector/AGC, P_ref = white at Rn)
/// All constants come from a flat `key: value` sensor file (config/sensors/*.yaml), so another
/// scanner is a new file. Physics and sources: docs/simulator.md.
#include <array>
#include <cstdint>
#include <random>
#include <string>

#include "vegetation_nav/core/sim/material.hpp"

namespace vegetation_nav {
namespace sim {

/// Optical behaviour of one material at the scanner's wavelength.
struct MaterialOptics {
  double reflectance = 0.2;         ///< diffuse reflectance at the laser wavelength [0..1]
  double variation = 0.1;           ///< relative per-patch reflectance spread (+-, uniform field)
  double incidence_exponent = 1.0;  ///< G(alpha) = cos(alpha)^n: 1 Lambertian, < 1 volume
  double retro = 0.0;     ///< retro-reflective gain (glass-bead road paint), times cos(alpha)
  double specular = 0.0;  ///< specular lobe gain when fully wet (near normal incidence)
  double specular_width = 0.15;  ///< [rad] lobe width
  double wet_darkening = 0.0;    ///< reflectance factor lost when fully wet (0..1)
};

struct LaserSensorConfig {
  std::string name = "sick_lms291_s05";
  double wavelength_nm = 905.0;
  int beams = 181;         ///< beams per scan line
  double fov_deg = 180.0;  ///< angle_max - angle_min
  double scan_rate_hz = 75.0;
  double mirror_fov_deg = 360.0;       ///< mirror revolution (time_increment = 1/rate/(360/inc))
  double range_min = 0.1;              ///< [m]
  double range_max = 80.0;             ///< [m] reported range_max
  double range_noise_sigma = 0.01;     ///< [m] 1 sigma statistical error
  double range_bias_sigma = 0.005;     ///< [m] per-run systematic error (1 sigma)
  double range_resolution = 0.001;     ///< [m] quantization of reported ranges
  double dropout_probability = 0.002;  ///< random missing returns
  double min_power = 0.0015;  ///< detection threshold on P/P_ref (sets the max range per target)
  double beam_divergence_deg = 0.25;   ///< footprint; mixed pixel probability at depth edges
  double mixed_pixel_min_jump = 0.15;  ///< [m] depth jump between neighbours that can mix
  /// [m] with the canopy's edge_mixing on, the parts of a footprint across a lawn edge within
  /// this height of the centre's surface mix into one echo (core/sim/footprint.hpp); 0 = never
  double footprint_max_step = 0.1;
  double near_range = 2.6;   ///< [m] Rn: the near-range response reaches 1/2 here
  double near_exponent = 8;  ///< k: how steeply the response rises below Rn
  /// n0: N(R) = n0 min(1, (R/Rn)^2) + (1 - n0) q / (1 + q), q = (R/Rn)^k: below the knee the
  /// received power stays at 2 rho n0 instead of falling as R^(k-2); 0 = no floor
  double near_floor = 0.012;
  double remission_max = 8000.0;  ///< I_max: scanner's saturation value (raw units)
  double remission_gain = 3.0;    ///< gain: how quickly the detector saturates
  double remission_noise = 0.04;  ///< relative 1 sigma (speckle / shot noise)
  double remission_floor = 20.0;  ///< additive 1 sigma noise (raw units)
  std::array<MaterialOptics, static_cast<size_t>(Material::Count)> optics{};

  LaserSensorConfig();  ///< LMS291-S05 defaults (same values as config/sensors/lms291.yaml)
  double angleMin() const;
  double angleIncrement() const;
  double scanTime() const { return 1.0 / scan_rate_hz; }
  double timeIncrement() const;
  const MaterialOptics& of(Material m) const { return optics[static_cast<size_t>(m)]; }
  MaterialOptics& of(Material m) { return optics[static_cast<size_t>(m)]; }

  bool validate(std::string* why) const;
  /// Reads a flat `key: value` sensor file over the current values (missing keys keep them;
  /// unknown keys are errors, so typos do not pass silently). Material keys are
  /// `<material>.<field>`, e.g. `grass.reflectance: 0.5`.
  bool load(const std::string& path, std::string* err);
  bool parse(const std::string& text, std::string* err);
  /// The config as a `key: value` text (what load() reads).
  std::string toString() const;
};

/// Effective reflectance rho_eff * G(alpha) for a surface patch (no range effect).
/// @param variation per-patch field in [0,1] (0.5 = nominal), @param wetness in [0,1].
double effectiveReflectance(const MaterialOptics& o, double incidence, double variation,
                            double wetness);
/// Near-range receiver response N(R) in [0,1).
double nearRangeResponse(const LaserSensorConfig& s, double range);
/// Received power relative to a white Lambertian target at normal incidence at Rn.
double relativePower(const LaserSensorConfig& s, double reflectance_eff, double range);
/// Noise-free raw remission for relative power p (monotone, saturating).
double remissionFromPower(const LaserSensorConfig& s, double p);
/// Noise-free raw remission for a material at range / incidence.
double expectedRemission(const LaserSensorConfig& s, Material m, double range, double incidence,
                         double variation = 0.5, double wetness = 0.0);
/// Adds speckle and floor noise and quantizes to integers (>= 0).
float noisyRemission(const LaserSensorConfig& s, double expected, std::mt19937_64& rng);

}  // namespace sim
}  // namespace vegetation_nav
