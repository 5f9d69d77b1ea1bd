// Test node of pipeline_bag.test: the whole front end on a simulated bag.
// Fixture (in a temp dir, with the package's own tools next to this executable): simulate a
// nodding Pioneer on the training scenario (seed 11, 30 s) to train and on the test scenario
// (paper Fig. 5b, a tiled footpath through lawns: seed 12, 30 s) to test (a 30 s training-scenario
// bag shows the map barely a lawn cell: the street's lawn lies at the classifier's 5 m range),
// a truth-labelled training set from seed 11 (process_bag --truth-training-set), a small
// remission model (train_remission, one grid point). Then the RemissionClassifier nodelet is
// loaded into the pipeline's manager, the seed-12 bag is played here (/clock, /tf,
// /tf_static, /scan; /truth/material is kept by this node only) and the sweeps and the
// classified clouds are checked against the bag and its truth.
// With ~fixture_dir (pipeline_standalone.test: pipeline.launch standalone:=true) the fixture is
// built there instead, the model at <fixture_dir>/model and then <fixture_dir>/ready, which the
// stages' launch_prefix waits for (no manager to load into); the map must publish too. Both
// modes check dynamic_reconfigure on the running classifier (and map): a good value is applied,
// an out-of-bounds or invalid one refused with the old value kept.
// End to end (issue #14; both .test files also start the VegetationMap and the GlobalPlanner):
// the map's last vegetation grid scored against the simulator's truth raster (precision and
// recall, vegetation positive), compared to the map process_bag builds offline from the same bag
// and model (both modes are held to that one reference, so they give the same map), the rate of
// every output topic during the playback, and a planner goal on a known street cell near the
// robot's start whose path must reach it without touching truth grass.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <dynamic_reconfigure/Reconfigure.h>
#include <geometry_msgs/PoseStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Path.h>
#include <nodelet/NodeletLoad.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/String.h>
#include <tf2/buffer_core.h>
#include <tf2/exceptions.h>
#include <tf2_msgs/TFMessage.h>

#include <algorithm>
#include <boost/make_shared.hpp>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <map>
#include <mutex>

#include "bag_test_support.hpp"
#include "vegetation_nav/core/map/grid_files.hpp"
#include "vegetation_nav/core/sim/material.hpp"
#include "vegetation_nav/core/sim/sim_events.hpp"
#include "vegetation_nav/core/sim/world.hpp"
#include "vegetation_nav/core/sweep/sweep.hpp"
#include "vegetation_nav/ros/sweep_conversions.hpp"

using namespace vegetation_nav;
using namespace vegetation_nav::bag_test;
using namespace vegetation_nav::rostest_fixture;

namespace {

std::mutex g_mutex;
std::vector<sensor_msgs::PointCloud2::ConstPtr> g_sweeps, g_classified;
std::string g_bin, g_tmp;
bool g_standalone = false;  // ~fixture_dir given: pipeline.launch standalone:=true
size_t g_vegetation_grids = 0;

// --- end-to-end checks (issue #14), filled during the playback of the first test ---
// Wall arrival times [s] of every message, by topic (diagnostics: by stage, one per status).
std::map<std::string, std::vector<double>> g_arrivals;
nav_msgs::OccupancyGrid::ConstPtr g_last_vegetation, g_last_cost;
std::vector<ros::Subscriber> g_e2e_subs;  // kept past the first test: the map may still publish
double g_play_wall0 = 0, g_play_wall1 = 0;  // wall seconds of the first and last played message
ros::Time g_bag_begin, g_bag_end;
int g_reversals = -1;
// The bag's tf (robot start and end pose in the map frame, for the planner's goal).
tf2::BufferCore g_bag_tf(ros::Duration(120.0));
// The planner's answers.
std::vector<nav_msgs::Path::ConstPtr> g_paths;
std::vector<std::string> g_planner_status;

/// The bag played through the pipeline (simulate writes DIR/<scenario>.bag).
std::string testBag() { return g_tmp + "/test/test.bag"; }

double wallNow() { return ros::WallTime::now().toSec(); }
void arrived(const std::string& topic) { g_arrivals[topic].push_back(wallNow()); }  // g_mutex held

void onCost(const nav_msgs::OccupancyGrid::ConstPtr& m) {
  std::lock_guard<std::mutex> l(g_mutex);
  g_last_cost = m;
  arrived("cost");
}
void onPath(const nav_msgs::Path::ConstPtr& m) {
  std::lock_guard<std::mutex> l(g_mutex);
  g_paths.push_back(m);
  arrived("path");
}
void onPlannerStatus(const std_msgs::String::ConstPtr& m) {
  std::lock_guard<std::mutex> l(g_mutex);
  g_planner_status.push_back(m->data);
}
void addBagTf(const tf2_msgs::TFMessage& m, bool is_static) {
  for (const auto& t : m.transforms) g_bag_tf.setTransform(t, "bag", is_static);
}

int run(const std::string& cmd) { return rostest_fixture::run(cmd, g_tmp); }

// The newest diagnostics key/values of each status whose name mentions the assembler.
std::map<std::string, std::string> g_assembler_diag;
void onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
  std::lock_guard<std::mutex> l(g_mutex);
  for (const auto& st : m->status)
    if (st.name.find("sweep_assembler") != std::string::npos)
      for (const auto& kv : st.values) g_assembler_diag[kv.key] = kv.value;
  arrived("diagnostics");
  for (const char* stage : {"sweep_assembler", "remission_classifier", "vegetation_map", "global_planner"})
    for (const auto& st : m->status)
      if (st.name.find(stage) != std::string::npos) arrived(std::string("diagnostics_") + stage);
}

