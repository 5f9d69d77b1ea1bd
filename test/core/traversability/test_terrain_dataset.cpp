#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "vegetation_nav/core/sim/world.hpp"
#include "vegetation_nav/core/traversability/terrain_dataset.hpp"

using namespace vegetation_nav;

namespace {

/// 4 m x 2 m at 5 cm: asphalt at 0 (x < 1), a 12 cm curb (1.0-1.15), a raised tiled sidewalk
/// (1.15-2), a lawn at 0 with a 3 cm canopy (2-3), a 30 cm soil ditch (3-3.5), asphalt (3.5-4);
/// a box on the asphalt and a tree crown high above the lawn.
sim::World testWorld() {
  sim::World w(0.0, 0.0, 80, 40, 0.05, Material::Asphalt);
  w.fillRect(1.0, 0.0, 1.15, 2.0, Material::Curb, 0.12);
  w.fillRect(1.15, 0.0, 2.0, 2.0, Material::ConcreteTile, 0.12);
  w.fillRect(2.0, 0.0, 3.0, 2.0, Material::Grass, 0.03, 0.03);
  w.fillRect(3.0, 0.0, 3.5, 2.0, Material::Soil, -0.3);
  sim::Primitive box;
  box.type = sim::Primitive::Type::Box;
  box.center = Eigen::Vector3d(0.5, 1.5, 0.2);
  box.half = Eigen::Vector3d(0.2, 0.2, 0.2);
  w.addPrimitive(box);
  sim::Primitive crown;
  crown.type = sim::Primitive::Type::Ellipsoid;
  crown.material = Material::Bush;
  crown.center = Eigen::Vector3d(2.5, 1.0, 3.5);
  crown.half = Eigen::Vector3d(1.0, 1.0, 0.8);
  w.addPrimitive(crown);
  w.finalize();
  return w;
}

}  // namespace

TEST(TerrainTruth, ClassesFromMaterialsHeightsAndPrimitives) {
  const sim::World w = testWorld();
  const TerrainTruthConfig cfg;
  Material m = Material::None;
  EXPECT_EQ(truthClassAt(w, 0.52, 0.52, 0.0, cfg, &m), TerrainClass::Navigable);
  EXPECT_EQ(m, Material::Asphalt);
  EXPECT_EQ(truthClassAt(w, 0.52, 1.52, 0.0, cfg, &m), TerrainClass::NonNavigable);  // box
  EXPECT_EQ(m, Material::Box);
  EXPECT_EQ(truthClassAt(w, 1.07, 0.52, 0.0, cfg, &m), TerrainClass::NonNavigable);  // curb
  EXPECT_EQ(m, Material::Curb);
  // The sidewalk is paved, but 12 cm above the robot on the street: not reachable from here.
  EXPECT_EQ(truthClassAt(w, 1.52, 0.52, 0.0, cfg, &m), TerrainClass::NonNavigable);
  EXPECT_EQ(m, Material::ConcreteTile);
  // ...and navigable for a robot standing on it.
  EXPECT_EQ(truthClassAt(w, 1.52, 0.52, 0.12, cfg), TerrainClass::Navigable);
  // Grass under a tree crown 2.7 m up: the crown is an overhang, the lawn is the class.
  EXPECT_EQ(truthClassAt(w, 2.52, 1.02, 0.0, cfg, &m), TerrainClass::PartiallyNavigable);
  EXPECT_EQ(m, Material::Grass);
  EXPECT_EQ(truthClassAt(w, 3.22, 0.52, 0.0, cfg, &m), TerrainClass::NonNavigable);  // ditch
  EXPECT_EQ(m, Material::Soil);
  EXPECT_EQ(truthClassAt(w, 3.72, 0.52, 0.0, cfg), TerrainClass::Navigable);

  // Cells: unanimous and interior inside a class, a border next to another.
  TerrainCellTruth t = cellTruth(w, 0.525, 0.525, 0.3, 0.05, 0.0, cfg);
  EXPECT_EQ(t.cls, TerrainClass::Navigable);
  EXPECT_TRUE(t.interior());
  t = cellTruth(w, 0.975, 0.525, 0.0, 0.05, 0.0, cfg);  // street cell touching the curb
  EXPECT_EQ(t.cls, TerrainClass::Navigable);
  EXPECT_TRUE(t.unanimous);
  EXPECT_TRUE(t.border);
  TerrainTruthConfig two = cfg;
  two.samples_per_axis = 2;  // 2 x 2 samples, half of them on each side: a tie -> the curb
  t = cellTruth(w, 1.0, 0.525, 0.0, 0.05, 0.0, two);
  EXPECT_FALSE(t.unanimous);
  EXPECT_EQ(t.cls, TerrainClass::NonNavigable);
  // Mostly street with a strip of curb: the curb blocks the cell (severest, the default); the
  // majority is street.
  t = cellTruth(w, 0.99, 0.525, 0.0, 0.05, 0.0, cfg);
  EXPECT_FALSE(t.unanimous);
  EXPECT_EQ(t.cls, TerrainClass::NonNavigable);
  EXPECT_EQ(t.majority, TerrainClass::Navigable);
  TerrainTruthConfig by_majority = cfg;
  by_majority.severest = false;
  t = cellTruth(w, 0.99, 0.525, 0.0, 0.05, 0.0, by_majority);
  EXPECT_EQ(t.cls, TerrainClass::Navigable);
  EXPECT_EQ(t.majority, TerrainClass::Navigable);
  TerrainTruthConfig bad;
  bad.samples_per_axis = 0;
  EXPECT_FALSE(bad.validate(nullptr));
}

