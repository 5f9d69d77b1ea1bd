#include "vegetation_nav/core/datasets/remission_model.hpp"

#include <algorithm>
#include <cmath>

#include "vegetation_nav/core/datasets/selfsup_dataset.hpp"

namespace vegetation_nav {
namespace {

std::string seedList(const std::vector<uint64_t>& s) {
  std::string r;
  for (std::size_t i = 0; i < s.size(); ++i) r += (i ? "," : "") + std::to_string(s[i]);
  return r;
}

}  // namespace

std::size_t RemissionTrainingSet::vegetation() const {
  return static_cast<std::size_t>(std::count(y.begin(), y.end(), 1));
}

bool SelfSupervisedRemissionConfig::validate(std::string* why) const {
  std::string w;
  if (vibration_seeds.empty())
    w = "no vibration seeds";
  else if (training_seeds.empty())
    w = "no training seeds";
  else if (!(max_range > 0))
    w = "max_range must be > 0";
  else if (threads < 1)
    w = "threads must be >= 1";
  else if (!assembler.validate(&w))
    w = "assembler: " + w;
  if (why) *why = w;
  return w.empty();
}

bool selfSupervisedRemissionSet(const SelfSupervisedRemissionConfig& config,
                                RemissionTrainingSet* out, std::string* err, const ModelLog& log) {
  if (!config.validate(err)) return false;
  if (log)
    log("self-supervised remission set: vibration classifier on vibration seeds " +
        seedList(config.vibration_seeds) + ", labels on " + config.training_scenario + " seeds " +
        seedList(config.training_seeds) +
        (config.platform.empty() ? std::string() : ", platform " + config.platform));
  SvmTrainConfig vc;
  vc.log2_step = 2;
  vc.threads = config.threads;
  std::shared_ptr<const VibrationClassifier> vib(
      trainSimulatedVibrationClassifier(config.vibration_seeds, "", vc, nullptr, err,
                                        config.platform));
  if (!vib) {
    if (err) *err = "vibration classifier: " + *err;
    return false;
  }
  SelfSupervisedSet ss;
  for (uint64_t s : config.training_seeds) {
    SelfSupervisedSetConfig c;
    c.sim.scenario = config.training_scenario;
    c.sim.seed = s;
    c.sim.platform = config.platform;
    c.sim.assembler = config.assembler;
    c.sim.canopy_file = config.canopy_file;
    c.labeller.max_range = config.max_range;
    if (!simulateSelfSupervisedSet(c, vib, &ss, nullptr, err)) {
      if (err) *err = "self-supervised labels, seed " + std::to_string(s) + ": " + *err;
      return false;
    }
    if (log)
      log(config.training_scenario + " seed " + std::to_string(s) + ": " +
          std::to_string(ss.samples.size()) + " self-supervised samples so far");
  }
  out->label_agreement = ss.labelAgreement();
  for (const LabelledSample& ls : ss.samples) {
    const TrainingSample& t = ls.sample;
    if (!(t.range <= config.max_range) || !std::isfinite(t.incidence) ||
        !std::isfinite(t.remission))
      continue;
    out->X.push_back({t.range, t.incidence, t.remission});
    out->y.push_back(t.label);
  }
  return true;
}

bool trainRemissionModel(const RemissionTrainingSet& set, const RemissionModelTrainConfig& config,
                         RemissionModel* out, std::string* err,
                         const SvmClassifier::Progress& progress) {
  const std::size_t veg = set.vegetation(), street = set.y.size() - veg;
  if (set.X.size() != set.y.size() || veg == 0 || street == 0) {
    if (err)
      *err = "the training set lacks a class (" + std::to_string(veg) + " vegetation, " +
             std::to_string(street) + " street)";
    return false;
  }
  std::unique_ptr<SvmClassifier> svm = SvmClassifier::train(set.X, set.y, config.svm, progress, err);
  if (!svm) {
    if (err) *err = "SVM training failed: " + *err;
    return false;
  }
  out->coverage = RemissionCoverage::forModel(*svm, set.X, config.coverage);
  out->svm.reset(svm.release());
  out->vegetation_samples = veg;
  out->street_samples = street;
  return true;
}

}  // namespace vegetation_nav
