// DrivenPath / scorePolyline: the driven path's length and its metres over truth vegetation
// (evaluate_navigation's share_on_vegetation).
#include <gtest/gtest.h>

#include "vegetation_nav/core/evaluation/driven_path.hpp"

using namespace vegetation_nav;

namespace {
// 20 m x 10 m of asphalt from (0, 0); grass on x in [5, 8) (a 3 m wide strip across).
sim::World stripWorld() {
  sim::World w(0, 0, 400, 200, 0.05, Material::Asphalt);
  w.fillRect(5.0, 0.0, 8.0, 10.0, Material::Grass, 0.0);
  w.finalize();
  return w;
}
}  // namespace

TEST(DrivenPath, LengthAndMetresOverGrass) {
  const sim::World w = stripWorld();
  const DrivenPathScore across = scorePolyline({{1.0, 5.0}, {15.0, 5.0}}, w);
  EXPECT_NEAR(across.length_m, 14.0, 1e-9);
  EXPECT_NEAR(across.vegetation_m, 3.0, 0.05);
  EXPECT_NEAR(across.vegetationShare(), 3.0 / 14.0, 0.005);
  // along the street only: nothing on grass; a diagonal through the strip: 3 m / cos(45)
  EXPECT_EQ(scorePolyline({{1.0, 1.0}, {4.0, 9.0}}, w).vegetation_m, 0.0);
  const DrivenPathScore diag = scorePolyline({{4.0, 1.0}, {9.0, 6.0}}, w);
  EXPECT_NEAR(diag.vegetation_m, 3.0 * std::sqrt(2.0), 0.05);
  EXPECT_EQ(scorePolyline({}, w).vegetationShare(), 0.0);
}

TEST(DrivenPath, JitterAtRestAddsNoLengthAndNonFiniteIsIgnored) {
  const sim::World w = stripWorld();
  DrivenPath p(0.05);
  p.add(1.0, 5.0);
  for (int i = 0; i < 100; ++i) p.add(1.0 + 0.01 * (i % 2), 5.0);  // standing still
  p.add(std::nan(""), 5.0);
  p.add(3.0, 5.0);
  EXPECT_EQ(p.points().size(), 2u);
  EXPECT_NEAR(p.score(w).length_m, 2.0, 1e-9);
  p.add(6.0, 5.0);
  EXPECT_NEAR(p.score(w).vegetation_m, 1.0, 0.05);
}
