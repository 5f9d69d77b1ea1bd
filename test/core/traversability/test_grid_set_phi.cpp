// TraversabilityGrid::setPhi (dynamic_reconfigure of phi_m): the cells stay, their indices
// follow the new phi, and a phi the config refuses changes nothing.
#include <gtest/gtest.h>

#include "vegetation_nav/core/traversability/traversability_grid.hpp"

using namespace vegetation_nav;

TEST(TraversabilityGridSetPhi, KeepsCellsAndRemapsIndices) {
  TraversabilityGridConfig c;
  c.size_cells = 100;
  TraversabilityGrid g(c);
  // A 5 cm step at x = 1 m, flat ground elsewhere.
  std::vector<Eigen::Vector3f> pts = {{0.52f, 0.02f, 0.0f}, {1.02f, 0.02f, 0.05f}};
  ASSERT_TRUE(g.update(pts, Eigen::Isometry3d::Identity()));
  const std::size_t cells = g.observedCells();
  TraversabilityCell cell;
  ASSERT_TRUE(g.cellAt(1.02, 0.02, &cell));
  EXPECT_NEAR(cell.index_abs, 0.5f, 1e-4);  // 1 - 0.05 / 0.10
  std::string why;
  ASSERT_TRUE(g.setPhi(0.2, &why)) << why;
  EXPECT_EQ(g.config().phi_m, 0.2);
  EXPECT_EQ(g.observedCells(), cells);
  ASSERT_TRUE(g.cellAt(1.02, 0.02, &cell));
  EXPECT_NEAR(cell.index_abs, 0.75f, 1e-4);  // 1 - 0.05 / 0.20
  EXPECT_FALSE(g.setPhi(0.0, &why));
  EXPECT_FALSE(why.empty());
  EXPECT_FALSE(g.setPhi(std::nan(""), &why));
  EXPECT_EQ(g.config().phi_m, 0.2);
  ASSERT_TRUE(g.cellAt(1.02, 0.02, &cell));
  EXPECT_NEAR(cell.index_abs, 0.75f, 1e-4);
}
