#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "vegetation_nav/ros/odometry_tf.hpp"

using namespace vegetation_nav;

namespace {

nav_msgs::Odometry driverOdometry() {
  nav_msgs::Odometry m;
  m.header.stamp = ros::Time(1000, 500);
  m.header.frame_id = "odom";
  m.child_frame_id = "base_link";
  m.pose.pose.position.x = 1.5;
  m.pose.pose.position.y = -2.0;
  m.pose.pose.position.z = 0.1;
  m.pose.pose.orientation.z = std::sin(0.4);  // yaw 0.8 rad
  m.pose.pose.orientation.w = std::cos(0.4);
  return m;
}

}  // namespace

TEST(OdometryTf, PoseBecomesTransformFromFrameToChild) {
  const nav_msgs::Odometry m = driverOdometry();
  geometry_msgs::TransformStamped tf;
  std::string why;
  ASSERT_TRUE(odometryToTf(m, &tf, &why)) << why;
  EXPECT_EQ(tf.header.frame_id, "odom");
  EXPECT_EQ(tf.child_frame_id, "base_link");
  EXPECT_EQ(tf.header.stamp, m.header.stamp);
  EXPECT_EQ(tf.transform.translation.x, 1.5);
  EXPECT_EQ(tf.transform.translation.y, -2.0);
  EXPECT_EQ(tf.transform.translation.z, 0.1);
  EXPECT_NEAR(tf.transform.rotation.z, std::sin(0.4), 1e-12);
  EXPECT_NEAR(tf.transform.rotation.w, std::cos(0.4), 1e-12);
}

TEST(OdometryTf, NearUnitQuaternionIsNormalized) {
  nav_msgs::Odometry m = driverOdometry();
  m.pose.pose.orientation.z *= 1.005;
  m.pose.pose.orientation.w *= 1.005;
  geometry_msgs::TransformStamped tf;
  std::string why;
  ASSERT_TRUE(odometryToTf(m, &tf, &why)) << why;
  const auto& q = tf.transform.rotation;
  EXPECT_NEAR(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w, 1.0, 1e-12);
}

TEST(OdometryTf, RefusesWhatTfCannotUse) {
  geometry_msgs::TransformStamped tf;
  std::string why;
  nav_msgs::Odometry m = driverOdometry();
  m.child_frame_id = "";
  EXPECT_FALSE(odometryToTf(m, &tf, &why));
  EXPECT_NE(why.find("child_frame_id"), std::string::npos) << why;
  m = driverOdometry();
  m.child_frame_id = "odom";
  EXPECT_FALSE(odometryToTf(m, &tf, &why));
  m = driverOdometry();
  m.header.stamp = ros::Time();
  EXPECT_FALSE(odometryToTf(m, &tf, &why));
  m = driverOdometry();
  m.pose.pose.position.x = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(odometryToTf(m, &tf, &why));
  EXPECT_NE(why.find("non-finite"), std::string::npos) << why;
  m = driverOdometry();
  m.pose.pose.orientation.z = m.pose.pose.orientation.w = 0.0;  // a driver that leaves it zero
  EXPECT_FALSE(odometryToTf(m, &tf, &why));
  EXPECT_NE(why.find("quaternion"), std::string::npos) << why;
}
