#pragma once
/// @file Every nodelet's private parameters as one Config each: the core stage's fields plus the
/// few the nodelet adds (model paths, laziness). The nodelets read them with readParams(), the
/// `print_config` tool writes config/<nodelet>.yaml and the README tables from them, and
/// test_config_files checks that those files hold exactly these defaults.
#include <string>
#include <vector>

#include "vegetation_nav/core/io/config_fields.hpp"
#include "vegetation_nav/core/planning/path_follower.hpp"
#include "vegetation_nav/core/planning/replanner.hpp"
#include "vegetation_nav/core/map/vegetation_map.hpp"
#include "vegetation_nav/core/remission/remission_classifier.hpp"
#include "vegetation_nav/core/sweep/scan_front_end.hpp"
#include "vegetation_nav/core/traversability/traversability_grid.hpp"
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

struct GlobalPlannerNodeletConfig {
  planning::ReplannerConfig replanner;
  std::string robot_frame = "base_link";
  double tf_max_age_s = 1.0;
  /// OccupancyGrid value of vegetation cost 1: the map's vegetation_cost_max (core/map).
  int cost_full_value = 80;
  int cost_lethal_value = 100;
  /// [m] the cost grid is extended by unknown cells to hold the robot and the goal with this
  /// margin: a goal beyond the map (the robot had no map) is planned for over unknown ground.
  double window_margin_m = 0.0;
  void visit(ConfigVisitor& v) {
    replanner.visit(v);
    v.field("robot_frame", &robot_frame, {}, "robot frame; its pose in the cost grid's frame is the start");
    v.field("tf_max_age_s", &tf_max_age_s, 0.0, 3600.0,
            "[s] an older robot pose is not planned from (0 = any age)");
    v.field("cost_full_value", &cost_full_value, 1, 127,
            "cost grid value of vegetation cost 1 (the map's vegetation_cost_max)");
    v.field("cost_lethal_value", &cost_lethal_value, 1, 127, "cost grid values from here up are lethal");
    v.field("window_margin_m", &window_margin_m, 0.0, 1000.0,
            "[m] unknown cells around the map, the robot and the goal: goals beyond the map are "
            "planned for (0 = goals off the map are refused)");
  }
  bool validate(std::string* why) const {
    if (!replanner.validate(why)) return false;
    if (robot_frame.empty() || cost_lethal_value <= cost_full_value) {
      if (why) *why = robot_frame.empty() ? "robot_frame is empty" : "cost_lethal_value must exceed cost_full_value";
      return false;
    }
    return true;
  }
};

struct PathFollowerNodeletConfig {
  planning::PathFollowerConfig follower;
  std::string robot_frame = "base_link";
  double control_rate_hz = 20.0;
  /// The path is dropped (robot stopped) when its stamp is older than this; the GlobalPlanner
  /// re-publishes its path every replan_period_s. 0 = never stale.
  double path_timeout_s = 10.0;
  double tf_max_age_s = 0.5;
  bool use_cost = true;
  int cost_lethal_value = 100;
  void visit(ConfigVisitor& v) {
    follower.visit(v);
    v.field("robot_frame", &robot_frame, {}, "robot frame, looked up in the path's frame");
    v.field("control_rate_hz", &control_rate_hz, 0.1, 1000.0, "[Hz] cmd_vel rate");
    v.field("path_timeout_s", &path_timeout_s, 0.0, 1e6,
            "[s] stop when the path's stamp is older (0 = never)");
    v.field("tf_max_age_s", &tf_max_age_s, 0.0, 3600.0,
            "[s] stop when the robot's pose is older (0 = any age)");
    v.field("use_cost", &use_cost, "subscribe to cost and stop for lethal cells ahead");
    v.field("cost_lethal_value", &cost_lethal_value, 1, 127, "cost grid values from here up are lethal");
  }
  bool validate(std::string* why) const {
    if (!follower.validate(why)) return false;
    if (robot_frame.empty()) {
      if (why) *why = "robot_frame is empty";
      return false;
    }
    return true;
  }
};

struct TraversabilityGridNodeletConfig {
  TraversabilityGridConfig grid;
  std::string base_frame = "base_link";
  std::string model;  ///< terrain MLP file (train_mlp); empty = no terrain_classes
  double tf_wait_s = 0.5;
  double tf_cache_s = 30.0;
  bool lazy = true;
  void visit(ConfigVisitor& v) {
    grid.visit(v);
    v.field("base_frame", &base_frame, {}, "robot frame: its pose is the robot's plane");
    v.field("model", &model, {}, "terrain MLP file (train_mlp --output); empty = no classes");
    v.field("tf_wait_s", &tf_wait_s, 0.0, 60.0, "[s] of newer sweeps a sweep may wait for tf");
    v.field("tf_cache_s", &tf_cache_s, 1.0, 3600.0, "[s] tf buffer length");
    v.field("lazy", &lazy, "subscribe to sweep only while an output has subscribers");
  }
  bool validate(std::string* why) const {
    if (base_frame.empty()) {
      if (why) *why = "base_frame must not be empty";
      return false;
    }
    return grid.validate(why);
  }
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
/// Also lists the sim_live node's SimLiveConfig (ros/sim_live.hpp), which follows the same policy.
struct NodeletConfigInfo {
  std::string name;
  std::vector<ConfigFieldInfo> fields;
  std::string yaml;
};
std::vector<NodeletConfigInfo> nodeletConfigs();

}  // namespace vegetation_nav
