// Test node of load.test: launch/pipeline.launch's manager (SweepAssembler, RemissionClassifier,
// VibrationLabeller, VegetationMap) fed by the live simulator at `rate` (10) times real time for
// `duration_s` (60) wall seconds: the LMS291's 75 Hz scans arrive at 750 Hz, the 100 Hz IMU at
// 1000 Hz, joint_states/tf and odometry likewise. Fixture (in fixture_dir): a small remission
// model (rostest_fixture::trainRemissionModel) and a small vibration model (train_vibration);
// the stages' loaders wait for fixture_dir/ready. The simulator runs in this process
// (SimLiveNode, as the sim_live tool runs it), so the scans it published are known exactly.
//
// Sim time (/clock), not wall time: the simulator's streams keep their real spacing in stamps
// (75 scans per second of stamps, the tilt moving 0.56 rad per second of stamps), so tf, the
// tf wait queue's wait_s, the labeller's windows and every sweep look as they do on a robot;
// only more of them arrive per wall second. Stamping at wall time would instead compress the
// data (a nod 10x as fast), which is other data, not more load.
//
// The robot drives a 5 m circle over street and lawn: the map's area stays bounded, so memory
// has no reason to grow after the first laps. Checks: drops are all counted in /diagnostics
// (scans published = the assembler's scans_in + scans_missed, bar the very last ones), the tf
// wait queue stays within its bound, the manager's VmRSS late in the run is not far above early
// in the run and VmHWM stays <= 1024 MB, and the manager is still alive and still publishing at
// the end. Prints load_* key: value lines (load_scans_dropped_share, load_peak_rss_mb, ...).
#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/Twist.h>
#include <gtest/gtest.h>
#include <ros/master.h>
#include <ros/network.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <xmlrpcpp/XmlRpcClient.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>

#include "rostest_fixture.hpp"
#include "vegetation_nav/ros/conversions.hpp"
#include "vegetation_nav/ros/sim_live.hpp"

using namespace vegetation_nav;

namespace {

const char* const kStages[] = {"sweep_assembler", "remission_classifier", "vibration_labeller",
                               "vegetation_map"};

struct StageDiag {
  std::map<std::string, std::string> values;
  int level = -1;
  std::string message;
  ros::WallTime at;
};
std::mutex g_mutex;
std::map<std::string, StageDiag> g_diag;  ///< newest status per stage

void onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
  std::lock_guard<std::mutex> l(g_mutex);
  for (const auto& st : m->status)
    for (const char* stage : kStages)
      if (st.name.find(std::string(stage) + ":") <= 1) {  // "/<nodelet name>: <status name>"
        StageDiag& d = g_diag[stage];
        d.level = st.level;
        d.message = st.message;
        d.at = ros::WallTime::now();
        for (const auto& kv : st.values) d.values[kv.key] = kv.value;
      }
}

std::map<std::string, StageDiag> diagnostics() {
  std::lock_guard<std::mutex> l(g_mutex);
  return g_diag;
}

/// A counter of a stage's newest status (-1 if missing).
double value(const std::map<std::string, StageDiag>& d, const std::string& stage,
             const std::string& key) {
  auto s = d.find(stage);
  if (s == d.end()) return -1;
  auto v = s->second.values.find(key);
  return v == s->second.values.end() ? -1 : std::strtod(v->second.c_str(), nullptr);
}

/// The pid of a ROS node, from its own XML-RPC API (what `rosnode info` asks); -1 if unknown.
int nodePid(const std::string& node) {
  XmlRpc::XmlRpcValue args, result, payload;
  args[0] = ros::this_node::getName();
  args[1] = node;
  if (!ros::master::execute("lookupNode", args, result, payload, false)) return -1;
  std::string host;
  uint32_t port = 0;
  if (!ros::network::splitURI(std::string(payload), host, port)) return -1;
  XmlRpc::XmlRpcClient client(host.c_str(), int(port), "/");
  XmlRpc::XmlRpcValue request, response;
  request[0] = ros::this_node::getName();
  if (!client.execute("getPid", request, response) ||
      response.getType() != XmlRpc::XmlRpcValue::TypeArray || response.size() < 3 ||
      int(response[0]) != 1)
    return -1;
  return int(response[2]);
}

