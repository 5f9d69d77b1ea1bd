#include "vegetation_nav/core/traversability/terrain_dataset.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <limits>
#include <unordered_map>

#include "vegetation_nav/core/remission/remission_classifier.hpp"
#include "vegetation_nav/core/sim/scenarios.hpp"
#include "vegetation_nav/core/sim/simulator.hpp"

namespace vegetation_nav {

namespace {

bool underPrimitive(const sim::Primitive& p, double x, double y) {
  const double dx = x - p.center.x(), dy = y - p.center.y();
  switch (p.type) {
    case sim::Primitive::Type::Cylinder:
      return dx * dx + dy * dy <= p.half.x() * p.half.x();
    case sim::Primitive::Type::Box:
    case sim::Primitive::Type::Ellipsoid: {
      const double c = std::cos(p.yaw), s = std::sin(p.yaw);
      const double lx = c * dx + s * dy, ly = -s * dx + c * dy;
      if (p.type == sim::Primitive::Type::Box)
        return std::fabs(lx) <= p.half.x() && std::fabs(ly) <= p.half.y();
      const double u = lx / p.half.x(), v = ly / p.half.y();
      return u * u + v * v <= 1.0;
    }
  }
  return false;
}

struct Side {
  double map_x = 0, map_y = 0, yaw = 0, robot_z = 0;
  float min_range = std::numeric_limits<float>::infinity();
  double p_sum = 0;
  uint32_t p_n = 0;
};

int64_t cellKey(int64_t gx, int64_t gy) {
  return static_cast<int64_t>((static_cast<uint64_t>(gx) << 32) ^
                              (static_cast<uint64_t>(gy) & 0xffffffffull));
}

}  // namespace

bool TerrainTruthConfig::validate(std::string* why) const {
  if (!(phi_m > 0 && std::isfinite(phi_m))) {
    if (why) *why = "truth phi_m must be > 0";
    return false;
  }
  if (!(clearance_m > 0 && std::isfinite(clearance_m))) {
    if (why) *why = "truth clearance_m must be > 0";
    return false;
  }
  if (samples_per_axis < 1 || samples_per_axis > 15) {
    if (why) *why = "truth samples_per_axis must be in [1, 15]";
    return false;
  }
  return true;
}

bool TerrainDriveConfig::validate(std::string* why) const {
  if (!sim.assembler.validate(why)) return false;
  if (!grid.validate(why)) return false;
  return truth.validate(why);
}

TerrainClass truthClassAt(const sim::World& world, double x, double y, double robot_support_z,
                          const TerrainTruthConfig& config, Material* material) {
  for (const sim::Primitive& p : world.primitives()) {
    if (p.center.z() - p.half.z() > robot_support_z + config.clearance_m) continue;  // overhang
    if (underPrimitive(p, x, y)) {
      if (material) *material = p.material;
      return TerrainClass::NonNavigable;
    }
  }
  const Material m = world.materialAt(x, y);
  if (material) *material = m;
  if (std::fabs(world.supportAt(x, y) - robot_support_z) > config.phi_m || m == Material::Curb)
    return TerrainClass::NonNavigable;
  if (isVegetation(m)) return TerrainClass::PartiallyNavigable;
  return TerrainClass::Navigable;
}

TerrainCellTruth cellTruth(const sim::World& world, double cx, double cy, double yaw,
                           double resolution, double robot_support_z,
                           const TerrainTruthConfig& config) {
  const int n = config.samples_per_axis;
  int votes[kTerrainClasses] = {0, 0, 0};
  int mat_votes[static_cast<int>(Material::Count)] = {};
  const double c = std::cos(yaw), s = std::sin(yaw);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double u = ((i + 0.5) / n - 0.5) * resolution, v = ((j + 0.5) / n - 0.5) * resolution;
      Material m = Material::None;
      const TerrainClass k =
          truthClassAt(world, cx + c * u - s * v, cy + s * u + c * v, robot_support_z, config, &m);
      ++votes[static_cast<int>(k)];
      if (static_cast<int>(m) < static_cast<int>(Material::Count)) ++mat_votes[static_cast<int>(m)];
    }
  TerrainCellTruth t;
  int best = -1, severest = -1;
  for (int k = 0; k < kTerrainClasses; ++k) {  // classes in order of severity
    if (votes[k] > 0 && (best < 0 || votes[k] >= votes[best])) best = k;  // ties: more severe
    if (votes[k] > 0) severest = k;
  }
  t.majority = static_cast<TerrainClass>(best);
  t.cls = static_cast<TerrainClass>(config.severest ? severest : best);
  t.unanimous = votes[best] == n * n;
  t.border = false;
  for (int j = -1; j <= 1 && !t.border; ++j)
    for (int i = -1; i <= 1 && !t.border; ++i) {
      if (i == 0 && j == 0) continue;
      const double u = i * resolution, v = j * resolution;
      t.border = truthClassAt(world, cx + c * u - s * v, cy + s * u + c * v, robot_support_z,
                              config) != t.cls;
    }
  int bm = 0;
  for (int m = 1; m < static_cast<int>(Material::Count); ++m)
    if (mat_votes[m] > mat_votes[bm]) bm = m;
  t.material = static_cast<Material>(bm);
  return t;
}

