// VegetationOcTree / VegetationMap: eq. 12, pruning, surfaces, layers, file I/O, bad input.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <thread>

#include "vegetation_nav/core/io/atomic_file.hpp"
#include "vegetation_nav/core/map/vegetation_map.hpp"

using namespace vegetation_nav;

namespace {

const float kNaN = std::numeric_limits<float>::quiet_NaN();

/// A one-line sweep (laser at `origin`) through the given points.
Sweep lineSweep(const std::vector<Eigen::Vector3f>& pts, const Eigen::Vector3f& origin = {0, 0, 1}) {
  Sweep s;
  s.scans = 1;
  s.beams = static_cast<uint32_t>(pts.size());
  s.frame_id = "odom";
  for (std::size_t i = 0; i < pts.size(); ++i) {
    SweepPoint p;
    p.x = pts[i].x();
    p.y = pts[i].y();
    p.z = pts[i].z();
    p.range = (pts[i] - origin).norm();
    p.beam = static_cast<uint32_t>(i);
    s.points.push_back(p);
  }
  SweepRow row;
  row.origin[0] = origin.x();
  row.origin[1] = origin.y();
  row.origin[2] = origin.z();
  s.rows.push_back(row);
  return s;
}

/// Eq. 12 exactly as printed in the paper (probabilities, no log-odds).
double eq12(double p_prev, double p_z, double prior) {
  return 1.0 / (1.0 + (1.0 - p_z) / p_z * (1.0 - p_prev) / p_prev * prior / (1.0 - prior));
}

const VegetationOcTreeNode* voxel(const VegetationMap& m, double x, double y, double z) {
  return m.tree().search(x, y, z);
}

double voxelP(const VegetationMap& m, double x, double y, double z) {
  const VegetationOcTreeNode* n = voxel(m, x, y, z);
  return n ? m.probability(n->vegetationEvidence()) : -1.0;
}

std::string tmpDir() {
  char tmpl[] = "/tmp/test_vegetation_map_XXXXXX";
  const char* d = mkdtemp(tmpl);
  return d ? d : "/tmp";
}

/// A map with some structure: ground with grass and street, a wall, ray casting on.
void fillMap(VegetationMap* m, int sweeps, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-3.f, 3.f);
  for (int s = 0; s < sweeps; ++s) {
    std::vector<Eigen::Vector3f> pts;
    std::vector<float> p;
    for (int i = 0; i < 400; ++i) {
      const float x = u(rng), y = u(rng);
      pts.emplace_back(x, y, 0.02f);
      p.push_back(x > 0 ? 0.9f : 0.1f);
    }
    for (int i = 0; i < 100; ++i) {
      pts.emplace_back(3.5f, u(rng), 1.0f + 0.5f * u(rng) / 3.f);
      p.push_back(0.5f);
    }
    m->insertSweep(lineSweep(pts, Eigen::Vector3f(0.1f * s, 0, 1)), p, Eigen::Isometry3d::Identity());
  }
  m->updateLayers();
}

std::string readAll(const std::string& path) {
  std::string s, err;
  readFile(path, &s, &err);
  return s;
}

void writeAll(const std::string& path, const std::string& data) {
  std::ofstream f(path, std::ios::binary);
  f << data;
}

}  // namespace

// ------------------------------------------------------------------------------ eq. 12

TEST(VegetationMapEq12, RepeatedObservationsFollowEq12AndConverge) {
  VegetationMapConfig c;
  c.vegetation_clamp_min = 1e-6;
  c.vegetation_clamp_max = 1 - 1e-6;
  VegetationMap m(c);
  double expected = 0.5;
  for (int t = 0; t < 12; ++t) {
    m.insertSweep(lineSweep({{1.05f, 0.05f, 0.05f}}), {0.7f}, Eigen::Isometry3d::Identity());
    expected = eq12(expected, 0.7, 0.5);
    EXPECT_NEAR(voxelP(m, 1.05, 0.05, 0.05), expected, 2e-3) << "after " << t + 1;
  }
  EXPECT_GT(voxelP(m, 1.05, 0.05, 0.05), 0.99);  // converges towards vegetation
  EXPECT_EQ(voxel(m, 1.05, 0.05, 0.05)->count(), 12);
  // street evidence converges the other way
  for (int t = 0; t < 30; ++t)
    m.insertSweep(lineSweep({{1.05f, 0.05f, 0.05f}}), {0.2f}, Eigen::Isometry3d::Identity());
  EXPECT_LT(voxelP(m, 1.05, 0.05, 0.05), 0.01);
}

TEST(VegetationMapEq12, SeveralPointsOfOneSweepAreSeveralObservations) {
  VegetationMapConfig c;
  c.vegetation_clamp_max = 1 - 1e-6;
  VegetationMap m(c);
  m.insertSweep(lineSweep({{0.01f, 0.01f, 0.01f}, {0.05f, 0.05f, 0.05f}, {0.09f, 0.02f, 0.03f}}),
                {0.8f, 0.8f, 0.6f}, Eigen::Isometry3d::Identity());
  const double e = eq12(eq12(eq12(0.5, 0.8, 0.5), 0.8, 0.5), 0.6, 0.5);
  EXPECT_NEAR(voxelP(m, 0.05, 0.05, 0.05), e, 2e-3);
  EXPECT_EQ(voxel(m, 0.05, 0.05, 0.05)->count(), 3);
  // ... but one occupancy hit per voxel per sweep (OctoMap's discretized insertion)
  EXPECT_NEAR(voxel(m, 0.05, 0.05, 0.05)->getLogOdds(), m.tree().getProbHitLog(), 1e-6);
  EXPECT_EQ(m.stats().voxel_hit_updates, 1u);
}

