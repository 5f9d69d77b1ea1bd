#pragma once
/// @file Every nodelet's private parameters as one Config each: the core stage's fields plus the
/// few the nodelet adds (model paths, laziness). The nodelets read them with readParams(), the
/// `print_config` tool writes config/<nodelet>.yaml and the README tables from them, and
/// test_config_files checks that those files hold exactly these defaults.
#include <string>
#include <vector>

#include "vegetation_nav/core/io/config_fields.hpp"
#include "vegetation_nav/core/remission/remission_classifier.hpp"
#include "vegetation_nav/core/sweep/scan_front_end.hpp"
#include "vegetation_nav/core/vibration/labeller.hpp"

namespace vegetation_nav {

struct SweepAssemblerNodeletConfig {
  ScanFrontEndConfig front;
  bool lazy = true;
  bool debug_publish_ptr = false;
  void visit(ConfigVisitor& v) {
    front.visit(v);
    v.field("lazy", &lazy, "subscribe to scan only while sweep has subscribers");
    v.field("debug_publish_ptr", &debug_publish_ptr,
            "publish the address of every cloud on ~debug/published_ptr (zero-copy test)");
  }
  bool validate(std::string* why) const { return front.validate(why); }
};

struct RemissionClassifierNodeletConfig {
  RemissionClassifierConfig classifier;
  std::string model;
  bool lazy = true;
  void visit(ConfigVisitor& v) {
    classifier.visit(v);
    v.field("model", &model, {}, "path prefix of <prefix>.model / <prefix>.meta (train_remission)");
    v.field("lazy", &lazy, "subscribe to sweep only while classified has subscribers");
  }
  bool validate(std::string* why) const { return classifier.validate(why); }
};

struct VibrationLabellerNodeletConfig {
  VibrationLabellerConfig labeller;
  std::string model;         ///< vibration model prefix (train_vibration)
  std::string training_set;  ///< CSV rewritten atomically; empty = none
  double flush_period_s = 5.0;
  std::size_t max_samples = 2000000;
  bool append = true;
  void visit(ConfigVisitor& v) {
    labeller.visit(v);
    v.field("model", &model, {}, "vibration model prefix (train_vibration)");
    v.field("training_set", &training_set, {}, "training-set CSV, rewritten atomically");
    v.field("flush_period_s", &flush_period_s, 0.0, 3600.0,
            "[s] at most this often the CSV is rewritten (0 = only at shutdown)");
    v.field("max_samples", &max_samples, 1, 1000000000, "samples kept in the training set");
    v.field("append", &append, "true: start from the samples already in training_set");
  }
  bool validate(std::string* why) const { return labeller.validate(why); }
};

/// Name (as in launch/<name>.launch and config/<name>.yaml) -> describer of its defaults.
struct NodeletConfigInfo {
  std::string name;
  std::vector<ConfigFieldInfo> fields;
  std::string yaml;
};
std::vector<NodeletConfigInfo> nodeletConfigs();

}  // namespace vegetation_nav