void onSweep(const sensor_msgs::PointCloud2::ConstPtr& m) {
  std::lock_guard<std::mutex> l(g_mutex);
  g_sweeps.push_back(m);
  arrived("sweep");
}
void onVegetation(const nav_msgs::OccupancyGrid::ConstPtr& m) {
  std::lock_guard<std::mutex> l(g_mutex);
  ++g_vegetation_grids;
  g_last_vegetation = m;
  arrived("vegetation");
}
void onClassified(const sensor_msgs::PointCloud2::ConstPtr& m) {
  std::lock_guard<std::mutex> l(g_mutex);
  g_classified.push_back(m);
  arrived("classified");
}

struct TruthScan {
  std::vector<uint8_t> material;
  std::vector<float> range;
};

class PipelineBag : public ::testing::Test {
 protected:
  static void SetUpTestCase() {
    g_bin = toolDir();
    ASSERT_FALSE(g_bin.empty());
    if (ros::param::get("~fixture_dir", g_tmp)) {
      g_standalone = true;
      ASSERT_EQ(std::system(("mkdir -p " + g_tmp).c_str()), 0);
      return;
    }
    g_tmp = makeTempDir("vegnav_pipeline_");
    ASSERT_FALSE(g_tmp.empty());
  }
  static void TearDownTestCase() {
    g_e2e_subs.clear();
    removeTempDir(g_tmp);
  }
};

