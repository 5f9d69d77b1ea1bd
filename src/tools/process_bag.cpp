// process_bag: the nodelets' pipeline offline, as fast as the CPU allows, on the very same
// classes the nodelets construct:
//   bag (/scan, /joint_states, /tf, /tf_static) -> BagReader -> TfScanFrontEnd (the ordered tf
//   wait queue + ScanFrontEnd/SweepAssembler) -> RemissionClassifier
// optionally writing /sweep and /classified (with p_vegetation) plus the input tf to OUT.bag
// for rviz. Evaluation only (core/evaluation, never fed back into the pipeline): the
// simulator's /truth/material gives per-point precision/recall with a per-material breakdown,
// or a truth-labelled training set (--truth-training-set: the paper's hand-chosen areas).
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/PointCloud2.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "tool_args.hpp"
#include "tool_progress.hpp"
#include "vegetation_nav/core/evaluation/confusion.hpp"
#include "vegetation_nav/core/evaluation/truth_rows.hpp"
#include "vegetation_nav/core/io/training_set.hpp"
#include "vegetation_nav/core/remission/remission_classifier.hpp"
#include "vegetation_nav/core/sim/material.hpp"
#include "vegetation_nav/ros/bag_reader.hpp"
#include "vegetation_nav/ros/conversions.hpp"
#include "vegetation_nav/ros/sweep_conversions.hpp"
#include "vegetation_nav/ros/tf_scan_front_end.hpp"

using namespace vegetation_nav;
namespace tools = vegetation_nav::tools;

namespace {

void usage(FILE* f) {
  std::fprintf(
      f,
      "usage: process_bag --bag B [--model PREFIX] [options]\n"
      "  --model PREFIX          remission model (train_remission); absent = sweeps only\n"
      "  --output OUT.bag        write /sweep, /classified, /tf, /tf_static (for rviz)\n"
      "  --config FILE           parameters as in config/pipeline.yaml: sections\n"
      "                          sweep_assembler: and remission_classifier: (nodelet names)\n"
      "  --set NAME=VALUE        one parameter, e.g. --set sweep_assembler/normals/min_gate=0.2\n"
      "                          (every nodelet parameter; see the README tables)\n"
      "  shortcuts: --mode nodding|fixed  --scans-per-sweep N  --distance-per-sweep M\n"
      "             --max-range M  --fixed-frame F  --base-frame F  --tilt-source tf|joint\n"
      "             --tilt-joint NAME  --tf-wait S\n"
      "  --scan T --joint-states T   topics (default scan, joint_states)\n"
      "  --no-truth              skip the evaluation against /truth/material\n"
      "  --truth-training-set F  write a training CSV labelled by /truth/material\n"
      "                          (street/vegetation points within max_range; no model needed)\n"
      "  --truth-stride N        keep every N-th such point (default 5)\n"
      "  --quiet                 no progress bar\n");
}

// ---------------------------------------------------------------------------------------
// Evaluation only: the simulator's per-beam truth, matched to sweep rows by line stamp.
class TruthEvaluation {
 public:
  TruthEvaluation(double max_range, std::string training_path, int stride)
      : truth_(4000, 0.5f), max_range_(max_range), training_path_(std::move(training_path)),
        stride_(std::max(1, stride)) {}

  void addTruth(const sensor_msgs::LaserScan& m) {
    std::vector<Material> material(m.intensities.size());
    for (std::size_t i = 0; i < m.intensities.size(); ++i)
      material[i] = static_cast<Material>(static_cast<uint8_t>(m.intensities[i]));
    truth_.add(m.header.stamp.toSec(), std::move(material), m.ranges);
    have_truth_ = true;
  }

