// OccupancyGrid <-> CostGrid and Path <-> poses round trips, the refusals (rotated origin,
// size mismatch, non-finite values), and the robot pose from tf without waiting (stale and
// missing transforms refused).
#include <gtest/gtest.h>
#include <tf2/buffer_core.h>

#include <cmath>

#include "vegetation_nav/ros/planning_conversions.hpp"

using namespace vegetation_nav;
using planning::CostGrid;
using planning::Pose2;

namespace {
CostGrid sample() {
  CostGrid g(-3.5, 2.25, 0.2, 7, 5, 0.0f);
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) g.at(ix, iy) = static_cast<float>((ix + 7 * iy) % 81) / 80.0f;
  g.at(0, 0) = CostGrid::kUnknown;
  g.at(6, 4) = CostGrid::kLethal;
  g.at(3, 2) = 1.0f;
  return g;
}
}  // namespace

TEST(PlanningConversions, CostGridRoundTripsThroughOccupancyGrid) {
  const CostGrid g = sample();
  nav_msgs::OccupancyGrid msg;
  toMsg(g, "map", ros::Time(12.5), &msg, 80, 100);
  EXPECT_EQ(msg.header.frame_id, "map");
  EXPECT_EQ(msg.info.width, 7u);
  EXPECT_EQ(msg.info.height, 5u);
  EXPECT_FLOAT_EQ(msg.info.resolution, 0.2f);
  EXPECT_EQ(msg.data[0], -1);
  EXPECT_EQ(msg.data[g.index(6, 4)], 100);
  EXPECT_EQ(msg.data[g.index(3, 2)], 80);
  EXPECT_EQ(msg.data[g.index(1, 0)], 1);  // row-major, x fastest
  CostGrid back;
  std::string why;
  ASSERT_TRUE(fromMsg(msg, &back, &why, 80, 100)) << why;
  EXPECT_DOUBLE_EQ(back.origin_x, g.origin_x);
  EXPECT_DOUBLE_EQ(back.origin_y, g.origin_y);
  EXPECT_NEAR(back.resolution, g.resolution, 1e-7);
  ASSERT_EQ(back.cost.size(), g.cost.size());
  for (size_t i = 0; i < g.cost.size(); ++i) {
    if (CostGrid::isUnknown(g.cost[i]))
      EXPECT_TRUE(CostGrid::isUnknown(back.cost[i])) << i;
    else if (CostGrid::isLethal(g.cost[i]))
      EXPECT_TRUE(CostGrid::isLethal(back.cost[i])) << i;
    else
      EXPECT_NEAR(back.cost[i], g.cost[i], 1e-6) << i;
  }
  // values between full and lethal saturate at cost 1; an all-zero orientation is identity
  msg.data[g.index(2, 2)] = 95;
  msg.info.origin.orientation = geometry_msgs::Quaternion();
  ASSERT_TRUE(fromMsg(msg, &back, &why, 80, 100)) << why;
  EXPECT_FLOAT_EQ(back.at(2, 2), 1.0f);
  // the field the planner uses comes from the same conversion
  planning::CostModelConfig model;
  model.robot_radius_m = 0.0;
  const auto field = costFieldFromMsg(msg, model, 80, 100, &why);
  ASSERT_TRUE(field) << why;
  EXPECT_TRUE(field->lethal(6, 4));
  EXPECT_TRUE(field->unknown(0, 0));
}

TEST(PlanningConversions, BadGridsAreRefusedWithAReason) {
  nav_msgs::OccupancyGrid msg;
  toMsg(sample(), "map", ros::Time(1), &msg);
  CostGrid out;
  std::string why;
  nav_msgs::OccupancyGrid rotated = msg;
  rotated.info.origin.orientation.z = std::sin(0.25);
  rotated.info.origin.orientation.w = std::cos(0.25);
  EXPECT_FALSE(fromMsg(rotated, &out, &why));
  EXPECT_NE(why.find("rotated"), std::string::npos) << why;
  nav_msgs::OccupancyGrid short_data = msg;
  short_data.data.pop_back();
  EXPECT_FALSE(fromMsg(short_data, &out, &why));
  EXPECT_NE(why.find("34 values"), std::string::npos) << why;
  nav_msgs::OccupancyGrid nan_origin = msg;
  nan_origin.info.origin.position.x = NAN;
  EXPECT_FALSE(fromMsg(nan_origin, &out, &why));
  nav_msgs::OccupancyGrid zero_res = msg;
  zero_res.info.resolution = 0.0f;
  EXPECT_FALSE(fromMsg(zero_res, &out, &why));
  EXPECT_FALSE(costFieldFromMsg(zero_res, planning::CostModelConfig(), 99, 100, &why));
  EXPECT_TRUE(out.cost.empty());  // untouched
}