TEST_F(PipelineBag, SweepsAndClassificationFromSimulatedBag) {
  // --- fixture: bags and a model ---
  ASSERT_TRUE(trainRemissionModel(g_bin, g_tmp, "train", "training", 11, 30, "", "model"));
  ASSERT_EQ(run(g_bin + "/simulate --scenario test --seed 12 --duration 30 --quiet --output " +
                g_tmp + "/test"),
            0);

  ros::NodeHandle nh;
  if (g_standalone) {
    // The stages wait for this file (launch_prefix) and load the model at start.
    FILE* ready = std::fopen((g_tmp + "/ready").c_str(), "w");
    ASSERT_NE(ready, nullptr);
    std::fclose(ready);
  }
  g_e2e_subs.push_back(nh.subscribe("/vegetation", 5, onVegetation));
  g_e2e_subs.push_back(nh.subscribe("/cost", 5, onCost));
  // --- load the classifier into the pipeline's manager (the model exists only now) ---
  if (!g_standalone) {
    nh.setParam("/remission_classifier/model", g_tmp + "/model");
    nh.setParam("/remission_classifier/lazy", true);
    ASSERT_TRUE(loadNodelet("/vegetation_nav_manager", "/remission_classifier",
                            "vegetation_nav/RemissionClassifier"));
  }

  ros::Subscriber s1 = nh.subscribe("/sweep", 50, onSweep);
  ros::Subscriber s2 = nh.subscribe("/classified", 50, onClassified);
  ros::Subscriber s3 = nh.subscribe("/diagnostics", 50, onDiagnostics);
  ros::Publisher clock = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
  ros::Publisher tf = nh.advertise<tf2_msgs::TFMessage>("/tf", 1000);
  ros::Publisher tf_static = nh.advertise<tf2_msgs::TFMessage>("/tf_static", 10, true);
  ros::Publisher scan = nh.advertise<sensor_msgs::LaserScan>("/scan", 1000);

  // The stages subscribe lazily: wait until the chain is connected.
  waitFor([&] { return scan.getNumSubscribers() > 0 && tf.getNumSubscribers() > 0; }, 20.0);
  ASSERT_GT(scan.getNumSubscribers(), 0u) << "the SweepAssembler never subscribed to /scan";
  // Standalone, the classifier process starts with the fixture: wait until it listens (the
  // map subscribes to classified, so the lazy classifier subscribes to sweep).
  if (g_standalone) {
    ASSERT_TRUE(waitFor([] { return subscribes("/sweep", "/remission_classifier"); }, 40.0))
        << "the classifier never subscribed to /sweep";
  }
  ros::WallDuration(1.0).sleep();

  // --- play the test bag (rate 3), keeping the truth and the tilt here ---
  std::map<uint64_t, TruthScan> truth;
  std::vector<uint64_t> scan_stamps;
  std::vector<double> tilts;
  g_play_wall0 = wallNow();
  playBag(testBag(), 3.0, clock, [&](const rosbag::MessageInstance& mi) {
    const std::string& t = mi.getTopic();
    if (t == "/tf") {
      if (auto m = mi.instantiate<tf2_msgs::TFMessage>()) {
        addBagTf(*m, false);
        tf.publish(m);
      }
    } else if (t == "/tf_static") {
      if (auto m = mi.instantiate<tf2_msgs::TFMessage>()) {
        addBagTf(*m, true);
        tf_static.publish(m);
      }
    } else if (t == "/scan") {
      if (auto m = mi.instantiate<sensor_msgs::LaserScan>()) {
        scan.publish(m);
        scan_stamps.push_back(m->header.stamp.toNSec());
      }
    } else if (t == "/truth/material") {
      if (auto m = mi.instantiate<sensor_msgs::LaserScan>()) {
        TruthScan& ts = truth[m->header.stamp.toNSec()];
        for (float v : m->intensities) {  // a mixed lawn-edge return is neither class
          bool mixed = false;
          const Material mat = sim::decodeTruthMaterial(v, &mixed);
          ts.material.push_back(uint8_t(mixed ? Material::None : mat));
        }
        ts.range = m->ranges;
      }
    } else if (t == "/joint_states") {
      if (auto m = mi.instantiate<sensor_msgs::JointState>())
        for (size_t k = 0; k < m->name.size() && k < m->position.size(); ++k)
          if (m->name[k] == "tilt_joint") tilts.push_back(m->position[k]);
    }
  }, &g_bag_begin, &g_bag_end);
  g_play_wall1 = wallNow();
  ros::WallDuration(2.0).sleep();
  std::lock_guard<std::mutex> l(g_mutex);

  // Expected sweeps: one per tilt reversal of the recorded joint (hysteresis 0.01 rad).
  const int reversals = countTiltReversals(tilts);
  g_reversals = reversals;
  ASSERT_GE(reversals, 5) << "the bag does not nod";
  EXPECT_GE(int(g_sweeps.size()), reversals - 2);
  EXPECT_LE(int(g_sweeps.size()), reversals + 2);

  for (const auto& m : g_sweeps) {
    expectSweep(*m);
    if (HasFatalFailure()) return;
  }

  // Classified clouds: p_vegetation present; labels vs. truth within 5 m (rows are the
  // consecutive scans ending at the header stamp).
  ASSERT_GE(int(g_classified.size()), reversals - 2);
  std::map<uint64_t, size_t> index;
  for (size_t i = 0; i < scan_stamps.size(); ++i) index[scan_stamps[i]] = i;
  // Rows carry no stamps, so each row is matched to the truth scan (after the previous row's,
  // within the few scans the assembler may have skipped) whose ranges it reproduces best.
  // A sweep whose rows still disagree with the truth is left out of the label check rather
  // than judged against the wrong beams; most sweeps must line up.
  auto rowMatch = [](const Sweep& sw, uint32_t r, const TruthScan& ts, size_t* checked) {
    size_t n = 0, ok = 0;
    for (uint32_t b = 0; b < sw.beams && b < ts.material.size(); ++b) {
      const SweepPoint& pt = sw.at(r, b);
      if (!pt.valid() || !std::isfinite(ts.range[b])) continue;
      ++n;
      ok += std::fabs(ts.range[b] - pt.range) < 0.3f;
    }
    *checked = n;
    return n ? double(ok) / n : 0.0;
  };
  size_t judged = 0, agree = 0, aligned_sweeps = 0, skipped_scans = 0;
  size_t prev_end = 0;
  bool have_prev = false;
  for (const auto& m : g_classified) {
    Sweep sw;
    std::vector<float> p;
    std::string why;
    ASSERT_TRUE(fromMsg(*m, &sw, &why)) << why;
    ASSERT_TRUE(readFloatField(*m, "p_vegetation", &p, &why)) << why;
    ASSERT_EQ(p.size(), sw.points.size());
    auto it = index.find(m->header.stamp.toNSec());
    ASSERT_NE(it, index.end()) << "classified stamp is not a scan stamp";
    const size_t last = it->second;
    ASSERT_GE(last + 1, size_t(sw.scans));
    const size_t lo =
        have_prev ? prev_end + 1 : (last + 1 > sw.scans + 16 ? last + 1 - sw.scans - 16 : 0);
    ASSERT_GE(last + 1, lo + sw.scans) << "sweep has more rows than scans were played";
    if (have_prev) skipped_scans += last + 1 - lo - sw.scans;
    prev_end = last;
    have_prev = true;
    size_t next = lo, rows_ok = 0, sweep_judged = 0, sweep_agree = 0;
    for (uint32_t r = 0; r < sw.scans; ++r) {
      const size_t hi = std::min(last - (sw.scans - 1 - r), next + 16);
      size_t best = next, checked = 0;
      double best_score = -1.0;
      for (size_t j = next; j <= hi; ++j) {
        size_t n;
        const double sc = rowMatch(sw, r, truth[scan_stamps[j]], &n);
        if (sc > best_score) best_score = sc, best = j, checked = n;
      }
      next = best + 1;
      if (checked == 0) continue;
      rows_ok += best_score >= 0.9;
      const TruthScan& ts = truth[scan_stamps[best]];
      for (uint32_t b = 0; b < sw.beams && b < ts.material.size(); ++b) {
        const SweepPoint& pt = sw.at(r, b);
        const float pv = p[size_t(r) * sw.beams + b];
        EXPECT_TRUE(pv >= 0.0f && pv <= 1.0f);
        if (!pt.valid() || !(pt.range <= 5.0f)) continue;
        const Material mat = Material(ts.material[b]);
        if (!isVegetation(mat) && !isStreet(mat)) continue;
        if (pv == 0.5f) continue;  // no evidence (outside the trained box)
        ++sweep_judged;
        sweep_agree += (pv >= 0.5f) == isVegetation(mat);
      }
    }
    if (rows_ok < 0.9 * sw.scans) continue;
    ++aligned_sweeps;
    judged += sweep_judged;
    agree += sweep_agree;
  }
  EXPECT_GE(2 * aligned_sweeps, g_classified.size()) << "most sweeps must line up with the truth";
  ASSERT_GT(judged, 1000u);
  const double agreement = double(agree) / judged;
  std::printf(
      "pipeline_sweeps: %zu\npipeline_reversals: %d\npipeline_aligned_sweeps: %zu\n"
      "pipeline_skipped_scans: %zu\npipeline_judged_points: %zu\n"
      "pipeline_label_agreement: %.4f\n",
      g_sweeps.size(), reversals, aligned_sweeps, skipped_scans, judged, agreement);
  EXPECT_GT(agreement, 0.95);
  // Every scan that reached the SweepAssembler went into a sweep, in order (a few may still
  // wait for tf at the end of the bag): its tf wait queue must lose none (tf2_ros's
  // MessageFilter lost 0.5-2.4 % here) and the rows must follow the played scans.
  ASSERT_TRUE(g_assembler_diag.count("scans_in")) << "no SweepAssembler diagnostics received";
  const long scans_in = std::stol(g_assembler_diag["scans_in"]);
  const long scans_received = std::stol(g_assembler_diag["scans_received"]);
  std::printf("pipeline_scans_played: %zu\npipeline_scans_in: %ld\npipeline_scans_assembled: %ld\n",
              scan_stamps.size(), scans_in, scans_received);
  EXPECT_EQ(g_assembler_diag["tf_missing"], "0");
  EXPECT_EQ(g_assembler_diag["tf_too_old"], "0");
  EXPECT_GE(scans_received, scans_in - 3);
  EXPECT_GT(scans_in, long(scan_stamps.size() * 9 / 10));
  EXPECT_LE(skipped_scans, size_t(scans_in - scans_received) + size_t(long(scan_stamps.size()) - scans_in));
  if (g_standalone) {
    EXPECT_GT(g_vegetation_grids, 0u) << "the VegetationMap published no grid";
  }
}

