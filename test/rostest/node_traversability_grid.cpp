// Test node of traversability_grid.test: publishes a static tf and synthetic sweeps, checks the
// TraversabilityGrid nodelet's grid and image, its laziness, and its report of a bad model.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/TransformStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/OccupancyGrid.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_ros/static_transform_broadcaster.h>

#include <cmath>
#include <mutex>

#include "vegetation_nav/ros/sweep_conversions.hpp"

namespace {

std::mutex g_mutex;
nav_msgs::OccupancyGridConstPtr g_grid;
sensor_msgs::ImageConstPtr g_image;
std::string g_diag;

/// 20 lines x 181 beams across the robot's path 2-3 m ahead: ground at 0, a 30 cm box at
/// x 2.3-2.5, y 1.4-1.6 (outside the corridor the per-line ground fit uses).
vegetation_nav::Sweep makeSweep(double stamp) {
  vegetation_nav::Sweep s;
  s.scans = 20;
  s.beams = 181;
  s.frame_id = "odom";
  s.stamp_begin = s.stamp_end = stamp;
  s.points.resize(s.scans * s.beams);
  for (uint32_t r = 0; r < s.scans; ++r)
    for (uint32_t b = 0; b < s.beams; ++b) {
      vegetation_nav::SweepPoint& p = s.at(r, b);
      p.scan = r;
      p.beam = b;
      const double x = 2.0125 + 0.05 * r, y = -2.5 + 5.0 * b / 180.0;
      p.x = static_cast<float>(x);
      p.y = static_cast<float>(y);
      p.z = (x > 2.3 && x < 2.5 && y > 1.4 && y < 1.6) ? 0.3f : 0.0f;
      p.range = static_cast<float>(std::hypot(x, y));
      p.incidence = 1.3f;
      p.remission = 500.f;
    }
  return s;
}

int8_t cellAt(const nav_msgs::OccupancyGrid& g, double x, double y) {
  const int ix = static_cast<int>(std::floor((x - g.info.origin.position.x) / g.info.resolution));
  const int iy = static_cast<int>(std::floor((y - g.info.origin.position.y) / g.info.resolution));
  return g.data[static_cast<std::size_t>(iy) * g.info.width + ix];
}

}  // namespace

TEST(TraversabilityGridNodelet, GridImageLazinessAndBadModel) {
  ros::NodeHandle nh;
  tf2_ros::StaticTransformBroadcaster static_tf;
  geometry_msgs::TransformStamped t;
  t.header.frame_id = "odom";
  t.child_frame_id = "base_link";
  t.transform.rotation.w = 1.0;
  static_tf.sendTransform(t);
  ros::Publisher sweep_pub = nh.advertise<sensor_msgs::PointCloud2>("/test_sweep", 2);
  ros::Publisher idle_pub = nh.advertise<sensor_msgs::PointCloud2>("/idle_sweep", 2);
  ros::Subscriber grid_sub = nh.subscribe<nav_msgs::OccupancyGrid>(
      "/traversability", 2,
      boost::function<void(const nav_msgs::OccupancyGridConstPtr&)>(
          [](const nav_msgs::OccupancyGridConstPtr& m) {
            std::lock_guard<std::mutex> l(g_mutex);
            g_grid = m;
          }));
  ros::Subscriber image_sub = nh.subscribe<sensor_msgs::Image>(
      "/terrain_image", 2,
      boost::function<void(const sensor_msgs::ImageConstPtr&)>([](const sensor_msgs::ImageConstPtr& m) {
        std::lock_guard<std::mutex> l(g_mutex);
        g_image = m;
      }));
  ros::Subscriber diag_sub = nh.subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 20,
      boost::function<void(const diagnostic_msgs::DiagnosticArrayConstPtr&)>(
          [](const diagnostic_msgs::DiagnosticArrayConstPtr& m) {
            std::lock_guard<std::mutex> l(g_mutex);
            for (const auto& s : m->status)
              if (s.name.find("traversability_grid") != std::string::npos &&
                  s.name.find("idle") == std::string::npos)
                g_diag = s.message;
          }));
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(40.0);
  bool done = false;
  while (!done && ros::WallTime::now() < deadline && ros::ok()) {
    auto msg = boost::make_shared<sensor_msgs::PointCloud2>();
    ASSERT_TRUE(vegetation_nav::toMsg(makeSweep(ros::Time::now().toSec()), msg.get()));
    sweep_pub.publish(msg);
    ros::WallDuration(0.2).sleep();
    std::lock_guard<std::mutex> l(g_mutex);
    done = g_grid && g_image && !g_diag.empty();
  }
  ASSERT_TRUE(done) << "no traversability / terrain_image / diagnostics within 40 s";
  std::lock_guard<std::mutex> l(g_mutex);
  EXPECT_EQ(g_grid->header.frame_id, "odom");
  EXPECT_EQ(g_grid->info.width, 200u);
  EXPECT_FLOAT_EQ(g_grid->info.resolution, 0.05f);
  EXPECT_EQ(cellAt(*g_grid, 2.125, 0.025), 0);     // ground: index 1
  EXPECT_EQ(cellAt(*g_grid, 2.425, 1.475), 100);   // the box: above phi
  EXPECT_EQ(cellAt(*g_grid, -2.0, -2.0), -1);      // behind the robot: never seen
  EXPECT_EQ(g_image->encoding, "rgb8");
  EXPECT_EQ(g_image->width, 200u);
  EXPECT_NE(g_diag.find("no terrain classes"), std::string::npos) << g_diag;
  // Lazy: nobody listens to the idle instance's outputs, so it does not subscribe.
  EXPECT_EQ(idle_pub.getNumSubscribers(), 0u);
  EXPECT_EQ(sweep_pub.getNumSubscribers(), 1u);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "node_traversability_grid");
  return RUN_ALL_TESTS();
}