bool simulateTerrainCells(const TerrainDriveConfig& config, const TerrainCellCallback& cb,
                          TerrainDriveInfo* info, std::string* err) {
  TerrainDriveInfo local;
  TerrainDriveInfo* out = info ? info : &local;
  *out = TerrainDriveInfo();
  std::string why;
  if (!config.validate(&why)) {
    if (err) *err = "terrain drive config: " + why;
    return false;
  }
  // The simulator builds the same world from (scenario, seed) at its default 5 cm raster.
  sim::Scenario scenario;
  if (!sim::buildScenario(config.sim.scenario, config.sim.seed, sim::SimConfig().world_resolution,
                          0.0, &scenario, &why)) {
    if (err) *err = why;
    return false;
  }
  const sim::World& world = scenario.world;
  TraversabilityGrid grid(config.grid);
  out->grid_bytes = grid.memoryBytes();
  std::unordered_map<int64_t, Side> side;
  const double res = config.grid.resolution_m;
  grid.setEvictionCallback([&](const TraversabilityCell& c) {
    const auto it = side.find(cellKey(c.gx, c.gy));
    if (it == side.end()) {
      ++out->cells_without_truth;
      return;
    }
    const Side& sd = it->second;
    TerrainCellSample s;
    s.cell = c;
    s.map_x = sd.map_x;
    s.map_y = sd.map_y;
    s.truth = cellTruth(world, sd.map_x, sd.map_y, sd.yaw, res, sd.robot_z, config.truth);
    s.min_range = sd.min_range;
    s.remission_points = sd.p_n;
    s.p_vegetation = sd.p_n ? static_cast<float>(sd.p_sum / sd.p_n) : 0.f;
    ++out->cells;
    if (cb) cb(s);
    side.erase(it);
  });

  std::deque<sim::SimOdom> odoms;
  std::deque<sim::SimLocalization> locs;
  SimSweepConfig sc = config.sim;
  const auto user_odom = config.sim.on_odom;
  const auto user_loc = config.sim.on_localization;
  sc.on_odom = [&](const sim::SimOdom& o) {
    if (user_odom) user_odom(o);
    odoms.push_back(o);
    while (odoms.size() > 2 && odoms[1].stamp < o.stamp - 3.0) odoms.pop_front();
  };
  sc.on_localization = [&](const sim::SimLocalization& l) {
    if (user_loc) user_loc(l);
    locs.push_back(l);
    while (locs.size() > 2 && locs[1].stamp < l.stamp - 3.0) locs.pop_front();
  };
  // The true map->odom: the newest true pose whose stamp the odometry has reached, composed
  // with the odometry interpolated at that stamp.
  auto trueMapTodom = [&](Eigen::Isometry3d* T) {
    if (odoms.empty()) return false;
    for (auto it = locs.rbegin(); it != locs.rend(); ++it) {
      const double t = it->stamp;
      if (t > odoms.back().stamp + 1e-9 || t < odoms.front().stamp - 1e-9) continue;
      std::size_t k = 1;
      while (k < odoms.size() && odoms[k].stamp < t) ++k;
      Eigen::Isometry3d ob = odoms.back().odom_T_base;
      if (k < odoms.size()) {
        const sim::SimOdom& a = odoms[k - 1];
        const sim::SimOdom& b = odoms[k];
        const double span = b.stamp - a.stamp;
        const double w = span > 0 ? std::min(1.0, std::max(0.0, (t - a.stamp) / span)) : 1.0;
        ob.translation() = (1 - w) * a.odom_T_base.translation() + w * b.odom_T_base.translation();
        ob.linear() = Eigen::Quaterniond(a.odom_T_base.linear())
                          .slerp(w, Eigen::Quaterniond(b.odom_T_base.linear()))
                          .toRotationMatrix();
      } else if (odoms.size() == 1) {
        ob = odoms.front().odom_T_base;
      }
      *T = it->map_T_base_true * ob.inverse();
      return true;
    }
    return false;
  };

  std::vector<float> p;
  uint64_t sweeps = 0;
  const auto on_sweep = [&](const Sweep& sw, const std::vector<Material>& truth) {
    if (odoms.empty()) return;
    const Eigen::Isometry3d pose = odoms.back().odom_T_base;
    Eigen::Isometry3d T;
    const bool have_T = trueMapTodom(&T);
    if (!grid.update(sw, pose)) return;
    if (config.remission) {
      p.resize(sw.points.size());
      std::fill(p.begin(), p.end(), std::numeric_limits<float>::quiet_NaN());
      for (std::size_t k = 0; k < sw.points.size(); ++k) {
        const SweepPoint& q = sw.points[k];
        if (!q.valid()) continue;
        RemissionOutcome o;
        const double pv = config.remission->probabilityLut(q.range, q.incidence, q.remission, &o);
        if (o == RemissionOutcome::Classified) p[k] = static_cast<float>(pv);
      }
    }
    double robot_z = 0.0, yaw = 0.0;
    if (have_T) {
      const Eigen::Vector3d rb = T * pose.translation();
      robot_z = world.supportAt(rb.x(), rb.y());
      const Eigen::Matrix3d R = T.linear();
      yaw = std::atan2(R(1, 0), R(0, 0));
    }
    for (std::size_t k = 0; k < sw.points.size(); ++k) {
      const SweepPoint& q = sw.points[k];
      if (!q.valid()) continue;
      const int64_t gx = grid.globalIndex(q.x), gy = grid.globalIndex(q.y);
      const int64_t key = cellKey(gx, gy);
      auto it = side.find(key);
      if (it == side.end()) {
        if (!have_T) continue;
        Side s;
        const Eigen::Vector3d c((gx + 0.5) * res, (gy + 0.5) * res, 0.0);
        const Eigen::Vector3d m = T * c;
        s.map_x = m.x();
        s.map_y = m.y();
        s.yaw = yaw;
        s.robot_z = robot_z;
        it = side.emplace(key, s).first;
      }
      Side& s = it->second;
      s.min_range = std::min(s.min_range, q.range);
      if (config.remission && p[k] == p[k]) {
        s.p_sum += p[k];
        ++s.p_n;
      }
    }
    // Records of cells the grid never kept (points above max height, outside the window)
    // would pile up: drop those outside the window now and then.
    if (++sweeps % 32 == 0) {
      const int64_t n = grid.sizeCells(), ox = grid.originCellX(), oy = grid.originCellY();
      for (auto i = side.begin(); i != side.end();) {
        const int64_t gx = static_cast<int64_t>(static_cast<uint64_t>(i->first) >> 32);
        const int64_t gy = static_cast<int32_t>(static_cast<uint64_t>(i->first) & 0xffffffffull);
        const bool inside = gx >= ox && gx < ox + n && gy >= oy && gy < oy + n;
        i = inside ? std::next(i) : side.erase(i);
      }
    }
    out->max_side_records = std::max(out->max_side_records, side.size());
    if (config.on_sweep) config.on_sweep(sw, truth, out->sweeps);
  };
  if (!simulateSweeps(sc, on_sweep, &out->sweeps, err)) return false;
  grid.flush();
  out->grid = grid.stats();
  return true;
}