// ---------------------------------------------------------------------------------------------
// End-to-end checks (issue #14) on what the first test played. They need its playback: with it
// failed early they fail too rather than pass on nothing.

/// Waits (spinning elsewhere) until `done()` holds under g_mutex, up to `timeout` wall seconds.
bool waitUntil(const std::function<bool()>& done, double timeout) {
  const double end = wallNow() + timeout;
  while (ros::ok() && wallNow() < end) {
    {
      std::lock_guard<std::mutex> l(g_mutex);
      if (done()) return true;
    }
    ros::WallDuration(0.05).sleep();
  }
  return false;
}

/// The map's final grids: the last ones published once no sweep is left to insert (a grid
/// follows the last sweep within a publish period, so the grids must have settled for ~2).
void waitForFinalGrids() {
  double publish_period = 1.0;
  ros::param::get("/vegetation_map/publish_period_s", publish_period);
  double last = -1;
  for (int i = 0; i < 100; ++i) {
    {
      std::lock_guard<std::mutex> l(g_mutex);
      const auto& v = g_arrivals["vegetation"];
      const auto& c = g_arrivals["classified"];
      last = v.empty() ? -1 : v.back();
      if (!v.empty() && !c.empty() && v.back() > c.back() && wallNow() - last > 2 * publish_period) return;
    }
    ros::WallDuration(0.1).sleep();
  }
}

