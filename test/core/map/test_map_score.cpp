// scoreMap: a map that matches the truth scores 1 / 1, one that calls the lawn street scores
// recall 0, unseen columns are not scored, and the visitors see what is scored.
#include <gtest/gtest.h>

#include "vegetation_nav/core/map/map_score.hpp"

using namespace vegetation_nav;

namespace {

/// 4 m x 2 m at 0.05 m: street (asphalt) for x < 2, lawn for x >= 2, flat at z = 0.
sim::World halfLawn() {
  sim::World w(0.0, 0.0, 80, 40, 0.05, Material::Asphalt);
  for (int iy = 0; iy < 40; ++iy)
    for (int ix = 40; ix < 80; ++ix) w.setCell(ix, iy, Material::Grass, 0.f);
  return w;
}

/// Ground points at every 0.1 m column centre over [x0, x1) x [0.2, 1.8), laser 1 m above;
/// p_vegetation = p_lawn on x >= 2, p_street elsewhere. Marks the columns seen.
void mapGround(VegetationMap* map, SeenColumns* seen, double x0, double x1, float p_street,
               float p_lawn) {
  Sweep s;
  s.frame_id = "odom";
  std::vector<float> p;
  uint32_t row = 0;
  for (double y = 0.25; y < 1.8; y += 0.1, ++row) {
    uint32_t b = 0;
    for (double x = x0 + 0.05; x < x1; x += 0.1, ++b) {
      SweepPoint pt;
      pt.x = static_cast<float>(x);
      pt.y = static_cast<float>(y);
      pt.z = 0.02f;
      pt.range = 1.5f;
      pt.incidence = 1.0f;
      pt.remission = 100.f;
      pt.beam = b;
      pt.scan = row;
      s.points.push_back(pt);
      p.push_back(x >= 2.0 ? p_lawn : p_street);
      seen->add(*map, x, y, 0.02);
    }
    s.beams = b;
  }
  s.scans = row;
  for (int k = 0; k < 3; ++k) ASSERT_TRUE(map->insertSweep(s, p, Eigen::Isometry3d::Identity()));
  map->updateLayers();
}

}  // namespace

TEST(MapScore, MatchingMapScoresPerfectly) {
  const sim::World w = halfLawn();
  VegetationMap map{VegetationMapConfig()};
  SeenColumns seen;
  mapGround(&map, &seen, 0.2, 3.8, 0.05f, 0.95f);
  std::size_t columns = 0, scored = 0;
  const MapScore s = scoreMap(map, w, seen, MapScoreOptions(),
                              [&](const SurfacePatch&, ColumnState) { ++columns; },
                              [&](const SurfacePatch&, const ColumnTruth&, bool, bool) { ++scored; });
  EXPECT_GT(s.cells.total(), 400u);
  EXPECT_DOUBLE_EQ(s.cells.precision(), 1.0);
  EXPECT_DOUBLE_EQ(s.cells.recall(), 1.0);
  EXPECT_EQ(scored, s.cells.total());
  EXPECT_GE(columns, scored);
  EXPECT_EQ(s.off_ground, 0u);
  EXPECT_NE(s.report().find("map_precision: 1.000000"), std::string::npos) << s.report();
}

TEST(MapScore, LawnCalledStreetHasNoRecall) {
  const sim::World w = halfLawn();
  VegetationMap map{VegetationMapConfig()};
  SeenColumns seen;
  mapGround(&map, &seen, 0.2, 3.8, 0.05f, 0.05f);
  const MapScore s = scoreMap(map, w, seen);
  EXPECT_GT(s.cells.fn, 150u);
  EXPECT_EQ(s.cells.tp, 0u);
  EXPECT_DOUBLE_EQ(s.cells.recall(), 0.0);
}

TEST(MapScore, OnlySeenColumnsAreScored) {
  const sim::World w = halfLawn();
  VegetationMap map{VegetationMapConfig()};
  SeenColumns all, street_only, none;
  mapGround(&map, &all, 0.2, 3.8, 0.05f, 0.95f);
  mapGround(&map, &street_only, 0.2, 1.8, 0.05f, 0.95f);
  const MapScore s = scoreMap(map, w, street_only);
  EXPECT_GT(s.cells.total(), 0u);
  EXPECT_LT(s.cells.total(), scoreMap(map, w, all).cells.total());
  EXPECT_EQ(s.cells.tp + s.cells.fn, 0u) << "no lawn column was seen";
  EXPECT_EQ(scoreMap(map, w, none).cells.total(), 0u);
}
