// The simulator's events as robot messages (shared by `simulate` and `sim_live`): frames,
// stamps (t0 + sim time), the truth scans' fields, and the transforms' values.
#include <gtest/gtest.h>

#include <cmath>

#include "vegetation_nav/ros/conversions.hpp"
#include "vegetation_nav/ros/sim_messages.hpp"

using namespace vegetation_nav;

TEST(SimMessages, ScansCarryRemissionAndTheTruthScansTheirFields) {
  sim::SimScan s;
  s.scan.stamp = 2.5;
  s.scan.angle_min = -M_PI / 2;
  s.scan.angle_increment = M_PI / 2;
  s.scan.ranges = {1.0f, 2.0f, INFINITY};
  s.scan.intensities = {100.0f, 200.0f, 0.0f};
  s.truth_range = {0.99f, 2.01f, NAN};
  s.truth_material = {Material::Asphalt, Material::Grass, Material::None};
  s.truth_incidence = {0.1f, 0.2f, NAN};
  sensor_msgs::LaserScan scan, mat, inc;
  sim_msgs::scanMsgs(s, 1000.0, &scan, &mat, &inc);
  EXPECT_EQ(scan.header.frame_id, "laser");
  EXPECT_DOUBLE_EQ(scan.header.stamp.toSec(), 1002.5);
  ASSERT_EQ(scan.ranges.size(), 3u);
  EXPECT_FLOAT_EQ(scan.ranges[1], 2.0f);
  EXPECT_FLOAT_EQ(scan.intensities[1], 200.0f);
  EXPECT_EQ(mat.header.stamp, scan.header.stamp);
  EXPECT_FLOAT_EQ(mat.ranges[0], 0.99f);
  EXPECT_TRUE(std::isnan(mat.ranges[2]));
  EXPECT_EQ(static_cast<int>(mat.intensities[1]), static_cast<int>(Material::Grass));
  EXPECT_FLOAT_EQ(inc.intensities[1], 0.2f);
  EXPECT_FLOAT_EQ(inc.ranges[1], 2.01f);
  // no truth wanted: only the scan
  sensor_msgs::LaserScan only;
  sim_msgs::scanMsgs(s, 0.0, &only, nullptr, nullptr);
  EXPECT_DOUBLE_EQ(only.header.stamp.toSec(), 2.5);

  // A mixed lawn-edge footprint travels with the material and decodes back; codes written
  // without the flag (older bags) decode as unmixed; garbage is no material.
  s.truth_mixed_footprint = {0, 1, 0};
  sim_msgs::scanMsgs(s, 1000.0, nullptr, &mat, nullptr);
  bool mixed = true;
  EXPECT_EQ(sim::decodeTruthMaterial(mat.intensities[0], &mixed), Material::Asphalt);
  EXPECT_FALSE(mixed);
  EXPECT_EQ(sim::decodeTruthMaterial(mat.intensities[1], &mixed), Material::Grass);
  EXPECT_TRUE(mixed);
  EXPECT_EQ(sim::decodeTruthMaterial(mat.intensities[2], &mixed), Material::None);
  EXPECT_FALSE(mixed);
  for (int m = 0; m < static_cast<int>(Material::Count); ++m)
    for (bool mx : {false, true}) {
      bool back = !mx;
      EXPECT_EQ(sim::decodeTruthMaterial(sim::encodeTruthMaterial(Material(m), mx), &back),
                Material(m));
      EXPECT_EQ(back, mx);
    }
  EXPECT_EQ(sim::decodeTruthMaterial(static_cast<float>(Material::Grass), &mixed), Material::Grass);
  EXPECT_FALSE(mixed);
  for (float bad : {-1.f, NAN, 127.f, 300.f, INFINITY})
    EXPECT_EQ(sim::decodeTruthMaterial(bad, nullptr), Material::None) << bad;
}

TEST(SimMessages, FramesAndTransformsFollowRep105) {
  const ros::Time t(1000.25);
  sim::SimOdom o;
  o.odom_T_base.translation() = Eigen::Vector3d(1, 2, 0);
  o.v = 0.5;
  o.w = -0.1;
  const nav_msgs::Odometry odom = sim_msgs::odomMsg(o, t);
  EXPECT_EQ(odom.header.frame_id, "odom");
  EXPECT_EQ(odom.child_frame_id, "base_link");
  EXPECT_EQ(odom.header.stamp, t);
  EXPECT_DOUBLE_EQ(odom.pose.pose.position.y, 2.0);
  EXPECT_DOUBLE_EQ(odom.twist.twist.linear.x, 0.5);
  EXPECT_DOUBLE_EQ(odom.twist.twist.angular.z, -0.1);
  const geometry_msgs::TransformStamped ot = sim_msgs::odomTf(o, t);
  EXPECT_EQ(ot.header.frame_id, "odom");
  EXPECT_EQ(ot.child_frame_id, "base_link");
  EXPECT_DOUBLE_EQ(ot.transform.translation.x, 1.0);

  sim::SimJoint j;
  j.tilt = -20 * M_PI / 180;
  const sensor_msgs::JointState js = sim_msgs::jointMsg(j, t);
  ASSERT_EQ(js.name.size(), 1u);
  EXPECT_EQ(js.name[0], "tilt_joint");
  EXPECT_DOUBLE_EQ(js.position[0], j.tilt);
  const geometry_msgs::TransformStamped lt = sim_msgs::laserTf(j, t);
  EXPECT_EQ(lt.header.frame_id, "tilt_link");
  EXPECT_EQ(lt.child_frame_id, "laser");
  // the laser looks down: its x axis has a negative z component in tilt_link
  const Eigen::Isometry3d T = fromMsg(lt.transform);
  EXPECT_LT(T.linear()(2, 0), -0.3);

  sim::SimLocalization l;
  l.map_T_odom.translation() = Eigen::Vector3d(0.1, 0, 0);
  l.map_T_base_true.translation() = Eigen::Vector3d(5, 6, 0);
  EXPECT_EQ(sim_msgs::mapOdomTf(l, t).header.frame_id, "map");
  EXPECT_EQ(sim_msgs::mapOdomTf(l, t).child_frame_id, "odom");
  const geometry_msgs::PoseStamped truth = sim_msgs::truthPoseMsg(l, t);
  EXPECT_EQ(truth.header.frame_id, "map");
  EXPECT_DOUBLE_EQ(truth.pose.position.x, 5.0);

  sim::SimPlatformInfo p;
  p.base_T_tilt.translation() = Eigen::Vector3d(0, 0, 0.8);
  const tf2_msgs::TFMessage st = sim_msgs::platformTf(p, t);
  ASSERT_EQ(st.transforms.size(), 2u);
  EXPECT_EQ(st.transforms[0].child_frame_id, "tilt_link");
  EXPECT_DOUBLE_EQ(st.transforms[0].transform.translation.z, 0.8);
  EXPECT_EQ(st.transforms[1].child_frame_id, "imu_link");

  sim::SimImu imu;
  imu.linear_acceleration.z() = 9.81;
  const sensor_msgs::Imu im = sim_msgs::imuMsg(imu, t);
  EXPECT_EQ(im.header.frame_id, "imu_link");
  EXPECT_DOUBLE_EQ(im.linear_acceleration.z, 9.81);
  EXPECT_GT(im.orientation_covariance[0], 0.0);
  EXPECT_EQ(sim_msgs::terrainMsg(Material::Grass).data, static_cast<uint8_t>(Material::Grass));
}