bool loadTruth(sim::World* world) {
  std::string err;
  const bool ok = world->readTruth(g_tmp + "/test/test_truth.grid", &err);
  EXPECT_TRUE(ok) << "truth raster: " << err;
  return ok;
}

/// Cell (ix, iy) of an OccupancyGrid (axis-aligned, as the map publishes it): its centre.
void cellCentre(const nav_msgs::OccupancyGrid& g, int ix, int iy, double* x, double* y) {
  *x = g.info.origin.position.x + (ix + 0.5) * g.info.resolution;
  *y = g.info.origin.position.y + (iy + 0.5) * g.info.resolution;
}

/// Whether (x, y) is on truth vegetation farther than `tolerance` from anything else.
bool onGrass(const sim::World& w, double x, double y, double tolerance) {
  if (!isVegetation(w.materialAt(x, y))) return false;
  for (int k = 0; k < 16; ++k) {
    const double a = k * M_PI / 8;
    for (double r : {0.5 * tolerance, tolerance})
      if (!isVegetation(w.materialAt(x + r * std::cos(a), y + r * std::sin(a)))) return false;
  }
  return true;
}

TEST_F(PipelineBag, MapPrecisionAndRecallAgainstTruth) {
  ASSERT_GE(g_reversals, 0) << "the bag was not played";
  waitForFinalGrids();
  nav_msgs::OccupancyGrid::ConstPtr grid;
  {
    std::lock_guard<std::mutex> l(g_mutex);
    grid = g_last_vegetation;
  }
  ASSERT_TRUE(grid) << "the VegetationMap published no vegetation grid";
  sim::World world;
  ASSERT_TRUE(loadTruth(&world));
  // Cells with P(v) known (50 = the prior, no evidence), their truth the raster's material at
  // the cell centre; vegetation is the positive class, other materials are not judged. Nor is a
  // centre on a grass-grown tile joint (a line a raster cell wide in a tiled, i.e. street, map
  // cell): reported, and the scores with those cells as vegetation too.
  size_t tp = 0, fp = 0, fn = 0, tn = 0, other = 0, no_evidence = 0, joint = 0, joint_pred = 0;
  const int w = int(grid->info.width), h = int(grid->info.height);
  for (int iy = 0; iy < h; ++iy)
    for (int ix = 0; ix < w; ++ix) {
      const int8_t v = grid->data[size_t(iy) * w + ix];
      if (v < 0) continue;
      if (v == 50) {
        ++no_evidence;
        continue;
      }
      double x, y;
      cellCentre(*grid, ix, iy, &x, &y);
      const Material m = world.materialAt(x, y);
      const bool truth = isVegetation(m), pred = v > 50;
      if (m == Material::TileJointGrass) {
        ++joint;
        joint_pred += pred;
        continue;
      }
      if (!truth && !isStreet(m)) {
        ++other;
        continue;
      }
      if (truth) (pred ? tp : fn) += 1;
      else (pred ? fp : tn) += 1;
    }
  const double precision = tp + fp ? double(tp) / (tp + fp) : 0.0;
  const double recall = tp + fn ? double(tp) / (tp + fn) : 0.0;
  const size_t jtp = tp + joint_pred, jfn = fn + joint - joint_pred;
  std::printf("e2e_map_cells: %zu\ne2e_map_vegetation_cells: %zu\ne2e_map_street_cells: %zu\n"
              "e2e_map_cells_no_evidence: %zu\ne2e_map_cells_other_material: %zu\n"
              "e2e_map_cells_tile_joint: %zu\ne2e_map_cells_tile_joint_as_vegetation: %zu\n"
              "e2e_map_precision_joints_as_vegetation: %.4f\ne2e_map_recall_joints_as_vegetation: %.4f\n"
              "e2e_map_precision: %.4f\ne2e_map_recall: %.4f\n",
              tp + fp + fn + tn, tp + fn, fp + tn, no_evidence, other, joint, joint_pred,
              jtp + fp ? double(jtp) / (jtp + fp) : 0.0, jtp + jfn ? double(jtp) / (jtp + jfn) : 0.0,
              precision, recall);
  EXPECT_GT(tp + fn, 200u) << "the bag must show the map some lawn";
  EXPECT_GT(fp + tn, 1000u) << "the bag must show the map the street";
  EXPECT_GE(precision, 0.9);
  EXPECT_GE(recall, 0.9);
}

