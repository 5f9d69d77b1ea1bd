// Test node of robot_bag.test: the bring-up of issue #14 on a bag of ONLY what a real robot's
// drivers publish (simulate --driver-topics-only: /scan with intensities, /joint_states of
// tilt_joint, /imu/data, /odom; no /tf, no /tf_static, no /truth). Every transform the pipeline
// needs must come from launch/robot.launch: robot_state_publisher (URDF + joint_states: the
// tilt), OdometryTf (odom -> base_link from /odom) and the static map -> odom. The fixture and
// the playback are node_pipeline_bag's (rostest_fixture.hpp, bag_test_support.hpp); the
// classifier and the map are loaded into the pipeline's manager once the model exists.
// Checked: the bag holds the driver topics only, sweeps (one per tilt reversal, the contract's
// fields), classified clouds with p_vegetation and evidence, the map's grids in `map` with the
// ground where it is.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Odometry.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/LaserScan.h>

#include <algorithm>
#include <map>
#include <mutex>
#include <set>

#include "bag_test_support.hpp"

using namespace vegetation_nav;
using namespace vegetation_nav::bag_test;
using namespace vegetation_nav::rostest_fixture;

namespace {

std::mutex g_mutex;
std::vector<sensor_msgs::PointCloud2::ConstPtr> g_sweeps, g_classified;
nav_msgs::OccupancyGrid::ConstPtr g_cost, g_vegetation, g_elevation;
std::map<std::string, std::map<std::string, std::string>> g_diag;  // status name -> key -> value

void onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
  std::lock_guard<std::mutex> l(g_mutex);
  for (const auto& st : m->status)
    for (const auto& kv : st.values) g_diag[st.name][kv.key] = kv.value;
}

// The newest value of `key` in the status whose name mentions `who`; empty if none came.
std::string diag(const std::string& who, const std::string& key) {
  for (const auto& st : g_diag)
    if (st.first.find(who) != std::string::npos && st.second.count(key)) return st.second.at(key);
  return "";
}

template <class M>
std::function<void(const typename M::ConstPtr&)> keepAll(std::vector<typename M::ConstPtr>* out) {
  return [out](const typename M::ConstPtr& m) {
    std::lock_guard<std::mutex> l(g_mutex);
    out->push_back(m);
  };
}
std::function<void(const nav_msgs::OccupancyGrid::ConstPtr&)> keepLast(nav_msgs::OccupancyGrid::ConstPtr* out) {
  return [out](const nav_msgs::OccupancyGrid::ConstPtr& m) {
    std::lock_guard<std::mutex> l(g_mutex);
    *out = m;
  };
}

size_t countCells(const nav_msgs::OccupancyGrid& g, int lo, int hi) {
  return size_t(std::count_if(g.data.begin(), g.data.end(), [&](int8_t v) { return v >= lo && v <= hi; }));
}

std::string g_bin, g_tmp;

class RobotBag : public ::testing::Test {
 protected:
  static void SetUpTestCase() {
    g_bin = toolDir();
    ASSERT_FALSE(g_bin.empty());
    g_tmp = makeTempDir("vegnav_robot_");
    ASSERT_FALSE(g_tmp.empty());
  }
  static void TearDownTestCase() { removeTempDir(g_tmp); }
};