TEST(VegetationMapEq12, PriorIsNeutral) {
  VegetationMap m{VegetationMapConfig()};
  for (int t = 0; t < 5; ++t)
    m.insertSweep(lineSweep({{2.05f, 0.05f, 0.05f}}), {0.5f}, Eigen::Isometry3d::Identity());
  const VegetationOcTreeNode* n = voxel(m, 2.05, 0.05, 0.05);
  ASSERT_NE(n, nullptr);
  EXPECT_EQ(n->vegetationRaw(), 0);
  EXPECT_EQ(n->count(), 0);                    // no evidence: occupancy only
  EXPECT_GT(n->getOccupancy(), 0.9);           // occupancy did get 5 hits
  EXPECT_EQ(m.stats().points_no_evidence, 5u);
  EXPECT_DOUBLE_EQ(voxelP(m, 2.05, 0.05, 0.05), 0.5);
}

TEST(VegetationMapEq12, ConfigurablePriorFollowsEq12) {
  VegetationMapConfig c;
  c.prior = 0.3;
  c.vegetation_clamp_min = 1e-4;
  c.vegetation_clamp_max = 1 - 1e-4;
  VegetationMap m(c);
  // p == prior exactly: no evidence
  m.insertSweep(lineSweep({{0.05f, 0.05f, 0.05f}}), {0.3f}, Eigen::Isometry3d::Identity());
  EXPECT_EQ(voxel(m, 0.05, 0.05, 0.05)->count(), 0);
  EXPECT_NEAR(voxelP(m, 0.05, 0.05, 0.05), 0.3, 1e-6);
  double expected = 0.3;
  for (float pz : {0.6f, 0.6f, 0.2f, 0.9f}) {
    m.insertSweep(lineSweep({{0.05f, 0.05f, 0.05f}}), {pz}, Eigen::Isometry3d::Identity());
    expected = eq12(expected, pz, 0.3);
    EXPECT_NEAR(voxelP(m, 0.05, 0.05, 0.05), expected, 2e-3);
  }
}

TEST(VegetationMapEq12, ClampKeepsTheMapAdaptive) {
  auto flips_after = [](double clamp) {
    VegetationMapConfig c;
    c.vegetation_clamp_min = 1 - clamp;
    c.vegetation_clamp_max = clamp;
    VegetationMap m(c);
    for (int t = 0; t < 200; ++t)
      m.insertSweep(lineSweep({{0.05f, 0.05f, 0.05f}}), {0.95f}, Eigen::Isometry3d::Identity());
    EXPECT_NEAR(voxelP(m, 0.05, 0.05, 0.05), clamp, 1e-3);  // stays at the clamp
    int n = 0;
    while (voxelP(m, 0.05, 0.05, 0.05) >= 0.5 && n < 1000) {
      m.insertSweep(lineSweep({{0.05f, 0.05f, 0.05f}}), {0.05f}, Eigen::Isometry3d::Identity());
      ++n;
    }
    return n;
  };
  // logit(0.99) = 4.6 < 2 * logit(0.95) = 5.9: two contrary views undo 200 agreeing ones.
  const int clamped = flips_after(0.99), loose = flips_after(1 - 1e-12);
  EXPECT_EQ(clamped, 2);
  // With a clamp at logit 27.6 it takes ten (without any, 200 views would take 200).
  EXPECT_EQ(loose, 10);
}

// ---------------------------------------------------------------------------------- tree

TEST(VegetationOcTree, NodeIsCompactAndTypeRegistered) {
  EXPECT_EQ(sizeof(VegetationOcTreeNode), 16u);
  octomap::AbstractOcTree* t = octomap::AbstractOcTree::createTree("VegetationOcTree", 0.1);
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->getTreeType(), "VegetationOcTree");
  EXPECT_NE(dynamic_cast<VegetationOcTree*>(t), nullptr);
  delete t;
}

TEST(VegetationOcTree, PruningKeepsVegetationData) {
  VegetationOcTree tree(0.1);
  // The 8 voxels of one parent (keys differing in the lowest bit), identical data.
  const octomap::OcTreeKey base(32768, 32768, 32768);
  std::vector<octomap::OcTreeKey> keys;
  for (int i = 0; i < 8; ++i)
    keys.emplace_back(base[0] + (i & 1), base[1] + ((i >> 1) & 1), base[2] + ((i >> 2) & 1));
  for (const auto& k : keys) {
    tree.updateNode(k, true);
    tree.updateVegetation(k, 2.0f, 3);
  }
  const std::size_t pruned_size = tree.size();
  const VegetationOcTreeNode* n = tree.search(keys[5]);
  ASSERT_NE(n, nullptr);
  EXPECT_EQ(tree.getNumLeafNodes(), 1u);  // one pruned leaf stands for all eight
  EXPECT_NEAR(n->vegetationEvidence(), 2.0f, 1e-3);
  EXPECT_EQ(n->count(), 3);
  // Updating one child expands the parent: the seven others keep their vegetation data.
  tree.updateVegetation(keys[0], -1.0f, 1);
  EXPECT_GT(tree.size(), pruned_size);
  for (int i = 1; i < 8; ++i) {
    const VegetationOcTreeNode* c = tree.search(keys[i]);
    ASSERT_NE(c, nullptr);
    EXPECT_NEAR(c->vegetationEvidence(), 2.0f, 1e-3) << i;
    EXPECT_EQ(c->count(), 3);
    EXPECT_NEAR(c->getLogOdds(), tree.search(keys[0])->getLogOdds(), 1e-6);
  }
  EXPECT_NEAR(tree.search(keys[0])->vegetationEvidence(), 1.0f, 1e-3);
  EXPECT_EQ(tree.search(keys[0])->count(), 4);
  // Equal occupancy, different vegetation: not collapsible (ColorOcTree would prune here).
  tree.prune();
  EXPECT_EQ(tree.getNumLeafNodes(), 8u);
  // The parent summarizes its children: mean evidence, max count.
  const VegetationOcTreeNode* parent = tree.search(keys[1], tree.getTreeDepth() - 1);
  ASSERT_NE(parent, nullptr);
  EXPECT_NEAR(parent->vegetationEvidence(), (7 * 2.0f + 1.0f) / 8, 2e-3);
  EXPECT_EQ(parent->count(), 4);
  // Make them equal again: OctoMap's generic prune() collapses them and keeps the data.
  tree.updateVegetation(keys[0], 1.0f, 0);
  tree.search(keys[0])->setCount(3);
  tree.prune();
  EXPECT_EQ(tree.getNumLeafNodes(), 1u);
  EXPECT_NEAR(tree.search(keys[7])->vegetationEvidence(), 2.0f, 1e-3);
}