TEST_F(PipelineBag, MapMatchesTheOfflineMapOfTheSameBag) {
  ASSERT_GE(g_reversals, 0) << "the bag was not played";
  // The same bag and model through the same core classes, without ROS (process_bag). Both
  // modes are compared to it, so manager and standalone mode give the same map.
  ASSERT_EQ(run(g_bin + "/process_bag --quiet --bag " + testBag() + " --model " + g_tmp +
                "/model --mode nodding --out-dir " + g_tmp + "/offline"),
            0);
  Grid2D<int8_t> offline;
  std::string err;
  ASSERT_TRUE(readMapServerGrid(g_tmp + "/offline/vegetation.yaml", &offline, &err)) << err;
  waitForFinalGrids();
  nav_msgs::OccupancyGrid::ConstPtr grid;
  {
    std::lock_guard<std::mutex> l(g_mutex);
    grid = g_last_vegetation;
  }
  ASSERT_TRUE(grid) << "the VegetationMap published no vegetation grid";
  // Class of a known cell: street (< 50), no evidence (50), vegetation (> 50).
  auto cls = [](int8_t v) { return v < 50 ? 0 : v == 50 ? 1 : 2; };
  size_t online_known = 0, offline_known = 0, both = 0, agree = 0;
  for (int8_t v : offline.data()) offline_known += v >= 0;
  const int w = int(grid->info.width), h = int(grid->info.height);
  for (int iy = 0; iy < h; ++iy)
    for (int ix = 0; ix < w; ++ix) {
      const int8_t v = grid->data[size_t(iy) * w + ix];
      if (v < 0) continue;
      ++online_known;
      double x, y;
      cellCentre(*grid, ix, iy, &x, &y);
      int ox, oy;
      if (!offline.cellOf(x, y, &ox, &oy) || offline.at(ox, oy) < 0) continue;
      ++both;
      agree += cls(v) == cls(offline.at(ox, oy));
    }
  const double agreement = both ? double(agree) / both : 0.0;
  const double count_ratio = offline_known ? double(online_known) / offline_known : 0.0;
  std::printf("e2e_map_known_cells: %zu\ne2e_map_known_cells_offline: %zu\ne2e_map_cells_both_know: %zu\n"
              "e2e_map_known_cells_ratio: %.4f\ne2e_map_agreement_offline: %.4f\n",
              online_known, offline_known, both, count_ratio, agreement);
  // process_bag's own score of its map (the truth raster lies beside the bag), for comparison.
  if (FILE* f = std::fopen((g_tmp + "/log.txt").c_str(), "r")) {
    char line[512];
    while (std::fgets(line, sizeof line, f))
      if (!std::strncmp(line, "map_precision: ", 15) || !std::strncmp(line, "map_recall: ", 12))
        std::printf("e2e_offline_%s", line);
    std::fclose(f);
  }
  ASSERT_GT(offline_known, 1000u);
  EXPECT_GE(agreement, 0.97);
  EXPECT_GE(count_ratio, 0.9);
  EXPECT_LE(count_ratio, 1.1);
}

TEST_F(PipelineBag, EveryTopicIsPublishedAtASaneRate) {
  ASSERT_GE(g_reversals, 0) << "the bag was not played";
  waitForFinalGrids();
  std::lock_guard<std::mutex> l(g_mutex);
  const double sim_s = (g_bag_end - g_bag_begin).toSec();
  const double wall0 = g_play_wall0, wall1 = g_play_wall1 + 2.0;  // the stages' last sweep
  ASSERT_GT(sim_s, 10.0);
  // Messages during the playback, per second of bag (= robot) time.
  auto during = [&](const std::string& topic) {
    size_t n = 0;
    for (double t : g_arrivals[topic]) n += t >= wall0 && t <= wall1;
    return n;
  };
  auto rate = [&](const std::string& topic) {
    const double hz = during(topic) / sim_s;
    std::printf("e2e_rate_%s_hz: %.3f\n", topic.c_str(), hz);
    return hz;
  };
  const size_t sweeps = during("sweep"), classified = during("classified");
  rate("sweep");
  EXPECT_GE(int(sweeps), g_reversals - 2) << "one sweep per nodding reversal";
  EXPECT_LE(int(sweeps), g_reversals + 2);
  rate("classified");
  EXPECT_GE(classified + 2, sweeps) << "a classified cloud per sweep";
  EXPECT_LE(classified, sweeps + 2);
  // The grids: published when the map changed, at most every publish period (wall time).
  double publish_period = 1.0;
  ros::param::get("/vegetation_map/publish_period_s", publish_period);
  const size_t vegetation = during("vegetation"), cost = during("cost");
  rate("vegetation");
  rate("cost");
  EXPECT_GE(vegetation, 1u);
  EXPECT_LE(vegetation, classified + 2) << "a grid without a map change";
  EXPECT_LE(double(vegetation), (wall1 - wall0) / publish_period + 2);
  EXPECT_LE(cost + 1, vegetation + 2) << "vegetation and cost are published together";
  EXPECT_LE(vegetation + 1, cost + 2);
  // Once the map exists, every sweep it got is in a grid within ~2 publish periods.
  const auto& grids = g_arrivals["vegetation"];
  double worst = 0;
  if (!grids.empty())
    for (double t : g_arrivals["classified"]) {
      if (t < grids.front()) continue;
      const auto next = std::lower_bound(grids.begin(), grids.end(), t);
      worst = std::max(worst, (next == grids.end() ? wallNow() : *next) - t);
    }
  std::printf("e2e_grid_latency_max_s: %.3f\n", worst);
  EXPECT_LE(worst, 2 * publish_period + 0.5);
  // Diagnostics: every stage's status about once per second of robot time (updater period 1 s).
  const double all = rate("diagnostics");
  EXPECT_LE(all, 20.0);
  for (const char* stage : {"sweep_assembler", "remission_classifier", "vegetation_map", "global_planner"}) {
    const double hz = rate(std::string("diagnostics_") + stage);
    EXPECT_GE(hz, 0.3) << stage;
    EXPECT_LE(hz, 3.0) << stage;
  }
}