/// VmRSS and VmHWM of a process [MB]; false if it is gone.
bool memoryMb(int pid, double* rss, double* hwm) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/status");
  if (!f) return false;
  std::string line;
  *rss = *hwm = -1;
  while (std::getline(f, line)) {
    std::istringstream is(line);
    std::string key;
    double kb = 0;
    is >> key >> kb;
    if (key == "VmRSS:") *rss = kb / 1024.0;
    if (key == "VmHWM:") *hwm = kb / 1024.0;
  }
  return *rss >= 0 && *hwm >= 0;
}

bool waitFor(const std::function<bool()>& done, double timeout_s) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout_s);
  while (ros::ok() && ros::WallTime::now() < end) {
    if (done()) return true;
    ros::WallDuration(0.2).sleep();
  }
  return done();
}

}  // namespace

TEST(Load, PipelineAtTenTimesTheSensorRates) {
  ros::NodeHandle nh, pnh("~");
  std::string dir, manager = "/vegetation_nav_manager";
  double duration = 60.0, rate = 10.0;
  ASSERT_TRUE(pnh.getParam("fixture_dir", dir)) << "~fixture_dir (the stages wait for <dir>/ready)";
  pnh.getParam("duration_s", duration);
  pnh.getParam("rate", rate);
  pnh.getParam("manager", manager);
  ASSERT_GT(duration, 0.0);
  ASSERT_GT(rate, 0.0);
  ASSERT_EQ(std::system(("mkdir -p " + dir).c_str()), 0);

  // --- fixture: the models the launch file names, then the stages may start ---
  const std::string bin = rostest_fixture::toolDir();
  ASSERT_TRUE(
      rostest_fixture::trainRemissionModel(bin, dir, "train", "training", 11, 20, "", "remission"));
  ASSERT_EQ(
      rostest_fixture::run(bin +
                               "/train_vibration --scenario vibration --seeds 3 --grid 0,0,4,4 "
                               "--search-samples 300 --output " +
                               dir + "/vibration",
                           dir),
      0);
  std::FILE* ready = std::fopen((dir + "/ready").c_str(), "w");
  ASSERT_NE(ready, nullptr);
  std::fclose(ready);

  ros::Subscriber diag_sub = nh.subscribe("/diagnostics", 100, onDiagnostics);
  ros::AsyncSpinner spinner(2);
  spinner.start();
  // Every stage initialised: their services exist and the manager listens to the raw streams.
  const bool up = waitFor(
      [&] {
        return ros::service::exists("/remission_classifier/set_parameters", false) &&
               ros::service::exists("/vegetation_map/save", false) &&
               rostest_fixture::subscribes("/scan", manager) &&
               rostest_fixture::subscribes("/imu/data", manager) &&
               rostest_fixture::subscribes("/classified", manager);
      },
      90.0);
  ASSERT_TRUE(up) << "the pipeline's stages did not come up in " << manager;
  const int pid = nodePid(manager);
  ASSERT_GT(pid, 0) << "no pid for " << manager;
  ros::WallDuration(0.5).sleep();

  // --- the simulator: training world, a circle over street and lawn ---
  SimLiveConfig sc;
  sc.scenario = "training";
  sc.seed = 12;
  sc.realtime_factor = rate;
  // 50 ms of sim time per /clock tick = 5 ms wall at 10x: finer ticks cost thread hand-overs
  // the loaded machine cannot keep up with (the streams keep their own rates either way).
  sc.clock_step_s = 0.05;
  sc.truth_scans = false;
  sc.cmd_timeout_s = 0.0;  // one command holds; 0.5 s of sim time is only 50 ms wall here
  sc.custom_start = true;
  sc.start_x = 25.0;
  sc.start_y = 0.0;
  sc.duration_s = duration * rate;
  SimLiveNode sim(sc, nh);
  std::string why;
  ASSERT_TRUE(sim.init(&why)) << why;
  ros::Publisher cmd = nh.advertise<geometry_msgs::Twist>("cmd_vel", 10);
  geometry_msgs::Twist twist;
  twist.linear.x = 0.4;
  twist.angular.z = 0.4 / 5.0;
  cmd.publish(twist);
  ros::WallDuration(0.2).sleep();

  std::atomic<bool> done{false};
  bool sim_ok = false;
  const ros::WallTime wall0 = ros::WallTime::now();
  std::thread sim_thread([&] {
    sim_ok = sim.run(&why);
    done = true;
  });

  // --- under load: memory, the tf wait queue, progress ---
  double rss_early = -1, rss_late = -1, hwm = -1, max_waiting = 0;
  std::map<std::string, StageDiag> at_three_quarters;
  // Early = once the labeller's sweep index is full (max_age of sim time), which the map's
  // bounded area and the training set's slow growth should not outgrow much.
  double max_age = 120.0;
  ros::param::get("/vibration_labeller/max_age", max_age);
  const double t_early = std::max(0.25 * duration, std::min(0.5 * duration, 1.1 * max_age / rate));
  bool alive = true;
  while (!done && ros::ok()) {
    ros::WallDuration(1.0).sleep();
    cmd.publish(twist);
    const double t = (ros::WallTime::now() - wall0).toSec();
    double rss, h;
    if (!memoryMb(pid, &rss, &h)) {
      alive = false;
      break;
    }
    hwm = h;
    rss_late = rss;
    if (rss_early < 0 && t >= t_early) rss_early = rss;
    const auto d = diagnostics();
    max_waiting = std::max(max_waiting, value(d, "sweep_assembler", "scans_waiting_for_tf"));
    if (at_three_quarters.empty() && t >= 0.75 * duration) at_three_quarters = d;
  }
  sim_thread.join();
  const double wall = (ros::WallTime::now() - wall0).toSec();
  ASSERT_TRUE(alive) << "the manager (pid " << pid << ") died under load";
  ASSERT_TRUE(sim_ok) << why;
  const uint64_t published = sim.scansPublished();

  // The stages' diagnostics run on sim-time timers: keep the clock going (no data) while the
  // queues drain, so the final counters get published.
  ros::Publisher clock = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
  double t_sim = sc.start_time_s + sim.simulator().time();
  const ros::WallTime drain_end = ros::WallTime::now() + ros::WallDuration(3.0);
  while (ros::WallTime::now() < drain_end) {
    t_sim += 0.01 * rate;
    rosgraph_msgs::Clock c;
    c.clock = toRosTime(t_sim);
    clock.publish(c);
    ros::WallDuration(0.01).sleep();
  }
  const auto d = diagnostics();
  double rss_end = -1, hwm_end = -1;
  EXPECT_TRUE(memoryMb(pid, &rss_end, &hwm_end)) << "the manager is gone after the run";
  EXPECT_EQ(nodePid(manager), pid) << "the manager does not answer or was restarted";
  if (hwm_end > 0) hwm = hwm_end;

  auto A = [&](const char* key) { return value(d, "sweep_assembler", key); };
  const double scans_in = A("scans_in"), missed = A("scans_missed");
  const double counted =
      missed + A("tf_missing") + A("tf_too_old") + (A("scans_received") - A("scans_accepted"));
  const double seen = scans_in + missed;
  const double dropped_share = seen > 0 ? counted / seen : -1;
  const double unaccounted = double(published) - seen;
  const double imu = value(d, "vibration_labeller", "imu_samples"),
               imu_missed = value(d, "vibration_labeller", "imu_missed");
  std::printf(
      "load_duration_s: %.1f\nload_realtime_factor: %.2f\nload_scans_published: %lu\n"
      "load_scans_in: %.0f\nload_scans_missed: %.0f\nload_scans_tf_dropped: %.0f\n"
      "load_scans_unaccounted: %.0f\nload_scans_dropped_share: %.4f\n"
      "load_max_scans_waiting_for_tf: %.0f\nload_imu_samples: %.0f\nload_imu_dropped_share: %.4f\n"
      "load_sweeps: %.0f\nload_sweeps_classified: %.0f\nload_sweeps_mapped: %.0f\n"
      "load_sweeps_labelled: %.0f\nload_sweeps_missed_classifier: %.0f\n"
      "load_sweeps_missed_labeller: %.0f\nload_sweeps_missed_map: %.0f\n"
      "load_rss_early_mb: %.1f\nload_rss_late_mb: %.1f\nload_peak_rss_mb: %.1f\n",
      wall, sim.simulator().time() / wall, static_cast<unsigned long>(published), scans_in, missed,
      A("tf_missing") + A("tf_too_old"), unaccounted, dropped_share, max_waiting, imu,
      imu + imu_missed > 0 ? imu_missed / (imu + imu_missed) : -1.0, A("sweeps_emitted"),
      value(d, "remission_classifier", "sweeps_published"),
      value(d, "vegetation_map", "sweeps_inserted"), value(d, "vibration_labeller", "sweeps"),
      value(d, "remission_classifier", "sweeps_missed"),
      value(d, "vibration_labeller", "sweeps_missed"), value(d, "vegetation_map", "sweeps_missed"),
      rss_early, rss_late, hwm);
  std::fflush(stdout);

  for (const char* stage : kStages) {
    ASSERT_TRUE(d.count(stage)) << "no diagnostics from " << stage;
    EXPECT_LT(d.at(stage).level, 2) << stage << ": " << d.at(stage).message;
    EXPECT_LT((ros::WallTime::now() - d.at(stage).at).toSec(), 3.0)
        << stage << " stopped publishing diagnostics";
  }
  // The pace: the simulator kept up (most of) the rate, so this was the load it claims.
  EXPECT_GE(sim.simulator().time() / wall, 0.5 * rate);
  // Every scan published is counted by the assembler: taken in, or missed (seq gaps). Only the
  // last few can go unseen (no later scan shows the gap).
  EXPECT_GE(unaccounted, 0.0);
  EXPECT_LE(unaccounted, 10.0 + 0.002 * double(published)) << "scans dropped without a count";
  EXPECT_GE(dropped_share, 0.0);
  EXPECT_LT(dropped_share, 1.0);
  int queue_size = 100;
  ros::param::get("/sweep_assembler/tf_queue_size", queue_size);
  EXPECT_LE(max_waiting, double(queue_size)) << "the tf wait queue outgrew its bound";
  // The pipeline did work under load: sweeps about once per nod (2.5 s of sim time), and
  // every stage still progressed in the last quarter of the run.
  EXPECT_GE(A("sweeps_emitted"), 0.5 * sim.simulator().time() / 2.5);
  EXPECT_GT(value(d, "vegetation_map", "sweeps_inserted"), 0);
  EXPECT_GT(imu, 0);
  ASSERT_FALSE(at_three_quarters.empty());
  for (const auto& sk : {std::make_pair("sweep_assembler", "sweeps_emitted"),
                         std::make_pair("remission_classifier", "sweeps_published"),
                         std::make_pair("vegetation_map", "sweeps_inserted"),
                         std::make_pair("vibration_labeller", "sweeps")})
    EXPECT_GT(value(d, sk.first, sk.second), value(at_three_quarters, sk.first, sk.second))
        << sk.first << " stopped working (" << sk.second << ")";
  // Memory: flat after the first laps (the map's area is bounded), well below 1 GB.
  ASSERT_GT(rss_early, 0.0);
  EXPECT_LE(rss_late, 1.5 * rss_early + 64.0)
      << "VmRSS grew from " << rss_early << " MB to " << rss_late << " MB";
  EXPECT_LE(hwm, 1024.0);
  if (std::getenv("VEGNAV_KEEP_TEST_DIR") == nullptr) (void)std::system(("rm -rf " + dir).c_str());
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "node_load");
  return RUN_ALL_TESTS();
}