TEST(VegetationOcTree, BatchUpdateMatchesOctomapUpdateNode) {
  // The same voxel updates through applyBatch (one descent) and through OctoMap's own
  // updateNode (one descent per voxel) give the same occupancy everywhere.
  VegetationMapConfig c;
  c.ray_casting = true;
  VegetationMap m(c);
  octomap::OcTree ref(0.1);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-4.f, 4.f);
  for (int s = 0; s < 20; ++s) {
    std::vector<Eigen::Vector3f> pts;
    for (int i = 0; i < 300; ++i) pts.emplace_back(u(rng), u(rng), 0.25f * u(rng));
    const Eigen::Vector3f origin(0.2f * s, 0.1f, 1.2f);
    m.insertSweep(lineSweep(pts, origin), std::vector<float>(pts.size(), 0.5f),
                  Eigen::Isometry3d::Identity());
    octomap::Pointcloud cloud;
    for (const auto& p : pts) cloud.push_back(p.x(), p.y(), p.z());
    // one hit per voxel per cloud (OctoMap's key sets), rays to the true end points
    ref.insertPointCloud(cloud, octomap::point3d(origin.x(), origin.y(), origin.z()), -1, false,
                         false);
  }
  std::size_t compared = 0;
  for (auto it = ref.begin_leafs(), e = ref.end_leafs(); it != e; ++it) {
    const VegetationOcTreeNode* n = m.tree().search(it.getKey(), it.getDepth());
    ASSERT_NE(n, nullptr);
    EXPECT_FLOAT_EQ(n->getLogOdds(), it->getLogOdds());
    ++compared;
  }
  EXPECT_GT(compared, 1000u);
  EXPECT_EQ(m.tree().getNumLeafNodes(), ref.getNumLeafNodes());
}

// ------------------------------------------------------------------------------ surfaces

TEST(VegetationMapSurfaces, TableOverGrassGivesTwoPatches) {
  VegetationMapConfig c;
  c.transition_guard = false;  // one made-up line through grass and table: evidence of each point
  VegetationMap m(c);
  std::vector<Eigen::Vector3f> pts;
  std::vector<float> p;
  for (int t = 0; t < 3; ++t) {
    pts = {{0.55f, 0.55f, 0.05f}, {0.55f, 0.55f, 0.15f}, {0.55f, 0.55f, 0.75f},
           {0.65f, 0.55f, 0.05f}};
    p = {0.9f, 0.9f, 0.1f, 0.2f};
    m.insertSweep(lineSweep(pts), p, Eigen::Isometry3d::Identity());
  }
  std::vector<SurfacePatch> s;
  m.extractSurfaces(0.5, 0.5, 0.6, 0.6, &s);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_NEAR(s[0].z, 0.15, 1e-5);      // grass run: voxels 0.05 and 0.15
  EXPECT_NEAR(s[0].depth, 0.2, 1e-5);
  EXPECT_GT(s[0].p_vegetation, 0.99);
  EXPECT_EQ(s[0].count, 6u);
  EXPECT_NEAR(s[1].z, 0.75, 1e-5);      // table top
  EXPECT_NEAR(s[1].depth, 0.1, 1e-5);
  EXPECT_LT(s[1].p_vegetation, 0.01);
  EXPECT_NEAR(s[0].x, 0.55, 1e-5);
  ColumnState st;
  EXPECT_EQ(m.drivablePatch(s.data(), s.size(), &st), 0);
  EXPECT_EQ(st, ColumnState::Obstacle);  // 0.5 m under the table < robot height 1 m
  // The neighbouring column holds only ground.
  s.clear();
  m.extractSurfaces(0.6, 0.5, 0.7, 0.6, &s);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_NEAR(s[0].z, 0.05, 1e-5);
  // A low robot fits under the table; a bridge 4 m up leaves the path drivable too.
  VegetationMapConfig low = c;
  low.robot_height_m = 0.4;
  VegetationMap lm(low);
  for (int t = 0; t < 3; ++t) lm.insertSweep(lineSweep(pts), p, Eigen::Isometry3d::Identity());
  s.clear();
  lm.extractSurfaces(0.5, 0.5, 0.6, 0.6, &s);
  ASSERT_EQ(s.size(), 2u);
  lm.drivablePatch(s.data(), s.size(), &st);
  EXPECT_EQ(st, ColumnState::Surface);
  lm.updateLayers();
  int ix, iy;
  ASSERT_TRUE(lm.layers().vegetation.cellOf(0.55, 0.55, &ix, &iy));
  EXPECT_GE(lm.layers().vegetation.at(ix, iy), 99);
  EXPECT_NEAR(lm.layers().elevation.at(ix, iy), 0.15, 1e-5);
}

TEST(VegetationMapSurfaces, SmallGapsMergeLargeGapsSplit) {
  VegetationMap m{VegetationMapConfig()};  // surface_min_gap_m = 0.2: one empty voxel merges
  m.insertSweep(lineSweep({{0.05f, 0.05f, 0.05f}, {0.05f, 0.05f, 0.25f}, {0.05f, 0.05f, 0.55f}}),
                {0.5f, 0.5f, 0.5f}, Eigen::Isometry3d::Identity());
  std::vector<SurfacePatch> s;
  m.extractSurfaces(0, 0, 0.1, 0.1, &s);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_NEAR(s[0].z, 0.25, 1e-5);
  EXPECT_NEAR(s[0].depth, 0.3, 1e-5);
  EXPECT_NEAR(s[1].z, 0.55, 1e-5);
  EXPECT_EQ(s[0].count, 0u);
  EXPECT_FLOAT_EQ(s[0].p_vegetation, 0.5f);
}