TEST_F(RobotBag, DriverTopicsOnlyGiveSweepsClassificationAndMap) {
  // --- fixture: a driver-only bag and a model ---
  ASSERT_EQ(run(g_bin + "/simulate --scenario training --seed 12 --duration 30 --quiet " +
                    "--driver-topics-only --output " + g_tmp + "/robot",
                g_tmp),
            0);
  const std::string bag_path = g_tmp + "/robot/training.bag";
  {
    rosbag::Bag bag;
    bag.open(bag_path, rosbag::bagmode::Read);
    rosbag::View view(bag);
    std::set<std::string> topics;
    for (const rosbag::ConnectionInfo* c : view.getConnections()) topics.insert(c->topic);
    const std::set<std::string> driver = {"/imu/data", "/joint_states", "/odom", "/scan"};
    ASSERT_EQ(topics, driver) << "the bag must hold the driver topics and nothing else (no tf)";
  }
  ASSERT_TRUE(trainRemissionModel(g_bin, g_tmp, "train", "training", 11, 30, "", "model"));

  ros::NodeHandle nh;
  nh.setParam("/remission_classifier/model", g_tmp + "/model");
  nh.setParam("/remission_classifier/lazy", true);
  ASSERT_TRUE(loadNodelet("/vegetation_nav_manager", "/remission_classifier",
                          "vegetation_nav/RemissionClassifier"));
  ASSERT_TRUE(loadNodelet("/vegetation_nav_manager", "/vegetation_map", "vegetation_nav/VegetationMap"));

  ros::Subscriber s1 = nh.subscribe<sensor_msgs::PointCloud2>("/sweep", 50, keepAll<sensor_msgs::PointCloud2>(&g_sweeps));
  ros::Subscriber s2 =
      nh.subscribe<sensor_msgs::PointCloud2>("/classified", 50, keepAll<sensor_msgs::PointCloud2>(&g_classified));
  ros::Subscriber s3 = nh.subscribe<nav_msgs::OccupancyGrid>("/cost", 2, keepLast(&g_cost));
  ros::Subscriber s4 = nh.subscribe<nav_msgs::OccupancyGrid>("/vegetation", 2, keepLast(&g_vegetation));
  ros::Subscriber s5 = nh.subscribe<nav_msgs::OccupancyGrid>("/elevation", 2, keepLast(&g_elevation));
  ros::Subscriber s6 = nh.subscribe("/diagnostics", 50, onDiagnostics);
  ros::Publisher clock = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
  ros::Publisher scan = nh.advertise<sensor_msgs::LaserScan>("/scan", 1000);
  ros::Publisher joints = nh.advertise<sensor_msgs::JointState>("/joint_states", 1000);
  ros::Publisher imu = nh.advertise<sensor_msgs::Imu>("/imu/data", 1000);
  ros::Publisher odom = nh.advertise<nav_msgs::Odometry>("/odom", 1000);

  // The assembler subscribes lazily; robot_state_publisher and OdometryTf from the start.
  waitFor([&] { return scan.getNumSubscribers() > 0 && joints.getNumSubscribers() > 0 && odom.getNumSubscribers() > 0; },
          20.0);
  ASSERT_GT(scan.getNumSubscribers(), 0u) << "the SweepAssembler never subscribed to /scan";
  // Not fatal: without them the sweeps go missing below, which is what a robot would see.
  EXPECT_GT(joints.getNumSubscribers(), 0u) << "robot_state_publisher never subscribed to /joint_states";
  EXPECT_GT(odom.getNumSubscribers(), 0u) << "nothing (OdometryTf) subscribed to /odom";
  ros::WallDuration(1.0).sleep();

  // --- play the bag (rate 3) as the drivers would publish it ---
  std::vector<double> tilts;
  size_t scans = 0, odoms = 0;
  playBag(bag_path, 3.0, clock, [&](const rosbag::MessageInstance& mi) {
    const std::string& t = mi.getTopic();
    if (t == "/scan") {
      if (auto m = mi.instantiate<sensor_msgs::LaserScan>()) scan.publish(m), ++scans;
    } else if (t == "/joint_states") {
      if (auto m = mi.instantiate<sensor_msgs::JointState>()) {
        joints.publish(m);
        for (size_t k = 0; k < m->name.size() && k < m->position.size(); ++k)
          if (m->name[k] == "tilt_joint") tilts.push_back(m->position[k]);
      }
    } else if (t == "/imu/data") {
      if (auto m = mi.instantiate<sensor_msgs::Imu>()) imu.publish(m);
    } else if (t == "/odom") {
      if (auto m = mi.instantiate<nav_msgs::Odometry>()) odom.publish(m), ++odoms;
    }
  });
  // The map publishes its grids at most once a (wall) second: wait for a grid after the last sweep.
  ros::WallDuration(2.5).sleep();
  std::lock_guard<std::mutex> l(g_mutex);

  // Sweeps: one per tilt reversal of the played joint, as the contract says.
  const int reversals = countTiltReversals(tilts);
  ASSERT_GE(reversals, 5) << "the bag does not nod";
  EXPECT_GE(int(g_sweeps.size()), reversals - 2) << "sweeps missing: is tf base_link -> laser there?";
  EXPECT_LE(int(g_sweeps.size()), reversals + 2);
  for (const auto& m : g_sweeps) {
    expectSweep(*m);
    if (HasFatalFailure()) return;
  }

  // Classified: p_vegetation on every point, a probability, evidence for many.
  ASSERT_GE(int(g_classified.size()), reversals - 2);
  size_t evidence = 0, vegetation = 0, street = 0;
  for (const auto& m : g_classified) {
    std::vector<float> p;
    std::string why;
    ASSERT_TRUE(readFloatField(*m, "p_vegetation", &p, &why)) << why;
    ASSERT_EQ(p.size(), size_t(m->width) * m->height);
    for (float v : p) {
      if (std::isnan(v)) continue;  // invalid point
      EXPECT_TRUE(v >= 0.0f && v <= 1.0f) << v;
      if (v == 0.5f) continue;  // no evidence (outside the trained box)
      ++evidence;
      vegetation += v > 0.5f;
      street += v < 0.5f;
    }
  }
  EXPECT_GT(evidence, 10000u);
  // The first 30 s drive the street with the lawn beside it, mostly beyond the classifier's
  // 5 m: much street, some vegetation, both must turn up.
  EXPECT_GT(street, 10000u);
  EXPECT_GT(vegetation, 100u);

  // The map: its grids in `map` (tf map <- odom from robot.launch), known cells of both kinds,
  // and the ground (z = 0 in the training world; elevation value 0..100 = -2..8 m) where the
  // URDF's tilt convention puts it: a wrong tilt sign lifts it by metres.
  ASSERT_TRUE(g_cost) << "the VegetationMap published no cost grid";
  ASSERT_TRUE(g_vegetation && g_elevation);
  EXPECT_EQ(g_cost->header.frame_id, "map");
  const size_t cells = g_cost->data.size();
  const size_t cost_known = countCells(*g_cost, 0, 100);
  const size_t veg_high = countCells(*g_vegetation, 51, 100), veg_low = countCells(*g_vegetation, 0, 49);
  EXPECT_GT(cost_known, 2000u);
  EXPECT_GT(veg_high, 50u);
  EXPECT_GT(veg_low, 1000u);
  std::vector<int> elevation;
  for (int8_t v : g_elevation->data)
    if (v >= 0) elevation.push_back(v);
  ASSERT_FALSE(elevation.empty());
  std::nth_element(elevation.begin(), elevation.begin() + elevation.size() / 2, elevation.end());
  const double median_z = -2.0 + 10.0 * elevation[elevation.size() / 2] / 100.0;
  EXPECT_NEAR(median_z, 0.0, 0.5);

  // Every played scan found its transforms (the tilt from robot_state_publisher, the base from
  // OdometryTf): none dropped for tf; the odometry was all turned into tf.
  const std::string tf_missing = diag("sweep_assembler", "tf_missing");
  const std::string odom_tf = diag("odometry_tf", "tf_published");
  EXPECT_EQ(tf_missing, "0");
  ASSERT_FALSE(odom_tf.empty()) << "no OdometryTf diagnostics received";
  EXPECT_EQ(diag("odometry_tf", "odom_refused"), "0");
  EXPECT_GT(std::stol(odom_tf), long(odoms * 9 / 10));
  std::printf(
      "robot_scans_played: %zu\nrobot_odom_played: %zu\nrobot_odom_tf_published: %s\n"
      "robot_reversals: %d\nrobot_sweeps: %zu\nrobot_classified: %zu\n"
      "robot_evidence_points: %zu\nrobot_vegetation_share: %.3f\nrobot_grid_cells: %zu\n"
      "robot_cost_known_cells: %zu\nrobot_vegetation_cells: %zu\nrobot_street_cells: %zu\n"
      "robot_median_ground_z_m: %.2f\nrobot_tf_missing: %s\nrobot_scans_in: %s\n"
      "robot_scans_assembled: %s\n",
      scans, odoms, odom_tf.c_str(), reversals, g_sweeps.size(), g_classified.size(), evidence,
      evidence ? double(vegetation) / evidence : 0.0, cells, cost_known, veg_high, veg_low, median_z,
      tf_missing.c_str(), diag("sweep_assembler", "scans_in").c_str(),
      diag("sweep_assembler", "scans_received").c_str());
}

}  // namespace

int main(int argc, char** argv) { return runTestsSpinning(argc, argv, "node_robot_bag"); }
