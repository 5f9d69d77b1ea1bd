#pragma once
/// @file Surface normals and incidence angles on an organized sweep (scan lines x beams).
///
/// Method: for every valid point, a PCA over its organized neighbours (a window of
/// +-half_window_beams along the scan line and +-half_window_scans across scan lines, taking
/// every `scan_stride`-th line), gated by 3D distance so that windows do not straddle depth
/// edges. The normal is the eigenvector of the smallest eigenvalue, oriented towards the
/// sensor. The incidence angle is the angle between the beam direction (scan-line origin ->
/// point) and that normal, folded into [0, pi/2].
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "vegetation_nav/core/io/config_fields.hpp"
#include "vegetation_nav/core/sweep/sweep.hpp"

namespace vegetation_nav {

/// Parameters of the organized-neighbour normal estimation.
struct NormalConfig {
  int half_window_beams = 2;  ///< neighbours each side along a scan line
  int half_window_scans = 2;  ///< neighbour lines each side (each `scan_stride` apart)
  /// Lines between two neighbour lines; 0 = automatic per sweep, from the ratio of beam to
  /// scan-line spacing (fixed-tilt sweeps from a slow robot have lines only mm apart).
  int scan_stride = 0;
  int max_scan_stride = 16;  ///< cap of the automatic stride
  /// A neighbour is used if within max(min_gate, gate_factor * range) [m] of the point.
  double gate_factor = 0.25;
  double min_gate = 0.15;  ///< [m]
  int min_neighbors = 5;   ///< including the point itself; fewer -> no normal (NaN)
  /// Reject a fit whose middle eigenvalue is below min_planarity x the smallest: the
  /// neighbours spread in one direction only (e.g. repeated lines of a standing fixed-tilt
  /// scanner) and the normal is undefined.
  double min_planarity = 3.0;
  /// [m] Reject a fit whose neighbours spread out of the centre line's scan plane by less
  /// than this (std dev): points all in the laser's own plane (a fixed-tilt scanner standing
  /// still repeats one line; range noise stays in that plane) say nothing about the surface.
  double min_out_of_plane = 0.002;
  /// [m] Reject a fit whose neighbours lie farther than this (RMS) from their plane: a window
  /// straddling a step (a curb's vertical face and the ground before it) gives a compromise
  /// plane whose normal, and so the incidence, is wrong by up to 60 deg while the remission is
  /// that of the face seen head-on; such points must get no incidence rather than a wrong one.
  /// Range noise adds at most its sigma (1 cm at normal incidence, less at grazing); 0 = off.
  /// 0.01: on the campus (Powerbot, fixed -20 deg) the outer curb's face seen at 4.5-5 m got
  /// 75-85 deg instead of ~25 deg and 95 % of all false vegetation; on the Pioneer test world
  /// precision went 0.99951 -> 0.99973 with 3 % fewer points classified (docs/map.md).
  /// 0.015 with max_residual_far 0.008 (the defaults since the simulator's grass is a turbid
  /// canopy, docs/simulator.md; real grass is one): blade depths scatter lawn points near the
  /// laser by ~1 cm in height, and 0.01 refused 15 % of the self-supervised grass samples at
  /// 1-2 m (label_bag seed 1: 9088 with the opaque canopy, 7698 with the turbid one at 0.01,
  /// 9076 at 0.015). The opaque canopy was run at 0.01 everywhere.
  double max_residual = 0.015;
  /// [m] max_residual for points measured at 4 m or more, linear in range from max_residual at
  /// 1 m (0 = max_residual at all ranges). Grass returns scatter less in height far away
  /// (grazing beams, blade depth along the beam), while a window over a curb face and the
  /// street before it, which the campus laser sees at 4.5-5 m, stays at ~1-1.5 cm RMS.
  /// Turbid canopy: campus seed 1 map precision 0.9748 at 0.01 everywhere (its scatter widens
  /// the grass coverage to the wrong incidences of curb faces), 0.9963 at 0.008 (0.9997 with
  /// the map's transition guard).
  double max_residual_far = 0.008;
  /// [deg] Reject a fit where one half of the window (the neighbours on one side of the point
  /// along its scan line, or on one side across lines; each half includes the point's own
  /// column or line) has a plane whose normal differs from the whole window's by more than
  /// this: a step inside the window that passes max_residual. The bottom of a curb face seen
  /// head-on with the street before it is the case: the face adds only 1-2 cm to the street's
  /// plane, so the RMS stays at grass level, while the face half fits a plane 50-90 deg off.
  /// On grass a half's plane strays less (turbid canopy at 2-3 m: 0.4 % of the points beyond
  /// 40 deg). 0 = off (the default). At 40 on the campus (seed 3, turbid canopy) the curb points
  /// called vegetation fall 3697 -> 515 and point precision rises 0.9975 -> 0.9997, but the map's
  /// cell precision does not: curb cells then keep less evidence of their own (their top's
  /// windows hold the step too) and a few lawn returns shifted by the localization error decide
  /// them (opaque canopy, seed 3: 0.99575 -> 0.99469; with the map's transition_guard 0.99856).
  /// docs/sweep_assembler.md.
  double max_crease_deg = 0.0;

  bool validate(std::string* why) const;
  void visit(ConfigVisitor& v);  ///< names, ranges and docs of the fields
};

/// Counters of one normal-estimation pass.
struct NormalStats {
  uint64_t estimated = 0;      ///< points that got a normal
  uint64_t few_neighbors = 0;  ///< valid points with < min_neighbors gated neighbours
  uint64_t degenerate = 0;     ///< neighbours (nearly) collinear (min_planarity)
  uint64_t in_scan_plane = 0;  ///< neighbours all in one scan plane (min_out_of_plane)
  uint64_t rough = 0;          ///< neighbours off their plane by more than max_residual (RMS)
  uint64_t creased = 0;        ///< a half-window's plane off the window's by > max_crease_deg
  int scan_stride_used = 1;    ///< stride of the last sweep
};

/// Estimates one unit normal per point (row-major like sweep.points). Invalid points or
/// points without a reliable fit get NaN. `scan_origins[s]` is the laser position (fixed
/// frame) of scan line s, used to orient normals towards the sensor; `scan_axes[s]` the
/// normal of its scan plane (laser z axis in the fixed frame), or empty to skip that check.
void estimateNormals(const Sweep& sweep, const std::vector<Eigen::Vector3f>& scan_origins,
                     const std::vector<Eigen::Vector3f>& scan_axes, const NormalConfig& config,
                     std::vector<Eigen::Vector3f>* normals, NormalStats* stats = nullptr);

/// Sets `incidence` [rad, 0..pi/2] of every point from its normal; NaN where no normal.
void computeIncidence(const std::vector<Eigen::Vector3f>& scan_origins,
                      const std::vector<Eigen::Vector3f>& normals, Sweep* sweep);

/// The automatic scan stride for a sweep (>= 1, <= max_scan_stride); exposed for tests.
int autoScanStride(const Sweep& sweep, int max_scan_stride);

}  // namespace vegetation_nav