// -------------------------------------------------------------------------------- layers

TEST(VegetationMapLayers, CostVegetationStepsAndDirtyRegion) {
  VegetationMapConfig c;
  c.vegetation_cost_max = 80;
  VegetationMap m(c);
  std::vector<Eigen::Vector3f> pts;
  std::vector<float> p;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 10; ++j) {
      const float x = 0.05f + 0.1f * i, y = 0.05f + 0.1f * j;
      // a 0.3 m step at x = 1.5: the upper level
      pts.emplace_back(x, y, i >= 15 ? 0.35f : 0.05f);
      p.push_back(i < 5 ? 0.95f : 0.05f);
    }
  m.insertSweep(lineSweep(pts), p, Eigen::Isometry3d::Identity());
  EXPECT_GT(m.updateLayers(), 0u);
  const MapLayers& L = m.layers();
  int ix, iy;
  ASSERT_TRUE(L.cost.cellOf(0.25, 0.45, &ix, &iy));
  EXPECT_EQ(L.vegetation.at(ix, iy), 95);
  EXPECT_EQ(L.cost.at(ix, iy), 76);  // 80 * 0.95
  ASSERT_TRUE(L.cost.cellOf(0.95, 0.45, &ix, &iy));
  EXPECT_EQ(L.vegetation.at(ix, iy), 5);
  EXPECT_EQ(L.cost.at(ix, iy), 4);
  ASSERT_TRUE(L.cost.cellOf(1.45, 0.45, &ix, &iy));
  EXPECT_EQ(L.cost.at(ix, iy), 100);  // next to the step
  ASSERT_TRUE(L.cost.cellOf(1.55, 0.45, &ix, &iy));
  EXPECT_EQ(L.cost.at(ix, iy), 100);
  EXPECT_NEAR(L.elevation.at(ix, iy), 0.35, 1e-5);
  ASSERT_TRUE(L.cost.cellOf(1.85, 0.45, &ix, &iy));
  EXPECT_EQ(L.cost.at(ix, iy), 4);
  ASSERT_TRUE(L.cost.cellOf(0.95, 1.45, &ix, &iy));  // never observed
  EXPECT_EQ(L.cost.at(ix, iy), -1);
  EXPECT_EQ(L.vegetation.at(ix, iy), -1);
  EXPECT_TRUE(std::isnan(L.elevation.at(ix, iy)));
  // Nothing changed: nothing recomputed.
  EXPECT_EQ(m.updateLayers(), 0u);
  // Far away, 20 m: only that region is recomputed, the grid grows and keeps the old cells.
  const uint64_t cells_before = m.stats().layer_cells;
  m.insertSweep(lineSweep({{20.05f, 0.05f, 0.05f}}), {0.95f}, Eigen::Isometry3d::Identity());
  EXPECT_EQ(m.updateLayers(), 256u);  // one 16 x 16 tile
  EXPECT_EQ(m.stats().layer_cells - cells_before, 256u);
  ASSERT_TRUE(L.cost.cellOf(20.05, 0.05, &ix, &iy));
  EXPECT_EQ(L.vegetation.at(ix, iy), 95);
  ASSERT_TRUE(L.cost.cellOf(0.25, 0.45, &ix, &iy));
  EXPECT_EQ(L.cost.at(ix, iy), 76);
  // A lethal-vegetation robot.
  VegetationMapConfig strict = c;
  strict.vegetation_lethal_probability = 0.9;
  VegetationMap sm(strict);
  sm.insertSweep(lineSweep(pts), p, Eigen::Isometry3d::Identity());
  sm.updateLayers();
  ASSERT_TRUE(sm.layers().cost.cellOf(0.25, 0.45, &ix, &iy));
  EXPECT_EQ(sm.layers().cost.at(ix, iy), 100);
}

// Surface seen but never classified (p == prior: beyond the classifier's range): by default
// its cost is unknown, so the planner treats its vegetation like an unseen cell's, not as the
// prior's 40 (dearer than unseen ground); a step next to it stays lethal.
TEST(VegetationMapLayers, UnclassifiedSurfaceCostsAsUnknown) {
  std::vector<Eigen::Vector3f> pts;
  std::vector<float> p;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 10; ++j) {
      pts.emplace_back(0.05f + 0.1f * i, 0.05f + 0.1f * j, i >= 15 ? 0.35f : 0.05f);
      p.push_back(i < 5 ? 0.95f : 0.5f);  // x >= 0.5: no vegetation evidence
    }
  auto costAt = [&](const VegetationMapConfig& c, double x, int* veg) {
    VegetationMap m(c);
    m.insertSweep(lineSweep(pts), p, Eigen::Isometry3d::Identity());
    m.updateLayers();
    int ix = 0, iy = 0;
    if (!m.layers().cost.cellOf(x, 0.45, &ix, &iy)) {
      ADD_FAILURE() << "x " << x << " is off the layers";
      return -100;
    }
    if (veg) *veg = m.layers().vegetation.at(ix, iy);
    return static_cast<int>(m.layers().cost.at(ix, iy));
  };
  VegetationMapConfig c;
  ASSERT_EQ(c.unclassified_cost, -1);  // the default
  int veg = 0;
  EXPECT_EQ(costAt(c, 0.95, &veg), -1);
  EXPECT_EQ(veg, -1);
  EXPECT_EQ(costAt(c, 0.25, nullptr), 76);   // classified: 80 * 0.95
  EXPECT_EQ(costAt(c, 1.45, nullptr), 100);  // the step
  VegetationMapConfig old = c;
  old.unclassified_cost = 40;  // the prior's cost, as before
  EXPECT_EQ(costAt(old, 0.95, nullptr), 40);
  VegetationMapConfig strict = c;
  strict.vegetation_lethal_probability = 0.5;  // lethal from the prior up: not unclassified
  EXPECT_EQ(costAt(strict, 0.95, nullptr), -1);
  EXPECT_EQ(costAt(strict, 0.25, nullptr), 100);
  VegetationMapConfig bad = c;
  bad.unclassified_cost = -2;
  EXPECT_FALSE(bad.validate(nullptr));
  bad.unclassified_cost = 100;
  EXPECT_FALSE(bad.validate(nullptr));
}