  /// outcome/p may be empty (no model).
  void score(const Sweep& sw, const std::vector<float>& p,
             const std::vector<RemissionOutcome>& outcome) {
    if (!truth_.match(sw, &materials_)) ++sweeps_unmatched_;
    for (std::size_t k = 0; k < sw.points.size(); ++k) {
      const SweepPoint& pt = sw.points[k];
      const Material m = materials_[k];
      if (!pt.valid() || m == Material::None) continue;
      ++points_with_truth_;
      const bool veg = isVegetation(m), street = isStreet(m);
      if (!(veg || street) || !(pt.range <= max_range_)) continue;
      if (!training_path_.empty() && std::isfinite(pt.incidence) && std::isfinite(pt.remission) &&
          (counter_++ % stride_) == 0) {
        TrainingSample s;
        s.range = pt.range;
        s.incidence = pt.incidence;
        s.remission = pt.remission;
        s.label = veg ? 1 : 0;
        s.x = pt.x;
        s.y = pt.y;
        s.z = pt.z;
        s.stamp = sw.stamp_end;
        training_.push_back(s);
      }
      if (outcome.empty()) continue;
      if (outcome[k] != RemissionOutcome::Classified) {
        ++no_evidence_;
        continue;
      }
      materials_confusion_.add(m, p[k] >= 0.5f);
    }
  }

  bool haveTruth() const { return have_truth_; }
  void print(bool with_model) const {
    std::printf("eval_points_with_truth: %llu\n", (unsigned long long)points_with_truth_);
    std::printf("eval_rows_matched: %llu\neval_rows_without_truth: %llu\n"
                "eval_rows_mismatched: %llu\n",
                (unsigned long long)truth_.rowsMatched(),
                (unsigned long long)truth_.rowsWithoutTruth(),
                (unsigned long long)truth_.rowsMismatched());
    if (!with_model) return;
    const BinaryConfusion c = materials_confusion_.binary();
    std::printf("classified_points: %llu\npoints_no_evidence: %llu\n", (unsigned long long)c.total(),
                (unsigned long long)no_evidence_);
    std::printf("point_precision: %.4f\npoint_recall: %.4f\npoint_accuracy: %.4f\n"
                "street_recall: %.4f\n",
                c.precision(), c.recall(), c.accuracy(), c.streetRecall());
    std::fputs(c.report("point_").c_str(), stdout);
    std::fputs(materials_confusion_.report("point_material_").c_str(), stdout);
  }
  bool writeTraining(std::string* err) const {
    if (training_path_.empty()) return true;
    if (!writeTrainingSetCsv(training_path_, training_, err)) return false;
    std::size_t veg = 0;
    for (const auto& s : training_) veg += s.label == 1;
    std::printf("truth_training_set: %s\ntruth_training_vegetation: %zu\n"
                "truth_training_street: %zu\n",
                training_path_.c_str(), veg, training_.size() - veg);
    return true;
  }

 private:
  TruthRows truth_;  // /truth/material carries noise-free ranges: match within 0.5 m
  double max_range_;
  std::string training_path_;
  std::size_t stride_, counter_ = 0;
  bool have_truth_ = false;
  std::vector<Material> materials_;
  std::vector<TrainingSample> training_;
  MaterialConfusion materials_confusion_;
  uint64_t points_with_truth_ = 0, no_evidence_ = 0, sweeps_unmatched_ = 0;
};
// ---------------------------------------------------------------------------------------

}  // namespace