TEST(TerrainPatterns, BalancedDeterministicDraw) {
  std::vector<TerrainPattern> pool;
  for (int i = 0; i < 1000; ++i) pool.push_back({0.001f * i, 0.f, TerrainClass::Navigable});
  for (int i = 0; i < 500; ++i) pool.push_back({0.05f, 0.001f * i, TerrainClass::PartiallyNavigable});
  for (int i = 0; i < 100; ++i) pool.push_back({0.3f, 0.2f, TerrainClass::NonNavigable});
  const auto a = drawBalancedPatterns(pool, 300, 4), b = drawBalancedPatterns(pool, 300, 4),
             c = drawBalancedPatterns(pool, 300, 5);
  ASSERT_EQ(a.size(), 300u);
  std::map<TerrainClass, int> n;
  for (const auto& p : a) ++n[p.label];
  EXPECT_EQ(n[TerrainClass::Navigable], 100);
  EXPECT_EQ(n[TerrainClass::PartiallyNavigable], 100);
  EXPECT_EQ(n[TerrainClass::NonNavigable], 100);
  bool same = true, differs = false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    same &= a[i].abs_height == b[i].abs_height && a[i].rel_height == b[i].rel_height;
    differs |= a[i].abs_height != c[i].abs_height || a[i].rel_height != c[i].rel_height;
  }
  EXPECT_TRUE(same);
  EXPECT_TRUE(differs);
  // A class with too few cells gives what it has.
  const auto d = drawBalancedPatterns(pool, 600, 4);
  EXPECT_EQ(d.size(), 200u + 200u + 100u);
  // Only interior cells with a method-2 value become patterns.
  TerrainCellSample s;
  s.truth.cls = TerrainClass::PartiallyNavigable;
  s.truth.unanimous = true;
  s.truth.border = false;
  s.cell.abs_height = 0.03f;
  s.cell.rel_height = 0.01f;
  TerrainPattern p;
  EXPECT_TRUE(patternOf(s, &p));
  EXPECT_EQ(p.label, TerrainClass::PartiallyNavigable);
  s.truth.border = true;
  EXPECT_FALSE(patternOf(s, &p));
  EXPECT_TRUE(patternOf(s, &p, true));  // unanimous beside another class: with borders
  s.truth.unanimous = false;
  EXPECT_FALSE(patternOf(s, &p, true));  // a mixed cell never
  s.truth.unanimous = true;
  s.truth.border = false;
  s.cell.rel_height = NAN;
  EXPECT_FALSE(patternOf(s, &p));
  EXPECT_FALSE(patternOf(s, &p, true));
}

// The two-input bound: cells apart in the inputs can all be right, cells with the same inputs
// but other classes cannot; coarser bins merge inputs (a lower bound), bad input counts wrong.
TEST(TerrainPatterns, TwoInputBoundCountsOnlyWhatTheInputsSeparate) {
  std::vector<TerrainPattern> v = {{0.002f, 0.001f, TerrainClass::Navigable},
                                   {0.02f, 0.01f, TerrainClass::PartiallyNavigable},
                                   {0.2f, 0.05f, TerrainClass::NonNavigable}};
  EXPECT_DOUBLE_EQ(twoInputAccuracyBound(v, 0.005, 0.03), 1.0);
  v.push_back({0.002f, 0.001f, TerrainClass::PartiallyNavigable});  // the first's inputs
  EXPECT_DOUBLE_EQ(twoInputAccuracyBound(v, 0.005, 0.03), 0.75);
  v.push_back({0.002f, 0.001f, TerrainClass::Navigable});  // its bin's majority: navigable
  EXPECT_DOUBLE_EQ(twoInputAccuracyBound(v, 0.005, 0.03), 0.8);
  EXPECT_DOUBLE_EQ(twoInputAccuracyBound(v, 0.005, 10.0), 0.4);  // one bin: 2 of 5
  v.push_back({NAN, 0.f, TerrainClass::Navigable});
  EXPECT_DOUBLE_EQ(twoInputAccuracyBound(v, 0.005, 0.03), 4.0 / 6.0);
  EXPECT_EQ(twoInputAccuracyBound({}, 0.005, 0.03), 0.0);
  EXPECT_EQ(twoInputAccuracyBound(v, 0.0, 0.03), 0.0);
  EXPECT_EQ(twoInputAccuracyBound(v, 0.005, -1.0), 0.0);
}

