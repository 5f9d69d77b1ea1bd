// GridLayer <-> nav_msgs/OccupancyGrid round trip, the layers of a TraversabilityGrid, the
// legend image, malformed messages.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "vegetation_nav/ros/grid_conversions.hpp"

using namespace vegetation_nav;

namespace {

/// 4 m x 4 m window at 5 cm around the origin; ground at 0, a 5 cm bump (0.5-0.7 m), a 20 cm
/// box.
TraversabilityGrid makeGrid() {
  TraversabilityGridConfig c;
  c.resolution_m = 0.05;
  c.size_cells = 80;
  TraversabilityGrid g(c);
  std::vector<Eigen::Vector3f> pts;
  for (double x = 0.0125; x < 1.5; x += 0.025)
    for (double y = -0.5; y < 0.5; y += 0.025) {
      double z = 0.0;
      if (x > 0.5 && x < 0.7) z = 0.05;
      if (x > 1.0 && x < 1.2 && y > 0.0 && y < 0.2) z = 0.2;
      pts.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
    }
  EXPECT_TRUE(g.update(pts, Eigen::Isometry3d::Identity()));
  return g;
}

/// Query points are cell centres: a point on a cell border may fall either way in floating point.
int8_t cellAt(const GridLayer& l, double x, double y) {
  const int ix = static_cast<int>(std::floor((x - l.origin_x) / l.resolution));
  const int iy = static_cast<int>(std::floor((y - l.origin_y) / l.resolution));
  return l.cells[static_cast<std::size_t>(iy) * l.width + ix];
}

}  // namespace

TEST(GridConversions, IndexLayerRoundTrip) {
  const TraversabilityGrid g = makeGrid();
  GridLayer l;
  indexLayer(g, TraversabilityLayer::IndexAbs, "odom", 12.5, &l);
  ASSERT_TRUE(l.valid());
  EXPECT_EQ(l.width, 80u);
  EXPECT_DOUBLE_EQ(l.origin_x, g.originX());
  EXPECT_EQ(cellAt(l, 0.325, 0.025), 0);        // flat ground: index 1 -> free
  EXPECT_EQ(cellAt(l, 0.575, 0.025), 50);      // 5 cm with phi = 10 cm: index 0.5
  EXPECT_EQ(cellAt(l, 1.125, 0.125), 100);       // the box: above phi
  EXPECT_EQ(cellAt(l, -0.975, 1.525), kLayerUnknown);  // never observed
  nav_msgs::OccupancyGrid msg;
  std::string why;
  ASSERT_TRUE(toMsg(l, &msg, &why)) << why;
  EXPECT_EQ(msg.header.frame_id, "odom");
  EXPECT_DOUBLE_EQ(msg.header.stamp.toSec(), 12.5);
  EXPECT_FLOAT_EQ(msg.info.resolution, 0.05f);
  EXPECT_DOUBLE_EQ(msg.info.origin.position.x, g.originX());
  EXPECT_DOUBLE_EQ(msg.info.origin.orientation.w, 1.0);
  ASSERT_EQ(msg.data.size(), 80u * 80u);
  GridLayer back;
  ASSERT_TRUE(fromMsg(msg, &back, &why)) << why;
  EXPECT_EQ(back.frame_id, l.frame_id);
  EXPECT_DOUBLE_EQ(back.stamp, l.stamp);
  EXPECT_NEAR(back.resolution, l.resolution, 1e-8);  // float32 on the wire
  EXPECT_DOUBLE_EQ(back.origin_x, l.origin_x);
  EXPECT_DOUBLE_EQ(back.origin_y, l.origin_y);
  EXPECT_EQ(back.width, l.width);
  EXPECT_EQ(back.height, l.height);
  EXPECT_EQ(back.cells, l.cells);

  // Method 2: the bump's rim, not its top... and no neighbour means unknown.
  GridLayer rel;
  indexLayer(g, TraversabilityLayer::IndexRel, "odom", 12.5, &rel);
  EXPECT_EQ(cellAt(rel, 0.325, 0.025), 0);
  EXPECT_EQ(cellAt(rel, 0.975, 0.125), 100);  // next to the box
}