// A 12 cm kerb on 0.1 m voxels: the street (z = -0.01) falls into the voxel below 0, the kerb
// top (z = 0.11) into the one above 0.1, so voxel centres read a 0.2 m step (> max_step 0.15)
// and the face column (street, face, top) a 0.3 m run (>= obstacle_min_height 0.25). The
// measured point heights read both as 12 cm; a 0.5 m box on the kerb stays lethal.
TEST(VegetationMapLayers, SubVoxelHeightsKeepAKerbDrivableAndABoxLethal) {
  VegetationMapConfig c;
  ASSERT_NEAR(c.max_step_m, 0.15, 1e-9);
  ASSERT_NEAR(c.obstacle_min_height_m, 0.25, 1e-9);
  ASSERT_TRUE(c.sub_voxel_heights);  // the default
  VegetationMap m(c);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> noise(-0.004f, 0.004f);
  auto ground = [](float x) {
    if (x >= 2.0f && x < 2.5f) return 0.61f;  // box top
    return x >= 1.0f ? 0.11f : -0.01f;        // kerb at x = 1
  };
  for (int sweep = 0; sweep < 3; ++sweep) {
    std::vector<Eigen::Vector3f> pts;
    for (float x = 0.0125f; x < 3.0f; x += 0.025f)
      for (float y = 0.0125f; y < 0.6f; y += 0.025f) pts.emplace_back(x, y, ground(x) + noise(rng));
    for (float y = 0.0125f; y < 0.6f; y += 0.025f) {
      for (float z = -0.01f; z < 0.11f; z += 0.02f) pts.emplace_back(1.01f, y, z);  // kerb face
      for (float z = 0.11f; z < 0.61f; z += 0.02f) pts.emplace_back(2.01f, y, z);   // box face
    }
    m.insertSweep(lineSweep(pts), std::vector<float>(pts.size(), 0.1f),
                  Eigen::Isometry3d::Identity());
  }
  m.updateLayers();
  const MapLayers& L = m.layers();
  int ix, iy;
  auto cellAt = [&](double x) {
    EXPECT_TRUE(L.cost.cellOf(x, 0.35, &ix, &iy));
  };
  cellAt(0.55);
  EXPECT_NEAR(L.elevation.at(ix, iy), -0.01, 0.005);  // voxel centre: -0.05
  EXPECT_EQ(L.cost.at(ix, iy), 0);                    // street, P(v) at the lower clamp
  for (double x : {0.95, 1.05, 1.15, 1.55}) {         // street edge, face column, kerb top
    cellAt(x);
    EXPECT_EQ(L.state.at(ix, iy), static_cast<uint8_t>(ColumnState::Surface)) << x;
    EXPECT_LT(L.cost.at(ix, iy), 100) << x;
  }
  cellAt(1.55);
  EXPECT_NEAR(L.elevation.at(ix, iy), 0.11, 0.005);  // voxel centre: 0.15
  std::vector<SurfacePatch> s;
  m.extractSurfaces(1.01, 0.31, 1.09, 0.39, &s);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_NEAR(s[0].depth, 0.3, 1e-5);  // three voxels ...
  EXPECT_NEAR(s[0].height, 0.12, 0.01);  // ... of a 12 cm face
  // The box: its face column is an obstacle, its top a lethal step up from the kerb.
  cellAt(2.05);
  EXPECT_EQ(L.state.at(ix, iy), static_cast<uint8_t>(ColumnState::Obstacle));
  EXPECT_EQ(L.cost.at(ix, iy), 100);
  cellAt(1.95);
  EXPECT_EQ(L.cost.at(ix, iy), 100);  // kerb cell next to the box face
  cellAt(2.25);
  EXPECT_NEAR(L.elevation.at(ix, iy), 0.61, 0.005);
  cellAt(2.45);
  EXPECT_EQ(L.cost.at(ix, iy), 100);  // box top at its far edge: 0.5 m down to the kerb
  // After a reload (the file holds no sub-voxel heights) the columns fall back to voxel
  // centres: the kerb reads 0.2 m again until it is observed anew.
  std::string err;
  VegetationMap b(c);
  ASSERT_TRUE(b.deserialize(m.serialize(), "kerb", &err)) << err;
  ASSERT_TRUE(b.layers().cost.cellOf(1.55, 0.35, &ix, &iy));
  EXPECT_NEAR(b.layers().elevation.at(ix, iy), 0.15, 1e-5);
  // Voxel centres only (the map before issue 13): the face column is a 0.3 m obstacle.
  VegetationMapConfig vc;
  vc.sub_voxel_heights = false;
  VegetationMap v(vc);
  std::vector<Eigen::Vector3f> pts;
  for (float y = 0.0125f; y < 0.6f; y += 0.025f) {
    for (float x = 0.8125f; x < 1.3f; x += 0.025f) pts.emplace_back(x, y, ground(x));
    for (float z = -0.01f; z < 0.11f; z += 0.02f) pts.emplace_back(1.01f, y, z);
  }
  v.insertSweep(lineSweep(pts), std::vector<float>(pts.size(), 0.1f), Eigen::Isometry3d::Identity());
  v.updateLayers();
  ASSERT_TRUE(v.layers().cost.cellOf(1.05, 0.35, &ix, &iy));
  EXPECT_EQ(v.layers().state.at(ix, iy), static_cast<uint8_t>(ColumnState::Obstacle));
  EXPECT_EQ(v.columnHeightBytes(), 0u);
}

