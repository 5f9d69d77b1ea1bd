// bench_sweep: throughput of the scan front end (SweepAssembler: assembly + normals +
// incidence) on one core.
// Scan lines come from a simulated bag (--bag FILE: LaserScan + /tf, /tf_static) or, by
// default, from the simulator run in memory; they are posed first (tf lookups are not timed,
// the nodelet does them too but they are tf's cost), then fed through the assembler in a
// loop for at least --min-time seconds, then again with the normals' crease test on
// (crease_test_time_ratio: its cost per point against the default, same run). (No PCL
// baseline: the package does not link PCL.)
#include <sensor_msgs/LaserScan.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

#include "tool_args.hpp"
#include "vegetation_nav/core/datasets/sim_scan_poser.hpp"
#include "vegetation_nav/core/sim/simulator.hpp"
#include "vegetation_nav/core/sweep/scan_front_end.hpp"
#include "vegetation_nav/ros/bag_reader.hpp"
#include "vegetation_nav/ros/tf_scan_front_end.hpp"

using namespace vegetation_nav;

namespace {

void usage() {
  std::fprintf(stderr,
               "usage: bench_sweep [--bag FILE [--scan-topic /scan] [--fixed-frame odom]\n"
               "                   [--base-frame base_link]] [--scenario test] [--seed N]\n"
               "                   [--duration S] [--mode nodding|fixed] [--min-time S]\n");
}

/// Poses every scan of the bag up front with the nodelet's own lookups (TfScanFrontEnd::pose
/// on the whole tf of the bag), so the timed loop measures the core only.
bool loadBag(const std::string& path, const std::string& topic, const ScanFrontEndConfig& config,
             std::vector<PosedScan>* lines, std::string* err) {
  BagReader reader;
  if (!reader.open(path, 1e5, err) || !reader.loadTf(err)) return false;
  for (const std::string& t : reader.untypedTopics())
    std::fprintf(stderr, "bench_sweep: warning: topic %s has no message type in the bag\n",
                 t.c_str());
  std::fprintf(stderr, "bench_sweep: %llu transforms read from the bag (%llu rejected)\n",
               (unsigned long long)reader.tfTransforms(), (unsigned long long)reader.tfRejected());
  TfScanFrontEnd front(config, &reader.tf());
  PosedScan line;
  for (const rosbag::MessageInstance& m : rosbag::View(reader.bag(), rosbag::TopicQuery(topic))) {
    const auto msg = m.instantiate<sensor_msgs::LaserScan>();
    if (msg && front.pose(*msg, tfFrameId(msg->header.frame_id), true, &line))
      lines->push_back(line);
  }
  if (front.lookupFailures())
    std::fprintf(stderr, "bench_sweep: %llu scans without tf skipped (last: %s)\n",
                 (unsigned long long)front.lookupFailures(), front.lastError().c_str());
  if (lines->empty()) {
    *err = "no usable scans on " + topic;
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::string bag, topic = "/scan", fixed = "odom", base = "base_link", mode;
  sim::SimConfig sim_config;
  sim_config.scenario = "test";
  sim_config.duration = 120.0;
  double min_time = 3.0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] { return vegetation_nav::tools::argValue(argc, argv, &i, a); };
    if (a == "--bag")
      bag = next();
    else if (a == "--scan-topic")
      topic = next();
    else if (a == "--fixed-frame")
      fixed = next();
    else if (a == "--base-frame")
      base = next();
    else if (a == "--scenario")
      sim_config.scenario = next();
    else if (a == "--seed")
      sim_config.seed = vegetation_nav::tools::argUint(next());
    else if (a == "--duration")
      sim_config.duration = vegetation_nav::tools::argDouble(next());
    else if (a == "--mode")
      mode = next();
    else if (a == "--min-time")
      min_time = vegetation_nav::tools::argDouble(next());
    else if (a == "-h" || a == "--help") {
      usage();
      return 0;
    } else {
      std::fprintf(stderr, "bench_sweep: unknown argument '%s'\n", a.c_str());
      usage();
      return 2;
    }
  }

