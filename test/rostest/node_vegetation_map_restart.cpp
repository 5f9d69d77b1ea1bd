// Test node of vegetation_map_restart.test: the VegetationMap nodelet survives a kill -9.
// The node runs the nodelet itself as a child process (`nodelet standalone`, so that it can
// SIGKILL exactly that process), feeds it classified sweeps (a lawn at x > 0, a street at
// x < 0) and map <- odom, waits for an autosave, kills the process with SIGKILL, starts it again
// and checks that the restarted map publishes the same vegetation grid without any new sweep.
// Then ~save and a clean shutdown (SIGINT) are checked, and a corrupt map file at start is
// refused and moved aside instead of being overwritten.
#include <geometry_msgs/TransformStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/OccupancyGrid.h>
#include <ros/ros.h>
#include <signal.h>
#include <std_srvs/Trigger.h>
#include <sys/wait.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <unistd.h>

#include <boost/make_shared.hpp>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <string>

#include "vegetation_nav/core/io/atomic_file.hpp"
#include "vegetation_nav/core/map/vegetation_map.hpp"
#include "vegetation_nav/ros/sweep_conversions.hpp"

using namespace vegetation_nav;

namespace {

std::mutex g_mutex;
nav_msgs::OccupancyGrid::ConstPtr g_grid;
std::string g_tmp, g_map_file;
int g_empty_grids = 0;  // 0 x 0 grids: never published, not even before the first sweep

void onGrid(const nav_msgs::OccupancyGrid::ConstPtr& m) {
  std::lock_guard<std::mutex> l(g_mutex);
  if (m->info.width == 0 || m->info.height == 0) ++g_empty_grids;
  g_grid = m;
}

pid_t startNodelet() {
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string log = g_tmp + "/nodelet.log";
    FILE* f = std::freopen(log.c_str(), "a", stdout);
    (void)f;
    dup2(fileno(stdout), fileno(stderr));
    execlp("rosrun", "rosrun", "nodelet", "nodelet", "standalone", "vegetation_nav/VegetationMap",
           "__name:=vmap", "classified:=/test_classified", "vegetation:=/test_vegetation",
           static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

bool waitExit(pid_t pid, double seconds, int* status) {
  for (int i = 0; i < seconds * 20; ++i) {
    if (waitpid(pid, status, WNOHANG) == pid) return true;
    usleep(50000);
  }
  return false;
}

/// A classified sweep in `odom`: a 2 m x 2 m ground patch, lawn (p 0.95) at x > 0.
sensor_msgs::PointCloud2::Ptr makeCloud(const ros::Time& stamp) {
  Sweep s;
  s.scans = 20;
  s.beams = 20;
  s.frame_id = "odom";
  s.stamp_begin = s.stamp_end = stamp.toSec();
  std::vector<float> p;
  for (uint32_t r = 0; r < s.scans; ++r)
    for (uint32_t b = 0; b < s.beams; ++b) {
      SweepPoint pt;
      pt.x = -0.95f + 0.1f * b;
      pt.y = -0.95f + 0.1f * r;
      pt.z = 0.03f;
      pt.remission = 100.f;
      pt.range = 2.0f;
      pt.incidence = 1.2f;
      pt.beam = b;
      pt.scan = r;
      s.points.push_back(pt);
      p.push_back(pt.x > 0 ? 0.95f : 0.05f);
    }
  auto msg = boost::make_shared<sensor_msgs::PointCloud2>();
  std::string why;
  EXPECT_TRUE(toMsg(s, msg.get(), {ExtraFloatField{"p_vegetation", &p}}, &why)) << why;
  msg->header.stamp = stamp;
  return msg;
}

/// Waits for a grid (published after `since`) with lawn at (0.55, 0.05) and street at (-0.55, 0.05).
bool waitForMappedGrid(double seconds, int* lawn, int* street) {
  for (int i = 0; i < seconds * 20; ++i) {
    ros::spinOnce();
    {
      std::lock_guard<std::mutex> l(g_mutex);
      if (g_grid && !g_grid->data.empty()) {
        Grid2D<int8_t> g(g_grid->info.origin.position.x, g_grid->info.origin.position.y,
                         g_grid->info.resolution, g_grid->info.width, g_grid->info.height, -1);
        std::copy(g_grid->data.begin(), g_grid->data.end(), g.data().begin());
        int ix, iy, jx, jy;
        if (g.cellOf(0.55, 0.05, &ix, &iy) && g.cellOf(-0.55, 0.05, &jx, &jy)) {
          *lawn = g.at(ix, iy);
          *street = g.at(jx, jy);
          if (*lawn >= 0 && *street >= 0) return true;
        }
      }
    }
    usleep(50000);
  }
  return false;
}

}  // namespace

TEST(VegetationMapRestart, MapSurvivesSigkill) {
  char tmpl[] = "/tmp/vegnav_map_restart_XXXXXX";
  ASSERT_NE(mkdtemp(tmpl), nullptr);
  g_tmp = tmpl;
  g_map_file = g_tmp + "/map.vmap";
  ros::NodeHandle nh;
  ros::param::set("/vmap/map_file", g_map_file);
  ros::param::set("/vmap/autosave_period_s", 0.5);
  ros::param::set("/vmap/publish_period_s", 0.2);
  tf2_ros::StaticTransformBroadcaster static_tf;
  geometry_msgs::TransformStamped t;
  t.header.stamp = ros::Time(0);
  t.header.frame_id = "map";
  t.child_frame_id = "odom";
  t.transform.rotation.w = 1.0;
  static_tf.sendTransform(t);
  ros::Publisher pub = nh.advertise<sensor_msgs::PointCloud2>("/test_classified", 10);

  // 1. first run: map some sweeps, wait for the grid and for an autosave
  pid_t pid = startNodelet();
  ASSERT_GT(pid, 0);
  ros::Subscriber sub = nh.subscribe("/test_vegetation", 5, onGrid);
  for (int i = 0; i < 200 && pub.getNumSubscribers() == 0; ++i) usleep(50000);
  ASSERT_GT(pub.getNumSubscribers(), 0u) << "the nodelet did not subscribe";
  for (int i = 0; i < 20; ++i) {  // a few publish periods with no sweep: no grid may come out
    ros::spinOnce();
    usleep(50000);
  }
  for (int k = 0; k < 5; ++k) {
    pub.publish(makeCloud(ros::Time::now()));
    usleep(200000);
  }
  int lawn = -1, street = -1;
  ASSERT_TRUE(waitForMappedGrid(15.0, &lawn, &street));
  EXPECT_GE(lawn, 95);
  EXPECT_LE(street, 5);
  {
    std::lock_guard<std::mutex> l(g_mutex);
    EXPECT_EQ(g_empty_grids, 0) << "a 0 x 0 grid was published before the first sweep";
  }
  VegetationMap saved{VegetationMapConfig()};
  std::string err;
  bool autosaved = false;
  for (int i = 0; i < 100 && !autosaved; ++i) {
    autosaved = saved.load(g_map_file, &err) && saved.tree().size() > 0;
    if (!autosaved) usleep(100000);
  }
  ASSERT_TRUE(autosaved) << err;
  usleep(800000);  // one more autosave period: the last sweeps are in the file too

  // 2. kill -9, restart: the map resumes from the autosave without a single new sweep
  ASSERT_EQ(kill(pid, SIGKILL), 0);
  int status = 0;
  ASSERT_TRUE(waitExit(pid, 10.0, &status));
  EXPECT_TRUE(WIFSIGNALED(status));
  sub.shutdown();
  {
    std::lock_guard<std::mutex> l(g_mutex);
    g_grid.reset();
  }
  pid = startNodelet();
  sub = nh.subscribe("/test_vegetation", 5, onGrid);
  int lawn2 = -1, street2 = -1;
  ASSERT_TRUE(waitForMappedGrid(20.0, &lawn2, &street2)) << "no map after the restart";
  EXPECT_EQ(lawn2, lawn);
  EXPECT_EQ(street2, street);

  // 3. ~save answers, SIGINT shuts down cleanly (and saves)
  ASSERT_TRUE(ros::service::waitForService("/vmap/save", ros::Duration(10)));
  std_srvs::Trigger srv;
  ASSERT_TRUE(ros::service::call("/vmap/save", srv));
  EXPECT_TRUE(srv.response.success) << srv.response.message;
  ASSERT_EQ(kill(pid, SIGINT), 0);
  ASSERT_TRUE(waitExit(pid, 20.0, &status)) << "no clean shutdown";
  ASSERT_TRUE(saved.load(g_map_file, &err)) << err;

  // 4. a corrupt map file is refused at start and moved aside, not overwritten
  {
    std::ofstream f(g_map_file, std::ios::binary | std::ios::trunc);
    f << "VEGNAV_MAP\nformat_version: 1\n";  // a truncated header
  }
  pid = startNodelet();
  bool moved = false;
  for (int i = 0; i < 200 && !moved; ++i) {
    moved = std::system(("ls " + g_tmp + "/map.vmap.rejected.* > /dev/null 2>&1").c_str()) == 0;
    if (!moved) usleep(50000);
  }
  EXPECT_TRUE(moved) << "the refused file was not moved aside";
  kill(pid, SIGKILL);
  waitExit(pid, 10.0, &status);
  if (std::getenv("VEGNAV_KEEP_TEST_DIR") == nullptr)
    (void)std::system(("rm -rf " + g_tmp).c_str());
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "vegetation_map_restart_test");
  ros::AsyncSpinner spinner(1);
  spinner.start();
  return RUN_ALL_TESTS();
}