// The first 40 s of the hata world (the street with curbs and boxes): every finalized cell gets
// a true class, the grid's methods agree with it away from class borders, and the bookkeeping
// stays bounded by the window.
TEST(TerrainDrive, ShortHataDriveScoresCellsAgainstTruth) {
  TerrainDriveConfig c;
  c.sim.seed = 3;
  c.sim.duration = 40.0;
  c.grid.max_range_m = 5.0;
  std::map<TerrainClass, uint64_t> n;
  uint64_t m1_ok = 0, m1_n = 0;
  TerrainDriveInfo info;
  std::string err;
  ASSERT_TRUE(simulateTerrainCells(
      c,
      [&](const TerrainCellSample& s) {
        ++n[s.truth.cls];
        if (!s.truth.interior() || s.truth.cls == TerrainClass::PartiallyNavigable) return;
        ++m1_n;
        // Method 1 alone: obstacles at index 0, the street above it.
        m1_ok += (s.truth.cls == TerrainClass::NonNavigable) == (s.cell.index_abs == 0.f);
      },
      &info, &err))
      << err;
  EXPECT_GT(info.sweeps.sweeps, 30u);
  EXPECT_EQ(info.sweeps.tilt_mode, "fixed");
  EXPECT_GT(info.cells, 20000u);
  EXPECT_EQ(info.cells, info.grid.cells_evicted - info.cells_without_truth);
  EXPECT_LT(info.cells_without_truth, info.cells / 100);
  EXPECT_GT(n[TerrainClass::Navigable], 5000u);
  EXPECT_GT(n[TerrainClass::NonNavigable], 1000u);  // curbs, sidewalks, boxes
  EXPECT_GT(info.grid.lines_referenced, info.grid.lines_unreferenced);
  EXPECT_GT(double(m1_ok) / double(m1_n), 0.97);
  const std::size_t window = static_cast<std::size_t>(c.grid.size_cells) * c.grid.size_cells;
  EXPECT_LE(info.max_side_records, 2 * window);
  EXPECT_EQ(info.grid_bytes, window * 20u);
}

// The simulated LMS291 returns mixed pixels at depth edges (curb rims, box sides): points on the
// ray in front of the far surface. Over the street method 1 reads them as obstacles; the grid's
// veil filter drops them (40 s of hata seed 3: 0.56 % of the street cells blocked -> 0.14 %).
TEST(TerrainDrive, VeilFilterFreesTheStreetInFrontOfCurbs) {
  auto falseObstacles = [](double veil_angle_deg, TerrainDriveInfo* info) {
    TerrainDriveConfig c;
    c.sim.seed = 3;
    c.sim.duration = 40.0;
    c.grid.veil_angle_deg = veil_angle_deg;
    uint64_t street = 0, blocked = 0;
    std::string err;
    EXPECT_TRUE(simulateTerrainCells(
        c,
        [&](const TerrainCellSample& s) {
          // Street cells away from class borders (beside a curb, its face's points spill over).
          if (s.truth.cls != TerrainClass::Navigable || !s.truth.interior()) return;
          ++street;
          blocked += s.cell.index_abs == 0.f;  // method 1: a veil is a point in the air
        },
        info, &err))
        << err;
    EXPECT_GT(street, 5000u);
    return double(blocked) / double(street);
  };
  TerrainDriveInfo with, without;
  const double on = falseObstacles(10.0, &with), off = falseObstacles(0.0, &without);
  std::printf("street cells at method-1 index 0: veil filter off %.5f, on %.5f; veiled %llu\n", off,
              on, static_cast<unsigned long long>(with.grid.points_veiled));
  EXPECT_EQ(without.grid.points_veiled, 0u);
  EXPECT_GT(with.grid.points_veiled, 100u);
  EXPECT_LT(with.grid.points_veiled, with.grid.points_inserted / 100);  // 1 % at most: the edges
  EXPECT_LT(on, 0.5 * off);
}