TEST(VegetationMapLayers, RayCastingClearsAVanishedObstacle) {
  VegetationMapConfig c;
  c.ray_casting = true;
  VegetationMap m(c);
  // An obstacle (a person) at x = 2 seen once, then the ground behind it seen through it.
  m.insertSweep(lineSweep({{2.05f, 0.05f, 0.45f}}, {0.05f, 0.05f, 0.45f}), {0.5f},
                Eigen::Isometry3d::Identity());
  m.updateLayers();
  int ix, iy;
  ASSERT_TRUE(m.layers().state.cellOf(2.05, 0.05, &ix, &iy));
  EXPECT_EQ(m.layers().state.at(ix, iy), static_cast<uint8_t>(ColumnState::Surface));
  for (int t = 0; t < 4; ++t)
    m.insertSweep(lineSweep({{4.05f, 0.05f, 0.45f}}, {0.05f, 0.05f, 0.45f}), {0.5f},
                  Eigen::Isometry3d::Identity());
  m.updateLayers();
  EXPECT_EQ(m.layers().state.at(ix, iy), static_cast<uint8_t>(ColumnState::Unknown));
  EXPECT_EQ(m.layers().cost.at(ix, iy), -1);
  EXPECT_GT(m.stats().voxel_free_updates, 0u);
}

// ------------------------------------------------------------------------------ bad input

TEST(VegetationMapBadInput, BadPointsAreCountedAndSkipped) {
  VegetationMap m{VegetationMapConfig()};
  Sweep s = lineSweep({{0.05f, 0.05f, 0.05f}, {kNaN, 0, 0}, {1.05f, 0.05f, 0.05f},
                       {2.05f, 0.05f, 0.05f}, {3.05f, 0.05f, 0.05f}, {4.05f, 0.05f, 0.05f},
                       {0, std::numeric_limits<float>::infinity(), 0}});
  ASSERT_TRUE(m.insertSweep(s, {0.9f, 0.9f, kNaN, -0.1f, 1.5f, 1.0f, 0.2f},
                            Eigen::Isometry3d::Identity()));
  EXPECT_EQ(m.stats().points, 7u);
  EXPECT_EQ(m.stats().points_invalid, 2u);
  EXPECT_EQ(m.stats().points_bad_probability, 3u);
  EXPECT_EQ(m.stats().points_inserted, 2u);
  EXPECT_EQ(voxel(m, 1.05, 0.05, 0.05), nullptr);
  EXPECT_EQ(voxel(m, 2.05, 0.05, 0.05), nullptr);
  EXPECT_GT(voxelP(m, 4.05, 0.05, 0.05), 0.99);  // p = 1 is fine (clamped)
  std::string err;
  EXPECT_FALSE(m.insertSweep(s, {0.5f}, Eigen::Isometry3d::Identity(), &err));
  EXPECT_NE(err.find("7 points but 1"), std::string::npos) << err;
  Eigen::Isometry3d bad = Eigen::Isometry3d::Identity();
  bad.translation().x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(m.insertSweep(s, std::vector<float>(7, 0.5f), bad, &err));
  EXPECT_EQ(m.stats().sweeps_rejected, 2u);
  EXPECT_EQ(m.stats().sweeps, 1u);
  // Beyond max_range: no hit; far outside the octree cube: counted.
  Sweep far = lineSweep({{40.f, 0.f, 0.f}, {4000.f, 0.f, 0.f}});
  far.points[1].range = 1.0f;
  m.insertSweep(far, {0.9f, 0.9f}, Eigen::Isometry3d::Identity());
  EXPECT_EQ(m.stats().points_beyond_range, 1u);
  EXPECT_EQ(m.stats().points_outside_map, 1u);
  // Ray casting without per-line origins: hits only, counted.
  VegetationMapConfig c;
  c.ray_casting = true;
  VegetationMap rm(c);
  Sweep no_rows = lineSweep({{1.05f, 0.05f, 0.05f}});
  no_rows.rows.clear();
  ASSERT_TRUE(rm.insertSweep(no_rows, {0.9f}, Eigen::Isometry3d::Identity()));
  EXPECT_EQ(rm.stats().sweeps_without_origins, 1u);
  EXPECT_EQ(rm.stats().voxel_free_updates, 0u);
  EXPECT_NE(voxel(rm, 1.05, 0.05, 0.05), nullptr);
}

TEST(VegetationMapBadInput, ConfigValidation) {
  std::string why;
  VegetationMapConfig c;
  EXPECT_TRUE(c.validate(&why)) << why;
  c.prior = 1.0;
  EXPECT_FALSE(c.validate(&why));
  c = VegetationMapConfig();
  c.vegetation_clamp_max = 0.4;
  EXPECT_FALSE(c.validate(&why));
  c = VegetationMapConfig();
  c.resolution_m = std::nan("");
  EXPECT_FALSE(c.validate(&why));
  EXPECT_THROW(VegetationMap{c}, std::invalid_argument);
}

// ------------------------------------------------------------------------------ save/load

