// Test node of sweep_zero_copy.test: feeds scans + static tf to the SweepAssembler nodelet and
// checks that the CloudProbe nodelet in the same manager received the published pointer.
#include <geometry_msgs/TransformStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/UInt64.h>
#include <tf2_ros/static_transform_broadcaster.h>

#include <cmath>
#include <mutex>
#include <set>

namespace {

std::mutex g_mutex;
std::set<uint64_t> g_published, g_received, g_own;
size_t g_received_count = 0;

geometry_msgs::TransformStamped transform(const std::string& parent, const std::string& child,
                                          double z, double pitch) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = ros::Time(0);
  t.header.frame_id = parent;
  t.child_frame_id = child;
  t.transform.translation.z = z;
  t.transform.rotation.y = std::sin(pitch / 2);
  t.transform.rotation.w = std::cos(pitch / 2);
  return t;
}

sensor_msgs::LaserScan makeScan(const ros::Time& stamp) {
  sensor_msgs::LaserScan s;
  s.header.stamp = stamp;
  s.header.frame_id = "laser";
  s.angle_min = -M_PI / 2;
  s.angle_increment = M_PI / 180;
  s.angle_max = M_PI / 2;
  s.range_min = 0.05f;
  s.range_max = 80.f;
  for (int i = 0; i < 181; ++i) {
    s.ranges.push_back(2.0f + 0.001f * i);
    s.intensities.push_back(100.f);
  }
  return s;
}

}  // namespace

TEST(SweepZeroCopy, ProbeReceivesThePublishedPointer) {
  ros::NodeHandle nh;
  tf2_ros::StaticTransformBroadcaster static_tf;
  // Fixed -10 deg tilt: laser = tilt_link rotated about y by +10 deg.
  static_tf.sendTransform({transform("odom", "base_link", 0.0, 0.0),
                           transform("base_link", "laser", 0.5, 10 * M_PI / 180)});
  ros::Subscriber pub_sub = nh.subscribe<std_msgs::UInt64>(
      "/assembler/debug/published_ptr", 100,
      boost::function<void(const std_msgs::UInt64ConstPtr&)>([](const std_msgs::UInt64ConstPtr& m) {
        std::lock_guard<std::mutex> l(g_mutex);
        g_published.insert(m->data);
      }));
  ros::Subscriber probe_sub = nh.subscribe<std_msgs::UInt64>(
      "/probe/received_ptr", 100,
      boost::function<void(const std_msgs::UInt64ConstPtr&)>([](const std_msgs::UInt64ConstPtr& m) {
        std::lock_guard<std::mutex> l(g_mutex);
        g_received.insert(m->data);
        ++g_received_count;
      }));
  // Negative control: this process gets a deserialized copy, at another address.
  ros::Subscriber own_sub = nh.subscribe<sensor_msgs::PointCloud2>(
      "/test_sweep", 10,
      boost::function<void(const sensor_msgs::PointCloud2ConstPtr&)>(
          [](const sensor_msgs::PointCloud2ConstPtr& m) {
            std::lock_guard<std::mutex> l(g_mutex);
            g_own.insert(reinterpret_cast<uintptr_t>(m.get()));
            EXPECT_EQ(m->height, 5u);
            EXPECT_EQ(m->width, 181u);
            EXPECT_EQ(m->header.frame_id, "odom");
          }));
  ros::Publisher scan_pub = nh.advertise<sensor_msgs::LaserScan>("/test_scan", 100);
  ros::AsyncSpinner spinner(2);
  spinner.start();

  // Lazy subscription: the assembler listens to scans once the probe listens to sweeps.
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(30.0);
  while (scan_pub.getNumSubscribers() == 0 || pub_sub.getNumPublishers() == 0 ||
         probe_sub.getNumPublishers() == 0) {
    ASSERT_LT(ros::WallTime::now(), deadline) << "nodelets did not come up";
    ros::WallDuration(0.05).sleep();
  }
  ros::WallDuration(0.5).sleep();  // static tf latched into the assembler's buffer

  ros::Time stamp = ros::Time::now();
  for (int k = 0; k < 200; ++k) {
    stamp += ros::Duration(1.0 / 75);
    scan_pub.publish(makeScan(stamp));
    ros::WallDuration(1.0 / 150).sleep();
    std::lock_guard<std::mutex> l(g_mutex);
    if (g_received.size() >= 5 && g_own.size() >= 5 && g_published.size() >= 5) break;
  }
  const ros::WallTime wait_until = ros::WallTime::now() + ros::WallDuration(10.0);
  while (ros::WallTime::now() < wait_until) {
    {
      std::lock_guard<std::mutex> l(g_mutex);
      if (g_received.size() >= 5 && g_own.size() >= 5 && g_published.size() >= 5) break;
    }
    ros::WallDuration(0.05).sleep();
  }
  std::lock_guard<std::mutex> l(g_mutex);
  ASSERT_GE(g_published.size(), 5u) << "the assembler published too few sweeps";
  ASSERT_GE(g_received.size(), 5u) << "the probe received too few sweeps";
  size_t same = 0;
  for (uint64_t p : g_received) same += g_published.count(p);
  EXPECT_EQ(same, g_received.size()) << "the probe got copies, not the published messages";
  size_t own_same = 0;
  for (uint64_t p : g_own) own_same += g_published.count(p);
  EXPECT_EQ(own_same, 0u) << "the negative control cannot tell copies from originals";
  EXPECT_GE(g_own.size(), 1u);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "node_sweep_zero_copy");
  return RUN_ALL_TESTS();
}
