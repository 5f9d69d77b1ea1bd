// label_bag: self-supervised training set for the remission classifier, offline.
//   label_bag --bag B --model M --output set.csv        (a recorded bag)
//   label_bag --scenario training --seed N [--model M]  (the simulator, in memory; prints
//                                                        label_agreement against the truth)
// Runs the SweepAssembler core and the VibrationLabeller core exactly as the nodelets do, as
// fast as the CPU allows, with a progress bar on stderr.
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/LaserScan.h>
#include <nav_msgs/Odometry.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "tool_args.hpp"
#include "tool_progress.hpp"
#include "vegetation_nav/core/vibration/labeller.hpp"
#include "vegetation_nav/core/sim/material.hpp"
#include "vegetation_nav/core/datasets/selfsup_dataset.hpp"
#include "vegetation_nav/core/sweep/sweep_assembler.hpp"
#include "vegetation_nav/core/io/training_set.hpp"
#include "vegetation_nav/core/vibration/vibration_classifier.hpp"
#include "vegetation_nav/core/datasets/vibration_dataset.hpp"
#include "vegetation_nav/ros/bag_reader.hpp"
#include "vegetation_nav/ros/conversions.hpp"
#include "vegetation_nav/ros/tf_scan_front_end.hpp"

using namespace vegetation_nav;

namespace {

void usage() {
  std::cerr
      << "usage: label_bag --bag B --model M [--output set.csv] [options]\n"
         "       label_bag --scenario training --seed N [--model M] [--output set.csv] [options]\n"
         "  --model PREFIX        vibration model (train_vibration); in simulator mode, if absent,\n"
         "                        one is trained in memory on the vibration tracks of seeds N+1, N+2\n"
         "  --output FILE         training-set CSV (written atomically at the end)\n"
         "  --border M            border distance [m] (default 1.0)\n"
         "  --min-probability P   window confidence threshold (default 0.8)\n"
         "  --wheel-track M --wheelbase M   footprint (default: platform / Pioneer 2AT)\n"
         "  --max-range M         only label points measured within M (default 0 = all)\n"
         "  --duration S          simulator mode: stop after S simulated seconds (0 = all)\n"
         "  --canopy FILE         simulator mode: grass canopy (config/sim_canopy_opaque.yaml)\n"
         "  bag topics: --scan scan --imu imu/data --odom odom --joint joint_states\n"
         "  scan front end (the SweepAssembler nodelet's parameters, bag and simulator):\n"
         "    --config FILE (a config/sweep_assembler.yaml)  --set NAME=VALUE\n"
         "    shortcuts: --mode nodding|fixed  --scans-per-sweep N  --distance-per-sweep M\n"
         "               --fixed-frame F  --base-frame F  --tilt-source tf|joint\n"
         "               --tilt-joint NAME  --tf-wait S\n"
         "    (the simulator picks the mode from its platform unless --mode is given)\n";
}


}  // namespace