TEST(PlanningConversions, PathRoundTrips) {
  const std::vector<Pose2> p = {{0, 0, 0.3}, {1.5, -2.0, -2.9}, {4, 1, M_PI}};
  nav_msgs::Path msg;
  toMsg(p, "map", ros::Time(3), &msg);
  EXPECT_EQ(msg.header.frame_id, "map");
  ASSERT_EQ(msg.poses.size(), 3u);
  EXPECT_EQ(msg.poses[1].header.frame_id, "map");
  std::vector<Pose2> back;
  std::string why;
  ASSERT_TRUE(fromMsg(msg, &back, &why)) << why;
  ASSERT_EQ(back.size(), 3u);
  for (size_t i = 0; i < p.size(); ++i) {
    EXPECT_DOUBLE_EQ(back[i].x, p[i].x);
    EXPECT_DOUBLE_EQ(back[i].y, p[i].y);
    EXPECT_NEAR(std::remainder(back[i].yaw - p[i].yaw, 2 * M_PI), 0.0, 1e-12);
  }
  msg.poses[2].pose.position.y = INFINITY;
  EXPECT_FALSE(fromMsg(msg, &back, &why));
  EXPECT_NE(why.find("pose 2"), std::string::npos) << why;
  nav_msgs::Path empty;
  ASSERT_TRUE(fromMsg(empty, &back, &why));
  EXPECT_TRUE(back.empty());
}

TEST(PlanningConversions, LatestPoseFromTfWithoutWaiting) {
  tf2::BufferCore tf;
  Pose2 pose;
  std::string why;
  EXPECT_FALSE(latestPose2(tf, "map", "base_link", ros::Time(10), 1.0, &pose, &why));
  EXPECT_NE(why.find("no tf map <- base_link"), std::string::npos) << why;
  geometry_msgs::TransformStamped a;
  a.header.frame_id = "map";
  a.child_frame_id = "odom";
  a.header.stamp = ros::Time(9.5);
  a.transform.translation.x = 10.0;
  a.transform.rotation.z = std::sin(M_PI / 4);
  a.transform.rotation.w = std::cos(M_PI / 4);
  geometry_msgs::TransformStamped b = a;
  b.header.frame_id = "odom";
  b.child_frame_id = "base_link";
  b.transform.translation.x = 2.0;
  b.transform.rotation.z = 0.0;
  b.transform.rotation.w = 1.0;
  ASSERT_TRUE(tf.setTransform(a, "test"));
  ASSERT_TRUE(tf.setTransform(b, "test"));
  ASSERT_TRUE(latestPose2(tf, "/map", "base_link", ros::Time(10), 1.0, &pose, &why)) << why;
  EXPECT_NEAR(pose.x, 10.0, 1e-9);
  EXPECT_NEAR(pose.y, 2.0, 1e-9);  // the odom frame is turned by 90 degrees
  EXPECT_NEAR(pose.yaw, M_PI / 2, 1e-9);
  // 0.5 s old is fine with max age 1 s, not with 0.2 s; max age 0 accepts any age
  EXPECT_FALSE(latestPose2(tf, "map", "base_link", ros::Time(10), 0.2, &pose, &why));
  EXPECT_NE(why.find("old"), std::string::npos) << why;
  EXPECT_TRUE(latestPose2(tf, "map", "base_link", ros::Time(1000), 0.0, &pose, &why));
  EXPECT_FALSE(latestPose2(tf, "map", "", ros::Time(10), 1.0, &pose, &why));
}
