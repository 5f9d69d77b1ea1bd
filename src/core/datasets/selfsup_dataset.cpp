#include "vegetation_nav/core/datasets/selfsup_dataset.hpp"

#include <limits>

#include "vegetation_nav/core/datasets/vibration_dataset.hpp"

namespace vegetation_nav {

bool SelfSupervisedSetConfig::validate(std::string* why) const {
  if (!sim.assembler.validate(why)) return false;
  return labeller.validate(why);
}

double SelfSupervisedSet::labelAgreement() const {
  if (samples.empty()) return 0.0;
  std::size_t agree = 0;
  for (const LabelledSample& s : samples) {
    const Material m = s.tag < truth.size() ? truth[s.tag] : Material::None;
    agree += s.sample.label == 1 ? isVegetation(m) : isStreet(m);
  }
  return double(agree) / double(samples.size());
}

bool simulateSelfSupervisedSet(const SelfSupervisedSetConfig& config,
                               std::shared_ptr<const VibrationClassifier> classifier,
                               SelfSupervisedSet* out, const SelfSupervisedSweepCallback& on_sweep,
                               std::string* err) {
  std::string why;
  if (!classifier) {
    if (err) *err = "no vibration classifier";
    return false;
  }
  if (!config.validate(&why)) {
    if (err) *err = "self-supervised set config: " + why;
    return false;
  }
  std::unique_ptr<LabellingPipeline> pipe;
  std::vector<LabelledSample>* samples = &out->samples;
  const VibrationLabeller::Output emit = [samples](const LabelledSample& s) {
    samples->push_back(s);
  };
  SimSweepConfig sc = config.sim;
  sc.on_platform = [&](const sim::SimPlatformInfo& p) {
    VibrationLabellerConfig lc = config.labeller;
    if (config.footprint_from_platform) {
      lc.wheel_track = p.wheel_track;
      lc.wheelbase = p.wheelbase;
    }
    pipe.reset(new LabellingPipeline(classifier, lc));
  };
  sc.on_imu = [&](const sim::SimImu& m) {
    if (pipe) pipe->addImu(toImuSample(m), emit);
  };
  sc.on_odom = [&](const sim::SimOdom& o) {
    if (pipe) pipe->addOdom(o.stamp, o.odom_T_base, o.v, o.w, emit);
  };
  std::vector<uint32_t> tags;
  bool ids_exhausted = false;
  const auto sweep_cb = [&](const Sweep& sw, const std::vector<Material>& truth) {
    if (!pipe || ids_exhausted) return;
    const uint64_t first = out->truth.size();
    if (first + sw.points.size() > std::numeric_limits<uint32_t>::max()) {
      ids_exhausted = true;  // point ids are 32-bit tags
      return;
    }
    tags.resize(sw.points.size());
    for (std::size_t k = 0; k < tags.size(); ++k) tags[k] = static_cast<uint32_t>(first + k);
    out->truth.insert(out->truth.end(), truth.begin(), truth.end());
    if (on_sweep) on_sweep(sw, truth, first);
    pipe->addSweep(sw, &tags);
  };
  if (!simulateSweeps(sc, sweep_cb, &out->sweeps, err)) return false;
  if (ids_exhausted) {
    if (err) *err = "more than 2^32 sweep points in one set (32-bit point ids)";
    return false;
  }
  if (!pipe) {
    if (err) *err = "the simulator reported no platform";
    return false;
  }
  pipe->flush(emit);
  const VibrationLabellerStats& l = pipe->labellerStats();
  out->labeller = l;
  out->windows = pipe->windowStats();
  return true;
}

std::unique_ptr<VibrationClassifier> trainSimulatedVibrationClassifier(
    const std::vector<uint64_t>& seeds, const std::string& feature_config,
    const SvmTrainConfig& svm, const SvmClassifier::Progress& progress, std::string* err,
    const std::string& platform) {
  VibrationFeatureConfig f;
  if (!f.load(findPackageFile(feature_config.empty() ? "config/vibration_paper.yaml"
                                                     : feature_config),
              err))
    return nullptr;
  VibrationDataset d;
  for (uint64_t s : seeds)
    if (!simulateVibrationDataset("vibration", s, f, &d, nullptr, err, platform)) return nullptr;
  return VibrationClassifier::train(f, d.X, d.y, svm, progress, err);
}

}  // namespace vegetation_nav