int main(int argc, char** argv) {
  std::string bag_path, model_path, output, scenario, canopy_file;
  long long seed = -1;
  double duration = 0.0;
  std::string scan_topic = "scan", imu_topic = "imu/data", odom_topic = "odom",
              joint_topic = "joint_states";
  vegetation_nav::tools::ConfigValues front_values;
  bool mode_given = false;
  VibrationLabellerConfig lc;
  double wheel_track = 0.0, wheelbase = -1.0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] { return vegetation_nav::tools::argValue(argc, argv, &i, a); };
    auto shortcut = [&](const char* name) { front_values.emplace_back(name, next()); };
    if (vegetation_nav::tools::configArg(argc, argv, &i, &front_values)) continue;
    if (a == "--bag") bag_path = next();
    else if (a == "--mode") shortcut("mode"), mode_given = true;
    else if (a == "--scans-per-sweep") shortcut("scans_per_sweep");
    else if (a == "--distance-per-sweep") shortcut("distance_per_sweep");
    else if (a == "--fixed-frame") shortcut("fixed_frame");
    else if (a == "--base-frame") shortcut("base_frame");
    else if (a == "--tilt-source") shortcut("tilt_source");
    else if (a == "--tilt-joint") shortcut("tilt_joint");
    else if (a == "--tf-wait") shortcut("tf_wait_s");
    else if (a == "--model") model_path = next();
    else if (a == "--output") output = next();
    else if (a == "--scenario") scenario = next();
    else if (a == "--seed") seed = vegetation_nav::tools::argInt64(next());
    else if (a == "--duration") duration = vegetation_nav::tools::argDouble(next());
    else if (a == "--canopy") canopy_file = next();
    else if (a == "--border") lc.border_distance = vegetation_nav::tools::argDouble(next());
    else if (a == "--min-probability") lc.min_probability = vegetation_nav::tools::argDouble(next());
    else if (a == "--wheel-track") wheel_track = vegetation_nav::tools::argDouble(next());
    else if (a == "--wheelbase") wheelbase = vegetation_nav::tools::argDouble(next());
    else if (a == "--max-range") lc.max_range = vegetation_nav::tools::argDouble(next());
    else if (a == "--scan") scan_topic = next();
    else if (a == "--imu") imu_topic = next();
    else if (a == "--odom") odom_topic = next();
    else if (a == "--joint") joint_topic = next();
    else if (a == "--help" || a == "-h") {
      usage();
      return 0;
    } else {
      std::cerr << "label_bag: unknown argument " << a << "\n";
      usage();
      return 2;
    }
  }
  const bool sim_mode = !scenario.empty();
  if (sim_mode == !bag_path.empty()) {
    std::cerr << "label_bag: give either --bag or --scenario\n";
    usage();
    return 2;
  }
  if (sim_mode && seed < 0) {
    std::cerr << "label_bag: --scenario needs --seed N\n";
    return 2;
  }
  std::string err;
  // Bag mode: the recorded robot's front end (default tilt from tf, nodding). Simulator
  // mode: the same, with the platform's mode unless --mode says otherwise.
  ScanFrontEndConfig front_config;
  if (!sim_mode || mode_given) front_config.assembler.mode = "nodding";
  if (sim_mode) front_config.assembler.distance_per_sweep = 1.0;  // fixed tilt: a sweep per metre
  if (!applyConfigValues(front_values, "scan front end", &front_config, &err)) {
    std::cerr << "label_bag: bad parameters:\n" << err << "\n";
    return 2;
  }
  std::shared_ptr<VibrationClassifier> model;
  if (!model_path.empty()) {
    model = VibrationClassifier::load(model_path, &err);
    if (!model) {
      std::cerr << "label_bag: " << err << "\n";
      return 1;
    }
  } else if (sim_mode) {
    std::fprintf(stderr, "training the vibration classifier on vibration seeds %lld, %lld\n",
                 seed + 1, seed + 2);
    SvmTrainConfig svm;
    svm.log2_step = 2;
    // The grid search takes minutes: show it (the callback runs under the trainer's lock).
    vegetation_nav::tools::ProgressBar grid_bar("label_bag: vibration SVM grid");
    model = trainSimulatedVibrationClassifier(
        {std::uint64_t(seed) + 1, std::uint64_t(seed) + 2}, "", svm,
        [&grid_bar](const SvmGridPoint&, std::size_t done, std::size_t total) {
          grid_bar.update(double(done), double(total),
                          std::to_string(done) + "/" + std::to_string(total) + " grid points");
        },
        &err);
    grid_bar.done();
    if (!model) {
      std::cerr << "label_bag: " << err << "\n";
      return 1;
    }
    std::cout << "vibration_cv_accuracy: " << model->svm().cvAccuracy() << "\n";
  } else {
    std::cerr << "label_bag: --bag needs --model\n";
    return 2;
  }

  std::vector<LabelledSample> samples;
  const auto t_start = std::chrono::steady_clock::now();
  vegetation_nav::tools::ProgressBar bar("label_bag");
  VibrationLabellerStats lst;
  VibrationStreamStats wst;
  SweepAssemblerStats ast;

  std::vector<Material> truth;
  if (sim_mode) {
    SelfSupervisedSetConfig sc;
    sc.sim.scenario = scenario;
    sc.sim.seed = std::uint64_t(seed);
    sc.sim.duration = duration;
    sc.sim.canopy_file = canopy_file;
    sc.sim.assembler = front_config.assembler;
    sc.sim.mode_from_platform = !mode_given;
    sc.labeller = lc;
    sc.sim.progress = [&bar](double t, double total) { bar.update(t, total); };
    // An explicit footprint replaces the platform's (the other dimension: the default).
    sc.footprint_from_platform = wheel_track <= 0 && wheelbase < 0;
    if (wheel_track > 0) sc.labeller.wheel_track = wheel_track;
    if (wheelbase >= 0) sc.labeller.wheelbase = wheelbase;
    SelfSupervisedSet set;
    if (!simulateSelfSupervisedSet(sc, model, &set, nullptr, &err)) {
      std::cerr << "label_bag: " << err << "\n";
      return err.find("config") != std::string::npos ? 2 : 1;
    }
    bar.done();
    samples.swap(set.samples);
    truth.swap(set.truth);
    lst = set.labeller;
    wst = set.windows;
    ast.sweeps_emitted = set.sweeps.sweeps;
  } else {
    // Bag mode: the SweepAssembler nodelet's front end on the bag's tf (BagReader).
    BagReader reader;
    if (!reader.open(bag_path, 600.0, &err)) {
      std::cerr << "label_bag: " << err << "\n";
      return 1;
    }
    lc.wheel_track = wheel_track > 0 ? wheel_track : lc.wheel_track;
    lc.wheelbase = wheelbase >= 0 ? wheelbase : lc.wheelbase;
    if (!lc.validate(&err)) {
      std::cerr << "label_bag: " << err << "\n";
      return 2;
    }
    LabellingPipeline pipe(model, lc);
    TfScanFrontEnd front(front_config, &reader.tf());
    auto cb = [&samples](const LabelledSample& s) { samples.push_back(s); };
    auto onSweep = [&pipe](const Sweep& sw) { pipe.addSweep(sw); };
    reader.on(scan_topic, [&](const rosbag::MessageInstance& mi) {
      if (auto m = mi.instantiate<sensor_msgs::LaserScan>())
        if (front.addScan(m, onSweep)) reader.tf().clear();
    });
    reader.on(joint_topic, [&](const rosbag::MessageInstance& mi) {
      if (auto m = mi.instantiate<sensor_msgs::JointState>()) front.addJointState(*m);
    });
    reader.on(imu_topic, [&](const rosbag::MessageInstance& mi) {
      if (auto m = mi.instantiate<sensor_msgs::Imu>()) pipe.addImu(fromMsg(*m), cb);
    });
    reader.on(odom_topic, [&](const rosbag::MessageInstance& mi) {
      if (auto m = mi.instantiate<nav_msgs::Odometry>())
        pipe.addOdom(m->header.stamp.toSec(), fromMsg(m->pose.pose), m->twist.twist.linear.x,
                     m->twist.twist.angular.z, cb);
    });
    reader.afterEach([&] { front.drain(onSweep); });
    const bool played = reader.play([&bar](double d, double t) { bar.update(d, t); }, &err);
    front.finish(onSweep);
    pipe.flush(cb);
    bar.done();
    if (!played) std::cerr << "label_bag: " << err << " (continuing with what was read)\n";
    lst = pipe.labellerStats();
    wst = pipe.windowStats();
    ast = front.assemblerStats();
    const uint64_t no_tf = front.queueStats().dropped() + front.lookupFailures();
    std::cout << "scans_without_tf: " << no_tf << "\n"
              << "scans_no_tilt: " << front.stats().scans_no_tilt << "\n"
              << "mode: " << front_config.assembler.mode << "\n";
    if (no_tf > 0) std::cerr << "last tf problem: " << front.lastError() << "\n";
  }

  std::size_t agree = 0, joints_street = 0, no_class = 0;
  std::map<std::pair<int, int>, std::size_t> confusion;  // (label, material) of disagreements
  for (const auto& s : samples) {
    const Material m = s.tag < truth.size() ? truth[s.tag] : Material::None;
    // A return across a lawn edge (the canopy's edge_mixing) has no truth class: not scored.
    if (m == Material::None) {
      ++no_class;
      continue;
    }
    const bool ok = s.sample.label == 1 ? isVegetation(m) : isStreet(m);
    agree += ok;
    if (!ok) ++confusion[{s.sample.label, int(m)}];
    // Grass in the joints of a tiled path the wheels roll over: the vibration (rightly) says
    // paved, the beam hit grass. Counted separately; see docs/vibration.md.
    if (!ok && s.sample.label == 0 && m == Material::TileJointGrass) ++joints_street;
  }
  if (sim_mode)
    for (const auto& kv : confusion)
      std::cerr << "disagreement: label " << kv.first.first << " on material "
                << kv.first.second << ": " << kv.second << "\n";
  const double secs =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  const std::size_t scored = samples.size() - no_class;
  if (sim_mode)
    std::cout << "label_agreement: " << (scored == 0 ? 0.0 : double(agree) / scored) << "\n"
              << "label_agreement_tile_joints_as_paved: "
              << (scored == 0 ? 0.0 : double(agree + joints_street) / scored) << "\n"
              << "samples_street_on_tile_joint_grass: " << joints_street << "\n"
              << "samples_without_truth_class: " << no_class << "\n";
  std::cout << "samples_vegetation: " << lst.kept_vegetation << "\n"
            << "samples_street: " << lst.kept_street << "\n"
            << "share_kept: " << lst.shareKept() << "\n"
            << "candidates: " << lst.candidates << "\n"
            << "dropped_border: " << lst.dropped_border << "\n"
            << "dropped_low_probability: " << lst.dropped_low_probability << "\n"
            << "windows: " << lst.windows << "\n"
            << "windows_vegetation: " << lst.windows_vegetation << "\n"
            << "windows_street: " << lst.windows_street << "\n"
            << "windows_low_probability: " << lst.windows_low_probability << "\n"
            << "class_changes: " << lst.class_changes << "\n"
            << "windows_broken: " << wst.windows_broken << "\n"
            << "windows_no_odom: " << wst.windows_no_odom << "\n"
            << "sweeps: " << ast.sweeps_emitted << "\n"
            << "seconds: " << secs << "\n";
  if (!output.empty()) {
    std::vector<TrainingSample> ts;
    ts.reserve(samples.size());
    for (const auto& s : samples) ts.push_back(s.sample);
    if (!writeTrainingSetCsv(output, ts, &err)) {
      std::cerr << "label_bag: " << err << "\n";
      return 1;
    }
    std::cout << "output: " << output << "\n";
  }
  return 0;
}