TEST(VegetationMapFile, SaveLoadRoundTripIsIdentical) {
  VegetationMapConfig c;
  c.ray_casting = true;
  VegetationMap a(c);
  fillMap(&a, 12, 1);
  const std::string path = tmpDir() + "/map.vmap";
  std::string err;
  ASSERT_TRUE(a.save(path, &err)) << err;
  VegetationMap b{VegetationMapConfig()};
  ASSERT_TRUE(b.load(path, &err)) << err;
  EXPECT_TRUE(b.tree().identical(a.tree()));
  EXPECT_GT(a.tree().getNumLeafNodes(), 1000u);
  // node by node, independently of identical(): data of every leaf
  std::size_t n = 0;
  for (auto it = a.tree().begin_leafs(), e = a.tree().end_leafs(); it != e; ++it, ++n) {
    const VegetationOcTreeNode* o = b.tree().search(it.getKey(), it.getDepth());
    ASSERT_NE(o, nullptr);
    EXPECT_EQ(o->getLogOdds(), it->getLogOdds());
    EXPECT_EQ(o->vegetationRaw(), it->vegetationRaw());
    EXPECT_EQ(o->count(), it->count());
  }
  EXPECT_EQ(n, b.tree().getNumLeafNodes());
  EXPECT_EQ(b.layers().cost.data(), a.layers().cost.data());
  EXPECT_EQ(b.layers().vegetation.data(), a.layers().vegetation.data());
  EXPECT_DOUBLE_EQ(b.layers().cost.originX(), a.layers().cost.originX());
  // The file's map parameters come with it.
  VegetationMapConfig other;
  other.prior = 0.4;
  other.vegetation_clamp_max = 0.9;
  VegetationMap d(other);
  ASSERT_TRUE(d.load(path, &err)) << err;
  EXPECT_DOUBLE_EQ(d.config().prior, 0.5);
  EXPECT_DOUBLE_EQ(d.config().vegetation_clamp_max, c.vegetation_clamp_max);
  // and an empty map round-trips too
  VegetationMap e{VegetationMapConfig()};
  ASSERT_TRUE(e.save(path, &err)) << err;
  ASSERT_TRUE(b.load(path, &err)) << err;
  EXPECT_EQ(b.tree().size(), 0u);
}

TEST(VegetationMapFile, CorruptTruncatedAndForeignFilesAreRefused) {
  const std::string dir = tmpDir();
  VegetationMap src{VegetationMapConfig()};
  fillMap(&src, 5, 2);
  std::string err;
  const std::string good = dir + "/good.vmap";
  ASSERT_TRUE(src.save(good, &err));
  const std::string bytes = readAll(good);

  VegetationMap m{VegetationMapConfig()};
  fillMap(&m, 3, 9);  // the running map that must survive every refused load
  VegetationMap snapshot{VegetationMapConfig()};
  ASSERT_TRUE(snapshot.deserialize(m.serialize("x"), "snapshot", &err)) << err;
  auto refused = [&](const std::string& name, const std::string& content, const std::string& why) {
    const std::string path = dir + "/" + name;
    writeAll(path, content);
    std::string e;
    EXPECT_FALSE(m.load(path, &e)) << name;
    EXPECT_NE(e.find(path), std::string::npos) << e;
    EXPECT_NE(e.find(why), std::string::npos) << name << ": " << e;
    EXPECT_TRUE(m.tree().identical(snapshot.tree())) << name;  // the running map is kept
    EXPECT_GT(m.tree().size(), 0u);
  };
  refused("half.vmap", bytes.substr(0, bytes.size() / 2), "truncated");
  refused("header_only.vmap", bytes.substr(0, bytes.find("end_header")), "end_header");
  std::string flipped = bytes;
  flipped[flipped.size() - 100] ^= 0x10;
  refused("flipped.vmap", flipped, "checksum");
  std::string v2 = bytes;
  v2.replace(v2.find("format_version: 1"), 17, "format_version: 2");
  refused("v2.vmap", v2, "format_version 2 is not supported");
  std::string frame = bytes;
  frame.replace(frame.find("frame_id: map"), 13, "frame_id: odo");
  refused("frame.vmap", frame, "frame 'odo'");
  std::mt19937 rng(5);
  std::string random(5000, 0);
  for (char& ch : random) ch = static_cast<char>(rng());
  refused("random.bin", random, "not a vegetation map");
  refused("empty.vmap", "", "empty");
  // Plain OctoMap files.
  octomap::OcTree plain(0.1);
  plain.updateNode(octomap::point3d(1, 1, 1), true);
  std::ostringstream bt, ot;
  plain.writeBinary(bt);
  plain.write(ot);
  refused("plain.bt", bt.str(), ".bt file");
  refused("plain.ot", ot.str(), ".ot file");
  // A structurally broken payload with a matching checksum and size (a bug, not bit rot).
  {
    const std::size_t at = bytes.find("end_header\n") + 11;
    std::string payload = bytes.substr(at);
    payload[8] = static_cast<char>(0xFF);  // the root claims children that are not there...
    payload.resize(payload.size() / 3);
    // ... rebuild a consistent header for it
    std::string hdr = bytes.substr(0, at);
    auto set = [&](const std::string& key, const std::string& val) {
      const std::size_t k = hdr.find(key + ": ");
      const std::size_t e = hdr.find('\n', k);
      hdr.replace(k, e - k, key + ": " + val);
    };
    uint64_t h = 0xcbf29ce484222325ull;
    for (unsigned char ch : payload) {
      h ^= ch;
      h *= 0x100000001b3ull;
    }
    char hex[32];
    std::snprintf(hex, sizeof(hex), "%016llx", static_cast<unsigned long long>(h));
    set("payload_bytes", std::to_string(payload.size()));
    set("payload_fnv1a64", hex);
    refused("structure.vmap", hdr + payload, "corrupt tree data");
  }
  EXPECT_EQ(m.stats().load_failures, 10u);
  EXPECT_FALSE(m.load(dir + "/does_not_exist.vmap", &err));
  EXPECT_NE(err.find("does_not_exist.vmap"), std::string::npos) << err;
  // and the good file still loads
  ASSERT_TRUE(m.load(good, &err)) << err;
  EXPECT_TRUE(m.tree().identical(src.tree()));
}

