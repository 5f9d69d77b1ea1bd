#pragma once
/// @file Every nodelet's private parameters as one Config each: the core stage's fields plus the
/// few the nodelet adds (model paths, laziness). The nodelets read them with readParams(), the
/// `print_config` tool writes config/<nodelet>.yaml and the README tables from them, and
/// test_config_files checks that those files hold exactly these defaults.
#include <string>
#include <vector>

#include "vegetation_nav/core/io/config_fields.hpp"
#include "vegetation_nav/core/map/vegetation_map.hpp"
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

struct VegetationMapNodeletConfig {
  VegetationMapConfig map;
  std::string map_file;  ///< loaded at start, autosaved, written by ~save; empty = none
  double autosave_period_s = 30.0;
  double publish_period_s = 1.0;
  double markers_period_s = 5.0;
  std::size_t max_markers = 200000;
  double surfaces_radius_m = 20.0;
  double tf_wait_s = 0.5;
  double elevation_min_m = -2.0, elevation_max_m = 8.0;
  void visit(ConfigVisitor& v) {
    map.visit(v);
    v.field("map_file", &map_file, {},
            "map file: resumed at start, autosaved, written by ~save (empty = none)");
    v.field("autosave_period_s", &autosave_period_s, 0.0, 86400.0,
            "[s] autosave period when the map changed (0 = only ~save and shutdown)");
    v.field("publish_period_s", &publish_period_s, 0.01, 3600.0,
            "[s] grids and surfaces are published at most this often");
    v.field("markers_period_s", &markers_period_s, 0.0, 3600.0,
            "[s] markers (the whole map as cubes) at most this often");
    v.field("max_markers", &max_markers, 0, 100000000, "cubes per marker message (0 = all)");
    v.field("surfaces_radius_m", &surfaces_radius_m, 0.0, 1e4,
            "[m] surfaces are published within this distance of the last sweep");
    v.field("tf_wait_s", &tf_wait_s, 0.0, 60.0,
            "[s] of newer sweep time a sweep may wait for tf map <- its frame");
    v.field("elevation_min_m", &elevation_min_m, -1e4, 1e4, "[m] elevation grid value 0");
    v.field("elevation_max_m", &elevation_max_m, -1e4, 1e4, "[m] elevation grid value 100");
  }
  bool validate(std::string* why) const {
    if (!(elevation_max_m > elevation_min_m)) {
      if (why) *why = "elevation_max_m must exceed elevation_min_m";
      return false;
    }
    return map.validate(why);
  }
};

/// Name (as in launch/<name>.launch and config/<name>.yaml) -> describer of its defaults.
struct NodeletConfigInfo {
  std::string name;
  std::vector<ConfigFieldInfo> fields;
  std::string yaml;
};
std::vector<NodeletConfigInfo> nodeletConfigs();

}  // namespace vegetation_nav
