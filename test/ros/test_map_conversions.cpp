// VegetationMap layers / surfaces <-> ROS messages: round trips and the marker colours.
#include <gtest/gtest.h>

#include <cmath>

#include "vegetation_nav/ros/map_conversions.hpp"

using namespace vegetation_nav;

TEST(MapConversions, OccupancyGridRoundTrip) {
  Grid2D<int8_t> g(-3.2, 1.5, 0.1, 7, 5, -1);
  for (int iy = 0; iy < 5; ++iy)
    for (int ix = 0; ix < 7; ++ix) g.at(ix, iy) = static_cast<int8_t>((ix * 13 + iy * 7) % 102 - 1);
  nav_msgs::OccupancyGrid msg;
  toOccupancyGrid(g, "map", ros::Time(12.5), &msg);
  EXPECT_EQ(msg.header.frame_id, "map");
  EXPECT_EQ(msg.info.width, 7u);
  EXPECT_EQ(msg.info.height, 5u);
  EXPECT_FLOAT_EQ(msg.info.resolution, 0.1f);
  EXPECT_DOUBLE_EQ(msg.info.origin.position.x, -3.2);
  EXPECT_DOUBLE_EQ(msg.info.origin.orientation.w, 1.0);
  EXPECT_EQ(msg.data[3 * 7 + 2], g.at(2, 3));  // row-major, x fastest
  Grid2D<int8_t> back;
  std::string why;
  ASSERT_TRUE(fromOccupancyGrid(msg, &back, &why)) << why;
  EXPECT_EQ(back.data(), g.data());
  EXPECT_DOUBLE_EQ(back.originY(), 1.5);
  msg.data.pop_back();
  EXPECT_FALSE(fromOccupancyGrid(msg, &back, &why));
  EXPECT_NE(why.find("34 cells"), std::string::npos) << why;
}

TEST(MapConversions, ElevationScalesIntoZeroToHundred) {
  Grid2D<float> g(0, 0, 0.1, 4, 1, std::nanf(""));
  g.at(0, 0) = -2.0f;  // z_min -> 0
  g.at(1, 0) = 3.0f;   // middle -> 50
  g.at(2, 0) = 50.0f;  // above z_max -> clamped to 100
  nav_msgs::OccupancyGrid msg;
  elevationToOccupancyGrid(g, -2.0, 8.0, "map", ros::Time(1), &msg);
  ASSERT_EQ(msg.data.size(), 4u);
  EXPECT_EQ(msg.data[0], 0);
  EXPECT_EQ(msg.data[1], 50);
  EXPECT_EQ(msg.data[2], 100);
  EXPECT_EQ(msg.data[3], -1);  // NaN = unknown
}

TEST(MapConversions, SurfacesRoundTrip) {
  std::vector<SurfacePatch> in(3);
  for (int i = 0; i < 3; ++i) {
    in[i].x = 1.05f + i;
    in[i].y = -0.35f;
    in[i].z = 0.15f * i;
    in[i].depth = 0.1f * (i + 1);
    in[i].p_vegetation = 0.25f * i;
    in[i].count = 7u + i;
  }
  sensor_msgs::PointCloud2 msg;
  surfacesToMsg(in, "map", ros::Time(3), &msg);
  EXPECT_EQ(msg.width, 3u);
  EXPECT_EQ(msg.height, 1u);
  std::vector<SurfacePatch> out;
  std::string why;
  ASSERT_TRUE(surfacesFromMsg(msg, &out, &why)) << why;
  ASSERT_EQ(out.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_FLOAT_EQ(out[i].x, in[i].x);
    EXPECT_FLOAT_EQ(out[i].z, in[i].z);
    EXPECT_FLOAT_EQ(out[i].depth, in[i].depth);
    EXPECT_FLOAT_EQ(out[i].p_vegetation, in[i].p_vegetation);
    EXPECT_EQ(out[i].count, in[i].count);
  }
  msg.fields.pop_back();  // no count
  EXPECT_FALSE(surfacesFromMsg(msg, &out, &why));
}

TEST(MapConversions, MarkersAreBlueStreetToGreenVegetation) {
  MapLayers L;
  L.vegetation = Grid2D<int8_t>(0, 0, 0.1, 3, 2, -1);
  L.elevation = Grid2D<float>(0, 0, 0.1, 3, 2, std::nanf(""));
  visualization_msgs::MarkerArray m;
  surfaceMarkers(L, "map", ros::Time(1), 0, &m);
  ASSERT_EQ(m.markers.size(), 1u);
  EXPECT_EQ(m.markers[0].action, visualization_msgs::Marker::DELETEALL);
  L.vegetation.at(0, 0) = 0;
  L.elevation.at(0, 0) = 0.05f;
  L.vegetation.at(2, 1) = 100;
  L.elevation.at(2, 1) = 0.15f;
  surfaceMarkers(L, "map", ros::Time(1), 0, &m);
  ASSERT_EQ(m.markers.size(), 1u);
  const auto& k = m.markers[0];
  EXPECT_EQ(k.type, visualization_msgs::Marker::CUBE_LIST);
  ASSERT_EQ(k.points.size(), 2u);
  EXPECT_NEAR(k.points[0].x, 0.05, 1e-9);
  EXPECT_NEAR(k.points[1].y, 0.15, 1e-9);
  EXPECT_NEAR(k.points[1].z, 0.15, 1e-6);
  EXPECT_FLOAT_EQ(k.colors[0].b, 1.0f);  // street: blue
  EXPECT_FLOAT_EQ(k.colors[0].g, 0.0f);
  EXPECT_FLOAT_EQ(k.colors[1].b, 0.0f);  // vegetation: green
  EXPECT_GT(k.colors[1].g, 0.5f);
  surfaceMarkers(L, "map", ros::Time(1), 1, &m);  // at most one cube
  EXPECT_EQ(m.markers[0].points.size(), 1u);
}