TEST_F(PipelineBag, PlannerPathReachesAStreetGoalAndAvoidsGrass) {
  ASSERT_GE(g_reversals, 0) << "the bag was not played";
  waitForFinalGrids();
  nav_msgs::OccupancyGrid::ConstPtr vegetation, cost;
  {
    std::lock_guard<std::mutex> l(g_mutex);
    vegetation = g_last_vegetation, cost = g_last_cost;
  }
  ASSERT_TRUE(vegetation && cost) << "no vegetation / cost grid";
  ASSERT_EQ(vegetation->info.width, cost->info.width);
  ASSERT_EQ(vegetation->info.height, cost->info.height);
  sim::World world;
  ASSERT_TRUE(loadTruth(&world));
  const std::string frame = cost->header.frame_id;
  geometry_msgs::TransformStamped start_tf, end_tf;
  try {
    start_tf = g_bag_tf.lookupTransform(frame, "base_link", g_bag_begin + ros::Duration(1.0));
    end_tf = g_bag_tf.lookupTransform(frame, "base_link", ros::Time(0));
  } catch (const tf2::TransformException& e) {
    FAIL() << "robot pose from the bag's tf: " << e.what();
  }
  const double sx = start_tf.transform.translation.x, sy = start_tf.transform.translation.y;
  const double ex = end_tf.transform.translation.x, ey = end_tf.transform.translation.y;
  // The goal: the known street cell nearest the robot's start, clear of everything but street
  // by more than the planner's robot radius, and some way from where the robot stands now.
  double robot_radius = 0.4;
  ros::param::get("/global_planner/robot_radius_m", robot_radius);
  auto clearStreet = [&](double x, double y) {  // grass-grown tile joints are street here
    if (!isStreet(world.materialAt(x, y))) return false;
    for (double r : {0.5 * (robot_radius + 0.2), robot_radius + 0.2})
      for (int k = 0; k < 16; ++k) {
        const double px = x + r * std::cos(k * M_PI / 8), py = y + r * std::sin(k * M_PI / 8);
        const Material m = world.materialAt(px, py);
        if ((!isStreet(m) && m != Material::TileJointGrass) || onGrass(world, px, py, 0.15)) return false;
      }
    return true;
  };
  double gx = 0, gy = 0, best = 1e9;
  const int w = int(cost->info.width), h = int(cost->info.height);
  for (int iy = 0; iy < h; ++iy)
    for (int ix = 0; ix < w; ++ix) {
      const size_t i = size_t(iy) * w + ix;
      if (cost->data[i] < 0 || cost->data[i] > 20 || vegetation->data[i] < 0 || vegetation->data[i] >= 50) continue;
      double x, y;
      cellCentre(*cost, ix, iy, &x, &y);
      const double d = std::hypot(x - sx, y - sy);
      if (d >= best || std::hypot(x - ex, y - ey) < 2.0 || !clearStreet(x, y)) continue;
      best = d, gx = x, gy = y;
    }
  ASSERT_LT(best, 1e9) << "no known street cell for a goal";
  std::printf("e2e_robot_start: %.2f %.2f\ne2e_robot_end: %.2f %.2f\ne2e_goal: %.2f %.2f\n", sx, sy, ex, ey, gx, gy);

  ros::NodeHandle nh;
  ros::Subscriber path_sub = nh.subscribe("/path", 5, onPath);
  ros::Subscriber status_sub = nh.subscribe("/planner_status", 20, onPlannerStatus);
  ros::Publisher goal_pub = nh.advertise<geometry_msgs::PoseStamped>("/move_base_simple/goal", 1, true);
  const double give_up = wallNow() + 20.0;
  while (goal_pub.getNumSubscribers() == 0 && wallNow() < give_up) ros::WallDuration(0.05).sleep();
  ASSERT_GT(goal_pub.getNumSubscribers(), 0u) << "the GlobalPlanner never subscribed to its goal topic";
  auto goal = boost::make_shared<geometry_msgs::PoseStamped>();
  goal->header.frame_id = frame;
  goal->header.stamp = ros::Time(0);  // the latest tf
  goal->pose.position.x = gx;
  goal->pose.position.y = gy;
  goal->pose.orientation.w = 1.0;
  const double sent = wallNow();
  goal_pub.publish(geometry_msgs::PoseStampedConstPtr(goal));
  // The planner's answer: a non-empty path ending at the goal (a latched older one may come first).
  nav_msgs::Path::ConstPtr path;
  const bool got = waitUntil([&] {
    for (size_t k = 0; k < g_paths.size(); ++k) {
      const auto& p = g_paths[k];
      if (p->poses.empty() || g_arrivals["path"][k] < sent) continue;
      const auto& last = p->poses.back().pose.position;
      if (std::hypot(last.x - gx, last.y - gy) < 0.3) path = p;
    }
    return path != nullptr;
  }, 20.0);
  {
    std::lock_guard<std::mutex> l(g_mutex);
    std::string statuses;
    for (const auto& s : g_planner_status) statuses += " " + s;
    ASSERT_TRUE(got) << "no path to the goal; planner statuses:" << statuses;
  }
  EXPECT_EQ(path->header.frame_id, frame);
  const auto& first = path->poses.front().pose.position;
  EXPECT_LT(std::hypot(first.x - ex, first.y - ey), 1.0) << "the path starts where the robot is";
  // No point of the path (every 5 cm along its segments) on truth grass, 0.15 m of border
  // tolerance (a cell-sized path may graze the lawn's edge).
  size_t points = 0, on_grass = 0;
  double length = 0;
  for (size_t k = 0; k < path->poses.size(); ++k) {
    const auto& b = path->poses[k].pose.position;
    const auto& a = path->poses[k ? k - 1 : 0].pose.position;
    const double seg = std::hypot(b.x - a.x, b.y - a.y);
    length += seg;
    const int steps = std::max(1, int(std::ceil(seg / 0.05)));
    for (int j = k ? 1 : 0; j <= steps; ++j) {
      const double f = double(j) / steps;
      ++points;
      on_grass += onGrass(world, a.x + f * (b.x - a.x), a.y + f * (b.y - a.y), 0.15);
    }
  }
  std::printf("e2e_path_poses: %zu\ne2e_path_length_m: %.2f\ne2e_path_points_checked: %zu\n"
              "e2e_path_points_on_grass: %zu\n",
              path->poses.size(), length, points, on_grass);
  EXPECT_EQ(on_grass, 0u) << "the path crosses the lawn";
  EXPECT_GE(length, 1.5);
}