bool patternOf(const TerrainCellSample& c, TerrainPattern* out, bool include_borders) {
  if (!(include_borders ? c.truth.unanimous : c.truth.interior()) ||
      static_cast<int>(c.truth.cls) >= kTerrainClasses)
    return false;
  if (!std::isfinite(c.cell.rel_height) || !std::isfinite(c.cell.abs_height)) return false;
  out->abs_height = c.cell.abs_height;
  out->rel_height = c.cell.rel_height;
  out->label = c.truth.cls;
  return true;
}

double twoInputAccuracyBound(const std::vector<TerrainPattern>& cells, double scale_m,
                             double bin_width) {
  if (cells.empty() || !(scale_m > 0) || !(bin_width > 0)) return 0.0;
  const auto bin = [&](float h) {
    return static_cast<int64_t>(std::floor(std::asinh(h / scale_m) / bin_width));
  };
  std::unordered_map<int64_t, std::array<uint64_t, kTerrainClasses>> bins;
  for (const TerrainPattern& c : cells) {
    const int k = static_cast<int>(c.label);
    if (!std::isfinite(c.abs_height) || !std::isfinite(c.rel_height) || k >= kTerrainClasses)
      continue;
    ++bins[cellKey(bin(c.abs_height), bin(c.rel_height))][static_cast<std::size_t>(k)];
  }
  uint64_t right = 0;
  for (const auto& b : bins) right += *std::max_element(b.second.begin(), b.second.end());
  return static_cast<double>(right) / static_cast<double>(cells.size());
}

std::vector<TerrainPattern> drawBalancedPatterns(const std::vector<TerrainPattern>& pool_in,
                                                 std::size_t count, uint64_t seed) {
  std::vector<std::size_t> pool[kTerrainClasses];
  for (std::size_t i = 0; i < pool_in.size(); ++i) {
    const int k = static_cast<int>(pool_in[i].label);
    if (k < kTerrainClasses) pool[k].push_back(i);
  }
  uint64_t s = seed * 0x9E3779B97F4A7C15ull + 0x2545F4914F6CDD1Dull;
  auto next = [&s]() {
    uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  };
  std::vector<TerrainPattern> out;
  for (int k = 0; k < kTerrainClasses; ++k) {
    const std::size_t quota = count / kTerrainClasses + (static_cast<std::size_t>(k) < count % kTerrainClasses);
    std::vector<std::size_t>& v = pool[k];
    const std::size_t take = std::min(quota, v.size());
    for (std::size_t i = 0; i < take; ++i) {  // partial Fisher-Yates
      std::swap(v[i], v[i + next() % (v.size() - i)]);
      out.push_back(pool_in[v[i]]);
    }
  }
  for (std::size_t i = out.size(); i > 1; --i) std::swap(out[i - 1], out[next() % i]);
  return out;
}

}  // namespace vegetation_nav
