// Test node of pipeline_bag.test: the whole front end on a simulated bag.
// Fixture (in a temp dir, with the package's own tools next to this executable): simulate a
// nodding Pioneer on the training scenario (seed 11 to train, seed 12 to test, 30 s each),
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
#include <diagnostic_msgs/DiagnosticArray.h>
#include <dynamic_reconfigure/Reconfigure.h>
#include <nav_msgs/OccupancyGrid.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_msgs/TFMessage.h>

#include <algorithm>
#include <map>
#include <mutex>

#include "bag_test_support.hpp"
#include "vegetation_nav/core/sim/material.hpp"

using namespace vegetation_nav;
using namespace vegetation_nav::bag_test;
using namespace vegetation_nav::rostest_fixture;

namespace {

std::mutex g_mutex;
std::vector<sensor_msgs::PointCloud2::ConstPtr> g_sweeps, g_classified;
std::string g_bin, g_tmp;
bool g_standalone = false;  // ~fixture_dir given: pipeline.launch standalone:=true
size_t g_vegetation_grids = 0;

// The newest diagnostics key/values of each status whose name mentions the assembler.
std::map<std::string, std::string> g_assembler_diag;
void onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
  std::lock_guard<std::mutex> l(g_mutex);
  for (const auto& st : m->status)
    if (st.name.find("sweep_assembler") != std::string::npos)
      for (const auto& kv : st.values) g_assembler_diag[kv.key] = kv.value;
}

void onSweep(const sensor_msgs::PointCloud2::ConstPtr& m) {
  std::lock_guard<std::mutex> l(g_mutex);
  g_sweeps.push_back(m);
}
void onVegetation(const nav_msgs::OccupancyGrid::ConstPtr&) {
  std::lock_guard<std::mutex> l(g_mutex);
  ++g_vegetation_grids;
}
void onClassified(const sensor_msgs::PointCloud2::ConstPtr& m) {
  std::lock_guard<std::mutex> l(g_mutex);
  g_classified.push_back(m);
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
  static void TearDownTestCase() { removeTempDir(g_tmp); }
};

TEST_F(PipelineBag, SweepsAndClassificationFromSimulatedBag) {
  // --- fixture: bags and a model ---
  ASSERT_EQ(run(g_bin + "/simulate --scenario training --seed 12 --duration 30 --quiet --output " +
                    g_tmp + "/test",
                g_tmp),
            0);
  ASSERT_TRUE(trainRemissionModel(g_bin, g_tmp, "train", "training", 11, 30, "", "model"));

  ros::NodeHandle nh;
  if (g_standalone) {
    // The stages wait for this file (launch_prefix) and load the model at start.
    FILE* ready = std::fopen((g_tmp + "/ready").c_str(), "w");
    ASSERT_NE(ready, nullptr);
    std::fclose(ready);
  }
  ros::Subscriber s4 = nh.subscribe("/vegetation", 5, onVegetation);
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
  playBag(g_tmp + "/test/training.bag", 3.0, clock, [&](const rosbag::MessageInstance& mi) {
    const std::string& t = mi.getTopic();
    if (t == "/tf") {
      if (auto m = mi.instantiate<tf2_msgs::TFMessage>()) tf.publish(m);
    } else if (t == "/tf_static") {
      if (auto m = mi.instantiate<tf2_msgs::TFMessage>()) tf_static.publish(m);
    } else if (t == "/scan") {
      if (auto m = mi.instantiate<sensor_msgs::LaserScan>()) {
        scan.publish(m);
        scan_stamps.push_back(m->header.stamp.toNSec());
      }
    } else if (t == "/truth/material") {
      if (auto m = mi.instantiate<sensor_msgs::LaserScan>()) {
        TruthScan& ts = truth[m->header.stamp.toNSec()];
        for (float v : m->intensities) ts.material.push_back(uint8_t(v));
        ts.range = m->ranges;
      }
    } else if (t == "/joint_states") {
      if (auto m = mi.instantiate<sensor_msgs::JointState>())
        for (size_t k = 0; k < m->name.size() && k < m->position.size(); ++k)
          if (m->name[k] == "tilt_joint") tilts.push_back(m->position[k]);
    }
  });
  ros::WallDuration(2.0).sleep();
  std::lock_guard<std::mutex> l(g_mutex);

  // Expected sweeps: one per tilt reversal of the recorded joint (hysteresis 0.01 rad).
  const int reversals = countTiltReversals(tilts);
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
  if (!g_standalone) return;  // no map in manager mode
  // A lower clamp above the prior 0.5 is within its own bounds but an invalid map Config.
  EXPECT_EQ(reconfigure("/vegetation_map", "vegetation_clamp_min", 0.7), 0.001);
  EXPECT_EQ(reconfigure("/vegetation_map", "vegetation_clamp_min", 0.01), 0.01);
}

}  // namespace

int main(int argc, char** argv) { return runTestsSpinning(argc, argv, "node_pipeline_bag"); }
