// VegetationMap::setVegetationClamp (dynamic_reconfigure of the clamps): the map is kept, later
// updates saturate at the new clamp, an invalid pair changes nothing, and the new clamps are
// what a saved file records.
#include <gtest/gtest.h>

#include "vegetation_nav/core/map/vegetation_map.hpp"

using namespace vegetation_nav;

namespace {
Sweep onePoint(float x, float y, float z) {
  Sweep s;
  s.scans = 1;
  s.beams = 1;
  s.frame_id = "odom";
  SweepPoint p;
  p.x = x, p.y = y, p.z = z;
  p.range = 1.0f;
  s.points.push_back(p);
  SweepRow row;
  row.origin[2] = 1.0f;
  s.rows.push_back(row);
  return s;
}
double voxelP(const VegetationMap& m, double x, double y, double z) {
  const VegetationOcTreeNode* n = m.tree().search(x, y, z);
  return n ? m.probability(n->vegetationEvidence()) : -1.0;
}
}  // namespace

TEST(VegetationMapSetClamp, NewClampsApplyToLaterUpdatesAndTheMapIsKept) {
  VegetationMap m{VegetationMapConfig()};
  for (int t = 0; t < 40; ++t) m.insertSweep(onePoint(1.05f, 0.05f, 0.05f), {0.9f}, Eigen::Isometry3d::Identity());
  EXPECT_NEAR(voxelP(m, 1.05, 0.05, 0.05), 0.999, 2e-3);  // saturated at the default clamp
  std::string why;
  ASSERT_TRUE(m.setVegetationClamp(0.1, 0.9, &why)) << why;
  EXPECT_EQ(m.config().vegetation_clamp_max, 0.9);
  EXPECT_GT(voxelP(m, 1.05, 0.05, 0.05), 0.99);  // the voxel is still there, unchanged
  m.insertSweep(onePoint(1.05f, 0.05f, 0.05f), {0.9f}, Eigen::Isometry3d::Identity());
  EXPECT_NEAR(voxelP(m, 1.05, 0.05, 0.05), 0.9, 2e-3);  // clamped at its next update
  EXPECT_NE(m.serialize().find("vegetation_clamp_max: 0.9"), std::string::npos);
  // min above the prior: refused, nothing changes.
  EXPECT_FALSE(m.setVegetationClamp(0.6, 0.9, &why));
  EXPECT_FALSE(why.empty());
  EXPECT_EQ(m.config().vegetation_clamp_min, 0.1);
  EXPECT_FALSE(m.setVegetationClamp(0.1, 1.0, &why));
  EXPECT_EQ(m.config().vegetation_clamp_max, 0.9);
}