// One dynamic_reconfigure request of a double; the value the node reports back.
double reconfigure(const std::string& node, const std::string& name, double value) {
  dynamic_reconfigure::Reconfigure srv;
  dynamic_reconfigure::DoubleParameter p;
  p.name = name;
  p.value = value;
  srv.request.config.doubles.push_back(p);
  EXPECT_TRUE(ros::service::waitForService(node + "/set_parameters", ros::Duration(10.0)));
  EXPECT_TRUE(ros::service::call(node + "/set_parameters", srv)) << node;
  for (const auto& d : srv.response.config.doubles)
    if (d.name == name) return d.value;
  ADD_FAILURE() << node << " did not report " << name;
  return std::nan("");
}

TEST_F(PipelineBag, DynamicReconfigureAppliesGoodAndRefusesBadValues) {
  EXPECT_EQ(reconfigure("/remission_classifier", "max_range", 4.0), 4.0);
  double param = 0;
  EXPECT_TRUE(ros::param::get("/remission_classifier/max_range", param));
  EXPECT_EQ(param, 4.0);
  // Out of bounds [0.01, 999]: refused, not clamped to 999.
  EXPECT_EQ(reconfigure("/remission_classifier", "max_range", 5000.0), 4.0);
  EXPECT_TRUE(ros::param::get("/remission_classifier/max_range", param));
  EXPECT_EQ(param, 4.0);
  EXPECT_EQ(reconfigure("/remission_classifier", "max_range", 5.0), 5.0);
  // Both modes run the map (manager mode: vegetation_map.launch in pipeline_bag.test).
  // A lower clamp above the prior 0.5 is within its own bounds but an invalid map Config.
  EXPECT_EQ(reconfigure("/vegetation_map", "vegetation_clamp_min", 0.7), 0.001);
  EXPECT_EQ(reconfigure("/vegetation_map", "vegetation_clamp_min", 0.01), 0.01);
}

}  // namespace

int main(int argc, char** argv) { return runTestsSpinning(argc, argv, "node_pipeline_bag"); }
