#include <gtest/gtest.h>

#include <cmath>

#include "vegetation_nav/ros/conversions.hpp"

using namespace vegetation_nav;

TEST(Conversions, LaserScanRoundTrip) {
  LaserScan s;
  s.stamp = 1234.5;
  s.angle_min = -M_PI / 2;
  s.angle_increment = M_PI / 180;
  s.time_increment = 1.0 / 75 / 360;
  s.scan_time = 1.0 / 75;
  s.range_min = 0.1;
  s.range_max = 80;
  for (int i = 0; i < 181; ++i) {
    s.ranges.push_back(1.0f + 0.01f * i);
    s.intensities.push_back(float(i));
  }
  s.ranges[3] = std::numeric_limits<float>::quiet_NaN();
  const sensor_msgs::LaserScan m = toMsg(s, "laser");
  EXPECT_EQ(m.header.frame_id, "laser");
  EXPECT_NEAR(m.angle_max, M_PI / 2, 1e-5);
  const LaserScan r = fromMsg(m);
  EXPECT_NEAR(r.stamp, s.stamp, 1e-6);
  EXPECT_NEAR(r.angle_min, s.angle_min, 1e-6);
  EXPECT_NEAR(r.angle_increment, s.angle_increment, 1e-7);
  EXPECT_NEAR(r.range_max, s.range_max, 1e-5);
  ASSERT_EQ(r.ranges.size(), s.ranges.size());
  EXPECT_TRUE(std::isnan(r.ranges[3]));
  EXPECT_EQ(r.ranges[10], s.ranges[10]);
  EXPECT_EQ(r.intensities, s.intensities);
}

TEST(Conversions, TransformRoundTrip) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() << 1, -2, 0.5;
  t.linear() = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitY()))
                   .toRotationMatrix();
  EXPECT_TRUE(fromMsg(toTransformMsg(t)).isApprox(t, 1e-12));
  EXPECT_TRUE(fromMsg(toPoseMsg(t)).isApprox(t, 1e-12));
  geometry_msgs::Transform zero;  // all-zero quaternion: identity, not NaN
  zero.rotation.w = 0;
  EXPECT_TRUE(fromMsg(zero).isApprox(Eigen::Isometry3d::Identity()));
}

TEST(Conversions, ImuRoundTrip) {
  VibrationImuSample s;
  s.stamp = 1234.5625;
  const double acc[3] = {0.1, -0.2, 9.81}, gyro[3] = {0.01, 0.02, -0.3};
  for (int i = 0; i < 3; ++i) {
    s.acc[i] = acc[i];
    s.gyro[i] = gyro[i];
  }
  const sensor_msgs::Imu m = toMsg(s, "imu_link");
  EXPECT_EQ(m.header.frame_id, "imu_link");
  EXPECT_EQ(m.orientation_covariance[0], -1.0);
  EXPECT_DOUBLE_EQ(m.linear_acceleration.z, 9.81);
  EXPECT_DOUBLE_EQ(m.angular_velocity.y, 0.02);
  const VibrationImuSample back = fromMsg(m);
  EXPECT_NEAR(back.stamp, s.stamp, 1e-9);
  for (int i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(back.acc[i], acc[i]) << i;
    EXPECT_DOUBLE_EQ(back.gyro[i], gyro[i]) << i;
  }
}

TEST(Conversions, TimeClampsInvalid) {
  EXPECT_EQ(toRosTime(-1.0), ros::Time(0));
  EXPECT_EQ(toRosTime(std::nan("")), ros::Time(0));
  EXPECT_EQ(toRosTime(12.25), ros::Time(12.25));
}