TEST(VegetationMapFile, FailedSaveKeepsThePreviousFile) {
  const std::string dir = tmpDir();
  const std::string path = dir + "/map.vmap";
  VegetationMap a{VegetationMapConfig()};
  fillMap(&a, 4, 3);
  std::string err;
  ASSERT_TRUE(a.save(path, &err)) << err;
  const std::string old_bytes = readAll(path);
  VegetationMap bigger{VegetationMapConfig()};
  fillMap(&bigger, 30, 4);
  // A full disk: the file size limit makes every write beyond 4 kB fail (EFBIG).
  struct rlimit old_limit;
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old_limit), 0);
  signal(SIGXFSZ, SIG_IGN);
  struct rlimit small = old_limit;
  small.rlim_cur = 4096;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
  const bool saved = bigger.save(path, &err);
  setrlimit(RLIMIT_FSIZE, &old_limit);
  EXPECT_FALSE(saved);
  EXPECT_NE(err.find("previous file kept"), std::string::npos) << err;
  EXPECT_EQ(bigger.stats().save_failures, 1u);
  EXPECT_EQ(readAll(path), old_bytes);
  // An unwritable path (no such directory): clean failure.
  EXPECT_FALSE(bigger.save(dir + "/no/such/dir/map.vmap", &err));
  EXPECT_NE(err.find("no/such/dir"), std::string::npos) << err;
  // No temporary files left behind.
  int files = 0;
  for (const char* name : {"map.vmap"}) files += access((dir + "/" + name).c_str(), F_OK) == 0;
  EXPECT_EQ(files, 1);
  std::string listing;
  FILE* ls = popen(("ls -A " + dir).c_str(), "r");
  char buf[256];
  while (ls && fgets(buf, sizeof(buf), ls)) listing += buf;
  if (ls) pclose(ls);
  EXPECT_EQ(listing, "map.vmap\n");
  VegetationMap c{VegetationMapConfig()};
  ASSERT_TRUE(c.load(path, &err)) << err;
  EXPECT_TRUE(c.tree().identical(a.tree()));
}

TEST(VegetationMapFile, ConcurrentSavesLeaveOneCompleteFile) {
  const std::string path = tmpDir() + "/map.vmap";
  std::vector<std::unique_ptr<VegetationMap>> maps;
  for (int i = 0; i < 4; ++i) {
    maps.emplace_back(new VegetationMap(VegetationMapConfig()));
    fillMap(maps.back().get(), 3 + i, 10 + i);
  }
  std::atomic<int> failures{0};
  std::vector<std::thread> threads;
  for (int i = 0; i < 4; ++i)
    threads.emplace_back([&, i] {
      for (int r = 0; r < 5; ++r) {
        std::string e;
        if (!maps[i]->save(path, &e)) ++failures;
      }
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(failures.load(), 0);
  VegetationMap loaded{VegetationMapConfig()};
  std::string err;
  ASSERT_TRUE(loaded.load(path, &err)) << err;
  int matches = 0;
  for (const auto& m : maps) matches += loaded.tree().identical(m->tree());
  EXPECT_EQ(matches, 1);
}

namespace {
// Points 1 m apart along x (one voxel each) on one scan line.
Sweep spacedLine(std::size_t n) {
  std::vector<Eigen::Vector3f> pts;
  for (std::size_t i = 0; i < n; ++i) pts.emplace_back(1.05f + i, 0.05f, 0.05f);
  return lineSweep(pts);
}
int evidenceCount(const VegetationMap& m, std::size_t i) {
  const VegetationOcTreeNode* n = voxel(m, 1.05 + i, 0.05, 0.05);
  return n ? n->count() : -1;
}
}  // namespace

TEST(VegetationMapTransitionGuard, PointsBesideAClassChangeGiveNoEvidence) {
  VegetationMap m{VegetationMapConfig()};
  ASSERT_TRUE(VegetationMapConfig().transition_guard);  // the default
  ASSERT_TRUE(m.insertSweep(spacedLine(6), {0.9f, 0.9f, 0.9f, 0.1f, 0.1f, 0.1f},
                            Eigen::Isometry3d::Identity()));
  const int expected[6] = {1, 1, 0, 0, 1, 1};
  for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(evidenceCount(m, i), expected[i]) << i;
  EXPECT_EQ(m.stats().points_at_transition, 2u);
  EXPECT_EQ(m.stats().points_inserted, 6u);  // still hits: occupancy is kept
}

TEST(VegetationMapTransitionGuard, AnIsolatedFlipAndItsNeighboursAreDropped) {
  VegetationMap m{VegetationMapConfig()};
  m.insertSweep(spacedLine(5), {0.1f, 0.1f, 0.9f, 0.1f, 0.1f}, Eigen::Isometry3d::Identity());
  const int expected[5] = {1, 0, 0, 0, 1};
  for (std::size_t i = 0; i < 5; ++i) EXPECT_EQ(evidenceCount(m, i), expected[i]) << i;
  EXPECT_EQ(m.stats().points_at_transition, 3u);
}

TEST(VegetationMapTransitionGuard, PointsWithoutEvidenceAreSkippedAndOffKeepsAll) {
  {
    // the prior point between them does not hide the change: 0 and 2 are neighbours
    VegetationMap m{VegetationMapConfig()};
    m.insertSweep(spacedLine(4), {0.9f, 0.5f, 0.1f, 0.1f}, Eigen::Isometry3d::Identity());
    const int expected[4] = {0, 0, 0, 1};
    for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(evidenceCount(m, i), expected[i]) << i;
    EXPECT_EQ(m.stats().points_no_evidence, 1u);
    EXPECT_EQ(m.stats().points_at_transition, 2u);
  }
  {
    VegetationMapConfig c;
    c.transition_guard = false;
    VegetationMap m(c);
    m.insertSweep(spacedLine(5), {0.1f, 0.1f, 0.9f, 0.1f, 0.1f}, Eigen::Isometry3d::Identity());
    for (std::size_t i = 0; i < 5; ++i) EXPECT_EQ(evidenceCount(m, i), 1) << i;
    EXPECT_EQ(m.stats().points_at_transition, 0u);
  }
  {
    // an unorganized cloud has no scan lines: nothing to guard
    Sweep s = spacedLine(3);
    s.scans = 0;
    s.beams = 0;
    s.rows.clear();
    VegetationMap m{VegetationMapConfig()};
    m.insertSweep(s, {0.9f, 0.1f, 0.9f}, Eigen::Isometry3d::Identity());
    for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(evidenceCount(m, i), 1) << i;
  }
}
