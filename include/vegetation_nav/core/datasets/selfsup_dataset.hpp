#pragma once
/// @file The self-supervised training set from the simulator, in memory (Wurm et al. 2009,
/// Sec. V): the same cores the nodelets run (SweepAssembler -> VibrationLabeller fed by the
/// IMU vibration classifier) over a simulated drive. No simulator truth enters the labels; the
/// truth material of every sweep point is kept alongside, only to score the labels.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "vegetation_nav/core/vibration/labeller.hpp"
#include "vegetation_nav/core/datasets/remission_dataset.hpp"
#include "vegetation_nav/core/vibration/vibration_classifier.hpp"

namespace vegetation_nav {

struct SelfSupervisedSetConfig {
  SimSweepConfig sim;                 ///< scenario, seed, duration, assembler settings
  VibrationLabellerConfig labeller;   ///< border, confidence, max_range, ...
  /// true: the wheel footprint (wheel_track, wheelbase) comes from the simulated platform.
  bool footprint_from_platform = true;
  bool validate(std::string* why) const;
};

struct SelfSupervisedSet {
  /// Labelled points. sample.label is the vibration label; tag is the point's id: an index
  /// into `truth` (and into whatever the caller's on_sweep stored per id).
  std::vector<LabelledSample> samples;
  std::vector<Material> truth;  ///< per point id: the material its beam truly hit
  /// Counters of the most recent drive.
  VibrationLabellerStats labeller;
  VibrationStreamStats windows;
  SimSweepInfo sweeps;
  /// Share of samples whose label matches the truth class (isVegetation / isStreet).
  double labelAgreement() const;
};

/// Called per sweep with the id of its first point (point k has id first_id + k).
using SelfSupervisedSweepCallback =
    std::function<void(const Sweep&, const std::vector<Material>&, uint64_t first_id)>;

/// Simulates config.sim and appends to *out (ids continue after out->truth.size(), so several
/// drives can be collected into one set). on_sweep may be empty.
bool simulateSelfSupervisedSet(const SelfSupervisedSetConfig& config,
                               std::shared_ptr<const VibrationClassifier> classifier,
                               SelfSupervisedSet* out, const SelfSupervisedSweepCallback& on_sweep,
                               std::string* err);

/// A vibration classifier trained on the simulator's street-only / vegetation-only tracks
/// (scenario `vibration`) of the given seeds, with the features of `feature_config` (a path;
/// empty = the package's config/vibration_paper.yaml). progress gets grid points. `platform`:
/// the robot that drives the tracks (a PlatformConfig name; empty = the scenario's Pioneer).
std::unique_ptr<VibrationClassifier> trainSimulatedVibrationClassifier(
    const std::vector<uint64_t>& seeds, const std::string& feature_config,
    const SvmTrainConfig& svm, const SvmClassifier::Progress& progress, std::string* err,
    const std::string& platform = std::string());

}  // namespace vegetation_nav