int main(int argc, char** argv) {
  std::string bag_path, model_path, output, training_path;
  std::string scan_topic = "scan", joint_topic = "joint_states";
  tools::ConfigValues values;
  bool quiet = false, use_truth = true;
  int stride = 5;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] { return tools::argValue(argc, argv, &i, a); };
    auto shortcut = [&](const char* name) { values.emplace_back(name, next()); };
    if (tools::configArg(argc, argv, &i, &values)) continue;
    if (a == "--bag") bag_path = next();
    else if (a == "--model") model_path = next();
    else if (a == "--output") output = next();
    else if (a == "--mode") shortcut("sweep_assembler/mode");
    else if (a == "--scans-per-sweep") shortcut("sweep_assembler/scans_per_sweep");
    else if (a == "--distance-per-sweep") shortcut("sweep_assembler/distance_per_sweep");
    else if (a == "--fixed-frame") shortcut("sweep_assembler/fixed_frame");
    else if (a == "--base-frame") shortcut("sweep_assembler/base_frame");
    else if (a == "--tilt-source") shortcut("sweep_assembler/tilt_source");
    else if (a == "--tilt-joint") shortcut("sweep_assembler/tilt_joint");
    else if (a == "--tf-wait") shortcut("sweep_assembler/tf_wait_s");
    else if (a == "--max-range") shortcut("remission_classifier/max_range");
    else if (a == "--scan") scan_topic = next();
    else if (a == "--joint-states") joint_topic = next();
    else if (a == "--no-truth") use_truth = false;
    else if (a == "--truth-training-set") training_path = next();
    else if (a == "--truth-stride") stride = tools::argInt(next());
    else if (a == "--quiet") quiet = true;
    else if (a == "--help" || a == "-h") {
      usage(stdout);
      return 0;
    } else {
      std::fprintf(stderr, "process_bag: unknown argument %s\n", a.c_str());
      usage(stderr);
      return 2;
    }
  }
  if (bag_path.empty()) {
    std::fprintf(stderr, "process_bag: --bag is required\n");
    usage(stderr);
    return 2;
  }
  // Every parameter belongs to a stage, by its nodelet's name.
  ScanFrontEndConfig fc;
  RemissionClassifierConfig rc;
  std::string err, err2;
  bool ok = true;
  for (const auto& kv : values)
    if (kv.first.rfind("sweep_assembler/", 0) != 0 && kv.first.rfind("remission_classifier/", 0) != 0) {
      std::fprintf(stderr, "process_bag: unknown parameter '%s' (sections: sweep_assembler/, "
                           "remission_classifier/)\n", kv.first.c_str());
      ok = false;
    }
  ok = applyConfigValues(tools::configSection(values, "sweep_assembler/"), "sweep_assembler", &fc, &err) && ok;
  ok = applyConfigValues(tools::configSection(values, "remission_classifier/"), "remission_classifier",
                         &rc, &err2) && ok;
  if (!ok || stride < 1) {
    std::fprintf(stderr, "process_bag: bad parameters:\n%s%s%s\n", err.c_str(),
                 err.empty() || err2.empty() ? "" : "\n", err2.c_str());
    return 2;
  }
  std::unique_ptr<RemissionClassifier> classifier;
  if (!model_path.empty()) {
    classifier = std::make_unique<RemissionClassifier>(rc);
    if (!classifier->load(model_path, &err)) {
      std::fprintf(stderr, "process_bag: %s\n", err.c_str());
      return 1;
    }
  }
  BagReader reader;
  if (!reader.open(bag_path, 120.0, &err)) {
    std::fprintf(stderr, "process_bag: %s\n", err.c_str());
    return 1;
  }
  rosbag::Bag out;
  if (!output.empty()) {
    try {
      out.open(output + ".partial", rosbag::bagmode::Write);
      out.setCompression(rosbag::compression::LZ4);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "process_bag: cannot write %s: %s\n", output.c_str(), e.what());
      return 1;
    }
  }

  TfScanFrontEnd front(fc, &reader.tf());
  TruthEvaluation eval(rc.max_range, training_path, stride);
  RemissionStats rstats;
  std::vector<float> p;
  std::vector<RemissionOutcome> outcome;
  sensor_msgs::PointCloud2 cloud;
  uint64_t sweeps_written = 0, bad_clouds = 0;
  const auto wall0 = std::chrono::steady_clock::now();

  auto onSweep = [&](const Sweep& sw) {
    outcome.clear();
    if (classifier) {
      classifier->classify(sw, &p, &rstats);
      outcome.resize(sw.points.size());
      for (std::size_t k = 0; k < sw.points.size(); ++k) {
        const SweepPoint& pt = sw.points[k];
        classifier->probability(pt.range, pt.incidence, pt.remission, &outcome[k]);
      }
    }
    if (use_truth) eval.score(sw, p, outcome);
    if (output.empty()) return;
    const ros::Time t = toRosTime(sw.stamp_end);
    std::string why;
    if (!toMsg(sw, &cloud, {}, &why)) {
      ++bad_clouds;
      return;
    }
    out.write("/sweep", t, cloud);
    if (classifier) {
      if (!toMsg(sw, &cloud, {{"p_vegetation", &p}}, &why)) {
        ++bad_clouds;
        return;
      }
      out.write("/classified", t, cloud);
    }
    ++sweeps_written;
  };

  reader.on(scan_topic, [&](const rosbag::MessageInstance& mi) {
    if (auto m = mi.instantiate<sensor_msgs::LaserScan>()) {
      if (front.addScan(m, onSweep)) {
        std::fprintf(stderr, "process_bag: time went backwards at %.3f s: tf and sweep reset\n",
                     m->header.stamp.toSec());
        reader.tf().clear();
      }
    }
  });
  reader.on(joint_topic, [&](const rosbag::MessageInstance& mi) {
    if (auto m = mi.instantiate<sensor_msgs::JointState>()) front.addJointState(*m);
  });
  if (use_truth)
    reader.on("truth/material", [&](const rosbag::MessageInstance& mi) {
      if (auto m = mi.instantiate<sensor_msgs::LaserScan>()) eval.addTruth(*m);
    });
  reader.afterEach([&] { front.drain(onSweep); });
  tools::ProgressBar bar("process_bag");
  const bool played = reader.play(
      [&](double done, double total) {
        if (!quiet)
          bar.update(done, total,
                     "sweeps " + std::to_string(front.assemblerStats().sweeps_emitted));
      },
      &err);
  bar.done();
  front.finish(onSweep);
  if (!played) std::fprintf(stderr, "process_bag: %s (continuing with what was read)\n", err.c_str());
  if (!output.empty()) {
    // The input tf, for rviz (written after the clouds: rosbag sorts by time on play).
    for (const rosbag::MessageInstance& mi :
         rosbag::View(reader.bag(), rosbag::TopicQuery(std::vector<std::string>{"/tf", "/tf_static"})))
      out.write(mi.getTopic(), mi.getTime(), mi);
    out.close();
    if (std::rename((output + ".partial").c_str(), output.c_str()) != 0) {
      std::fprintf(stderr, "process_bag: cannot rename to %s\n", output.c_str());
      return 1;
    }
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const double span = reader.endTime() - reader.beginTime();
  const SweepAssemblerStats& s = front.assemblerStats();
  const TfWaitQueueStats& q = front.queueStats();
  std::printf("bag_seconds: %.1f\nwall_seconds: %.2f\n", span, secs);
  std::printf("realtime_factor: %.1f\n", secs > 0 ? span / secs : 0.0);
  std::printf("scans: %llu\nscans_accepted: %llu\nscans_without_tf: %llu\n",
              (unsigned long long)front.stats().scans, (unsigned long long)s.scans_accepted,
              (unsigned long long)(q.dropped() + front.lookupFailures()));
  std::printf("sweeps: %llu\nsweep_points_valid: %llu\n", (unsigned long long)s.sweeps_emitted,
              (unsigned long long)s.points_valid);
  if (q.dropped() + front.lookupFailures() > 0)
    std::fprintf(stderr, "last tf problem: %s\n", front.lastError().c_str());
  if (classifier) {
    std::printf("points_classified_by_model: %llu\npoints_vegetation: %llu\n",
                (unsigned long long)rstats.classified, (unsigned long long)rstats.vegetation);
    std::printf("points_outside_training_coverage: %llu\n", (unsigned long long)rstats.uncovered);
  }
  if (bad_clouds) std::printf("clouds_not_converted: %llu\n", (unsigned long long)bad_clouds);
  if (!output.empty())
    std::printf("output: %s\nsweeps_written: %llu\n", output.c_str(),
                (unsigned long long)sweeps_written);
  if (use_truth && eval.haveTruth()) {
    eval.print(classifier != nullptr);
    if (!eval.writeTraining(&err)) {
      std::fprintf(stderr, "process_bag: %s\n", err.c_str());
      return 1;
    }
  } else if (!training_path.empty()) {
    std::fprintf(stderr, "process_bag: --truth-training-set needs /truth/material in the bag\n");
    return 1;
  }
  return played ? 0 : 1;
}
