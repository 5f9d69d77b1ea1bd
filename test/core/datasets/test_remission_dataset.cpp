// simulateSweeps' truth: a return whose footprint straddled a lawn edge (core/sim/footprint.hpp)
// belongs to neither class, so its point's truth is Material::None (and is counted); every
// other point keeps the material its beam hit.
#include <gtest/gtest.h>

#include "vegetation_nav/core/datasets/remission_dataset.hpp"
#include "vegetation_nav/core/vibration/vibration_classifier.hpp"  // findPackageFile

using namespace vegetation_nav;

TEST(RemissionDataset, LawnEdgeReturnsHaveNoClass) {
  SimSweepConfig c;
  c.scenario = "training";  // lawns, paths and grass-grown tile joints
  c.seed = 11;
  c.duration = 40.0;
  c.canopy_file = findPackageFile("config/sim_canopy_edges.yaml");
  uint64_t points = 0, none = 0, vegetation = 0, street = 0;
  SimSweepInfo info;
  std::string err;
  ASSERT_TRUE(simulateSweeps(
      c,
      [&](const Sweep& sw, const std::vector<Material>& truth) {
        ASSERT_EQ(truth.size(), sw.points.size());
        for (std::size_t k = 0; k < truth.size(); ++k) {
          if (!sw.points[k].valid()) continue;  // no return
          const Material m = truth[k];
          ++points;
          none += m == Material::None;
          vegetation += isVegetation(m);
          street += isStreet(m);
        }
      },
      &info, &err))
      << err;
  ASSERT_GT(info.sweeps, 5u);
  ASSERT_GT(points, 100000u);
  EXPECT_GT(vegetation, 10000u);
  EXPECT_GT(street, 10000u);
  // Lawn edges are a small share of the returns, but there are some.
  EXPECT_GT(info.returns_mixed_footprint, 100u);
  EXPECT_LT(info.returns_mixed_footprint, points / 10);
  // Every return hits something: the points without a class are the mixed ones (most of them
  // become sweep points; a few fall outside the assembler's range limits).
  EXPECT_LE(none, info.returns_mixed_footprint);
  EXPECT_GE(none, info.returns_mixed_footprint / 2);

  c.canopy_file = findPackageFile("config/sim_canopy_turbid.yaml");  // no mixing
  SimSweepInfo plain;
  ASSERT_TRUE(simulateSweeps(
      c, [](const Sweep&, const std::vector<Material>&) {}, &plain, &err))
      << err;
  EXPECT_EQ(plain.returns_mixed_footprint, 0u);
  EXPECT_EQ(plain.scans, info.scans);
}