TEST(GridConversions, ClassLayerAndLegendImage) {
  const TraversabilityGrid g = makeGrid();
  // A network that knows: flat = navigable, a few cm = grass, high = obstacle.
  std::vector<TerrainPattern> train;
  for (int i = 0; i < 60; ++i) {
    const float u = static_cast<float>(i) / 60.f;
    train.push_back({0.004f * u, 0.004f * u, TerrainClass::Navigable});
    train.push_back({0.04f + 0.02f * u, 0.004f * u, TerrainClass::PartiallyNavigable});
    train.push_back({0.15f + 0.2f * u, 0.2f * u, TerrainClass::NonNavigable});
  }
  TerrainMlpConfig mc;
  mc.epochs = 300;
  TerrainMlp mlp;
  std::string why;
  ASSERT_TRUE(TerrainMlp::train(train, {}, mc, &mlp, nullptr, nullptr, &why)) << why;
  GridLayer classes;
  uint64_t counts[kTerrainClasses + 1];
  classLayer(g, mlp, "odom", 1.0, &classes, counts);
  EXPECT_EQ(cellAt(classes, 0.325, 0.025), kClassNavigable);
  EXPECT_EQ(cellAt(classes, 0.575, -0.175), kClassPartiallyNavigable);
  EXPECT_EQ(cellAt(classes, 1.125, 0.125), kClassNonNavigable);
  EXPECT_EQ(cellAt(classes, -0.975, 1.525), kLayerUnknown);
  EXPECT_EQ(counts[0] + counts[1] + counts[2] + counts[3], g.observedCells());
  EXPECT_GT(counts[0], counts[2]);
  nav_msgs::OccupancyGrid msg;
  ASSERT_TRUE(toMsg(classes, &msg, &why)) << why;
  GridLayer back;
  ASSERT_TRUE(fromMsg(msg, &back, &why)) << why;
  EXPECT_EQ(back.cells, classes.cells);

  std::vector<uint8_t> rgb;
  uint32_t w = 0, h = 0;
  legendImage(g, &classes, &rgb, &w, &h);
  ASSERT_EQ(rgb.size(), 80u * 80u * 3u);
  // The box cell (1.125, 0.125): column (1.1 - origin) / res, row counted from the top.
  auto pixel = [&](double x, double y) {
    const std::size_t ix = static_cast<std::size_t>(std::floor((x - g.originX()) / 0.05));
    const std::size_t iy = static_cast<std::size_t>(std::floor((y - g.originY()) / 0.05));
    const uint8_t* p = &rgb[((h - 1 - iy) * w + ix) * 3];
    return std::array<int, 3>{p[0], p[1], p[2]};
  };
  EXPECT_GT(pixel(1.125, 0.125)[0], 200);    // red: non-navigable
  EXPECT_GT(pixel(0.325, 0.025)[1], 150);   // green: navigable
  EXPECT_GT(pixel(0.575, -0.175)[2], 200);  // blue: partially navigable (grass)
  EXPECT_EQ(pixel(-0.975, 1.525)[0], 96);    // grey: unobserved
  sensor_msgs::Image img;
  ASSERT_TRUE(toImageMsg(rgb, w, h, "odom", 1.0, &img, &why)) << why;
  EXPECT_EQ(img.encoding, "rgb8");
  EXPECT_EQ(img.step, 80u * 3u);
  EXPECT_EQ(img.data.size(), rgb.size());
  EXPECT_FALSE(toImageMsg(rgb, w + 1, h, "odom", 1.0, &img, &why));
  // Without classes: method-1 tones (a 5 cm bump is half way from green to red).
  legendImage(g, nullptr, &rgb, &w, &h);
  EXPECT_NEAR(pixel(0.575, 0.025)[0], 110, 2);
  EXPECT_NEAR(pixel(0.575, 0.025)[1], 90, 2);
}

TEST(GridConversions, RefusesMalformedGrids) {
  GridLayer l;
  l.width = 3;
  l.height = 2;
  l.cells.assign(5, 0);
  nav_msgs::OccupancyGrid msg;
  std::string why;
  EXPECT_FALSE(toMsg(l, &msg, &why));
  EXPECT_NE(why.find("width * height"), std::string::npos);
  l.cells.assign(6, 0);
  l.resolution = 0.0;
  EXPECT_FALSE(toMsg(l, &msg, &why));
  l.resolution = 0.1;
  ASSERT_TRUE(toMsg(l, &msg, &why)) << why;
  GridLayer back;
  nav_msgs::OccupancyGrid bad = msg;
  bad.data.pop_back();
  EXPECT_FALSE(fromMsg(bad, &back, &why));
  bad = msg;
  bad.info.origin.orientation.z = std::sin(0.2);
  bad.info.origin.orientation.w = std::cos(0.2);
  EXPECT_FALSE(fromMsg(bad, &back, &why));
  EXPECT_NE(why.find("rotated"), std::string::npos);
  bad = msg;
  bad.info.origin.position.x = NAN;
  EXPECT_FALSE(fromMsg(bad, &back, &why));
  bad = msg;
  bad.info.resolution = -1.f;
  EXPECT_FALSE(fromMsg(bad, &back, &why));
  EXPECT_TRUE(fromMsg(msg, &back, &why)) << why;
}