  std::vector<PosedScan> lines;
  std::string err;
  ScanFrontEndConfig config;
  config.assembler.fixed_frame = fixed;
  config.base_frame = base;
  if (!bag.empty()) {
    config.assembler.mode = mode.empty() ? "nodding" : mode;
    if (!loadBag(bag, topic, config, &lines, &err)) {
      std::fprintf(stderr, "bench_sweep: %s: %s\n", bag.c_str(), err.c_str());
      return 1;
    }
  } else {
    sim::Simulator sim(sim_config);
    SimScanPoser poser([&](const PosedScan& p, const sim::SimScan&) { lines.push_back(p); });
    if (!sim.init(&err) || !sim.run(poser, nullptr, &err)) {
      std::fprintf(stderr, "bench_sweep: simulation failed: %s\n", err.c_str());
      return 1;
    }
    poser.finish();
    config.assembler.mode = mode.empty() ? sim.platform().tilt_mode : mode;
  }
  mode = config.assembler.mode;
  std::string why;
  if (!config.validate(&why)) {
    std::fprintf(stderr, "bench_sweep: %s\n", why.c_str());
    return 2;
  }
  struct Timing {
    uint64_t points = 0, valid = 0, sweeps = 0, passes = 0;
    double elapsed = 0.0, cpu = 0.0;
  };
  // CPU time of this thread is the "one core" figure; the machine may be shared, which
  // stretches wall time without slowing the core. Both are printed.
  auto cpu_now = []() {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  };
  auto run = [&](const ScanFrontEndConfig& c) {
    Timing t;
    Sweep sweep;
    const double c0 = cpu_now();
    const auto t0 = std::chrono::steady_clock::now();
    do {
      // A fresh front end per pass: the same stamps again would be a bag loop.
      ScanFrontEnd front(c);
      for (const PosedScan& l : lines) {
        if (front.addScan(l, &sweep)) {
          t.points += sweep.points.size();
          ++t.sweeps;
        }
      }
      if (front.flush(&sweep)) {
        t.points += sweep.points.size();
        ++t.sweeps;
      }
      t.valid += front.assembler().stats().points_valid;
      ++t.passes;
      t.elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      t.cpu = cpu_now() - c0;
    } while (t.cpu < min_time);
    return t;
  };
  const Timing main_run = run(config);
  // The same lines with the normals' crease test on (off by default): its cost, same run.
  ScanFrontEndConfig crease = config;
  if (!(crease.assembler.normals.max_crease_deg > 0)) crease.assembler.normals.max_crease_deg = 40;
  const Timing crease_run = run(crease);
  const uint64_t points = main_run.points, valid = main_run.valid, sweeps = main_run.sweeps;
  const uint64_t passes = main_run.passes;
  const double cpu = main_run.cpu, elapsed = main_run.elapsed;

  std::printf("source: %s\n",
              bag.empty() ? ("simulator:" + sim_config.scenario).c_str() : bag.c_str());
  std::printf("mode: %s\nscan_lines: %zu\npasses: %llu\nsweeps: %llu\n", mode.c_str(), lines.size(),
              static_cast<unsigned long long>(passes), static_cast<unsigned long long>(sweeps));
  std::printf("cpu_seconds: %.2f\nwall_seconds: %.2f\n", cpu, elapsed);
  std::printf("sweep_points_per_s: %.0f\n", points / cpu);
  std::printf("sweep_valid_points_per_s: %.0f\n", valid / cpu);
  std::printf("sweep_points_per_s_wall: %.0f\n", points / elapsed);
  std::printf("sweeps_per_s: %.1f\n", sweeps / cpu);
  std::printf("lms291_points_per_s: %d\n", 75 * 181);
  std::printf("crease_test_deg: %g\n", crease.assembler.normals.max_crease_deg);
  std::printf("crease_test_points_per_s: %.0f\n", crease_run.points / crease_run.cpu);
  std::printf("crease_test_time_ratio: %.3f\n",
              (crease_run.cpu / crease_run.points) / (cpu / points));
  return 0;
}
