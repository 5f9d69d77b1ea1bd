#include "vegetation_nav/core/map/vegetation_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace vegetation_nav {

namespace {

double logit(double p) { return std::log(p / (1.0 - p)); }

inline uint64_t packKey(const octomap::OcTreeKey& k) {
  return static_cast<uint64_t>(k[0]) | (static_cast<uint64_t>(k[1]) << 16) |
         (static_cast<uint64_t>(k[2]) << 32);
}
inline octomap::OcTreeKey unpackKey(uint64_t p) {
  return octomap::OcTreeKey(static_cast<octomap::key_type>(p & 0xFFFF),
                            static_cast<octomap::key_type>((p >> 16) & 0xFFFF),
                            static_cast<octomap::key_type>((p >> 32) & 0xFFFF));
}

/// Packed voxel key -> uint32 value, open addressing, memory kept between sweeps (clear()
/// touches only the slots used).
class KeyMap {
 public:
  static constexpr uint64_t kEmpty = ~0ull;  // packed keys use 48 bits

  void clear() {
    for (uint32_t s : used_) keys_[s] = kEmpty;
    used_.clear();
  }
  std::size_t size() const { return used_.size(); }
  /// Slot of `key`; inserts it (value `v`) if absent. *inserted tells which.
  uint32_t* findOrInsert(uint64_t key, uint32_t v, bool* inserted) {
    if ((used_.size() + 1) * 2 > keys_.size()) grow();
    std::size_t s = slot(key);
    while (true) {
      if (keys_[s] == key) {
        *inserted = false;
        return &vals_[s];
      }
      if (keys_[s] == kEmpty) {
        keys_[s] = key;
        vals_[s] = v;
        used_.push_back(static_cast<uint32_t>(s));
        *inserted = true;
        return &vals_[s];
      }
      s = (s + 1) & mask_;
    }
  }
  bool contains(uint64_t key) const {
    if (keys_.empty()) return false;
    std::size_t s = slot(key);
    while (keys_[s] != kEmpty) {
      if (keys_[s] == key) return true;
      s = (s + 1) & mask_;
    }
    return false;
  }

 private:
  std::size_t slot(uint64_t key) const {
    return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> shift_) & mask_;
  }
  void grow() {
    const std::size_t cap = keys_.empty() ? 4096 : keys_.size() * 2;
    std::vector<uint64_t> old_keys(cap, kEmpty);
    std::vector<uint32_t> old_vals(cap, 0);
    old_keys.swap(keys_);
    old_vals.swap(vals_);
    mask_ = cap - 1;
    shift_ = 64;
    for (std::size_t c = cap; c > 1; c >>= 1) --shift_;
    std::vector<uint32_t> old_used;
    old_used.swap(used_);
    for (uint32_t s : old_used) {
      bool ins;
      findOrInsert(old_keys[s], old_vals[s], &ins);
    }
  }

  std::vector<uint64_t> keys_;
  std::vector<uint32_t> vals_;
  std::vector<uint32_t> used_;
  std::size_t mask_ = 0;
  unsigned shift_ = 64;
};

struct HitAcc {
  uint64_t packed;
  float evidence;
  uint32_t observations;
  float dz_sum;     ///< [m] sum of the points' z minus the voxel centre (all points)
  uint32_t points;  ///< points behind dz_sum
};

/// Merges `n` points with offset sum `dz_sum` [m] into a mean of `*count` points (quantized
/// in steps of `q` m, count saturating at 255: the mean then weighs history as 255 points).
void mergeMean(int8_t* mean, uint8_t* count, double dz_sum, uint32_t n, double q) {
  if (n == 0) return;
  const double old_n = *count;
  const double m = (*mean * q * old_n + dz_sum) / (old_n + n);
  *mean = static_cast<int8_t>(std::max(-127.0, std::min(127.0, std::round(m / q))));
  *count = static_cast<uint8_t>(std::min<uint32_t>(255u, *count + n));
}

}  // namespace

struct VegetationMap::Buffers {
  KeyMap hit_index;
  std::vector<HitAcc> hits;
  KeyMap free_set;
  std::vector<uint64_t> free_keys;
  std::vector<VoxelUpdate> updates;
  std::vector<uint32_t> hit_order;  ///< hits by ascending z (sub-voxel height tracking)
  std::vector<octomap::OcTreeKey> changed;
  std::vector<Eigen::Vector3d> origins;
  std::vector<char> at_transition;  ///< per point of the sweep (transition_guard)
  KeyMap dirty_set;                 ///< dirty tiles (tx | ty << 16), deduplicated
  std::vector<uint64_t> dirty_tiles;
  struct Entry {
    uint64_t sort;  ///< column << 16 | z
    const VegetationOcTreeNode* node;
  };
  mutable std::vector<Entry> entries;
};

// ---------------------------------------------------------------------------------- config

void VegetationMapConfig::visit(ConfigVisitor& v) {
  v.field("resolution", &resolution_m, 0.01, 2.0, "[m] voxel edge (paper: 0.1)");
  v.field("frame_id", &frame_id, {}, "frame of the map (checked when a file is loaded)");
  v.field("prior", &prior, 1e-6, 1.0 - 1e-6, "P(v) of eq. 12; p == prior carries no evidence");
  v.field("vegetation_clamp_min", &vegetation_clamp_min, 1e-12, 1.0,
          "lower clamp of the posterior P(v) (keeps the map adaptive)");
  v.field("vegetation_clamp_max", &vegetation_clamp_max, 0.0, 1.0 - 1e-12,
          "upper clamp of the posterior P(v)");
  v.field("prob_hit", &prob_hit, 0.5, 1.0, "OctoMap sensor model: occupancy probability of a hit");
  v.field("prob_miss", &prob_miss, 0.0, 0.5,
          "OctoMap sensor model: occupancy probability of a miss");
  v.field("occupancy_clamp_min", &occupancy_clamp_min, 0.0, 0.5, "OctoMap clamping, lower");
  v.field("occupancy_clamp_max", &occupancy_clamp_max, 0.5, 1.0, "OctoMap clamping, upper");
  v.field("occupied_threshold", &occupied_threshold, 0.0, 1.0,
          "occupancy above this: the voxel is part of a surface");
  v.field("ray_casting", &ray_casting, "free space along every beam from its line's origin");
  v.field("max_range", &max_range_m, 0.0, 1e4, "[m] farther points are not inserted as hits");
  v.field("max_ray_length", &max_ray_length_m, 0.0, 1e4,
          "[m] free space is cleared at most this far from the laser");
  v.field("transition_guard", &transition_guard,
          "points next to a class change along their scan line give no vegetation evidence");
  v.field("surface_min_gap", &surface_min_gap_m, 0.0, 100.0,
          "[m] unoccupied gap that separates two surface patches of a column");
  v.field("sub_voxel_heights", &sub_voxel_heights,
          "step and obstacle tests on the points' mean heights per column, not voxel centres");
  v.field("obstacle_min_height", &obstacle_min_height_m, 0.0, 100.0,
          "[m] a drivable patch this tall is an obstacle");
  v.field("robot_height", &robot_height_m, 0.0, 100.0,
          "[m] clearance needed above the drivable patch (else lethal)");
  v.field("max_step", &max_step_m, 0.0, 100.0, "[m] larger step to a neighbour: lethal");
  v.field("vegetation_cost_max", &vegetation_cost_max, 0, 99, "cost at P(v) = 1 (lethal = 100)");
  v.field("vegetation_lethal_probability", &vegetation_lethal_probability, 0.0, 1e6,
          "P(v) at or above this is lethal (> 1: never)");
  v.field("unclassified_cost", &unclassified_cost, -1, 99,
          "cost of a drivable surface never classified (-1 = unknown to the planner)");
}

bool VegetationMapConfig::validate(std::string* why) const {
  auto bad = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  if (!(resolution_m >= 0.01 && resolution_m <= 2.0))
    return bad("resolution_m must be in [0.01, 2]");
  if (!(prior > 0.0 && prior < 1.0)) return bad("prior must be in (0, 1)");
  if (!(vegetation_clamp_min > 0.0 && vegetation_clamp_min < prior &&
        vegetation_clamp_max > prior && vegetation_clamp_max < 1.0))
    return bad("need 0 < vegetation_clamp_min < prior < vegetation_clamp_max < 1");
  if (std::abs(logit(vegetation_clamp_min) - logit(prior)) >
          VegetationOcTreeNode::kVegetationLogOddsMax ||
      std::abs(logit(vegetation_clamp_max) - logit(prior)) >
          VegetationOcTreeNode::kVegetationLogOddsMax)
    return bad("vegetation clamps too close to 0 or 1 for the node's 16-bit evidence");
  if (!(prob_hit > 0.5 && prob_hit < 1.0)) return bad("prob_hit must be in (0.5, 1)");
  if (!(prob_miss > 0.0 && prob_miss < 0.5)) return bad("prob_miss must be in (0, 0.5)");
  if (!(occupancy_clamp_min > 0.0 && occupancy_clamp_min < 0.5 && occupancy_clamp_max > 0.5 &&
        occupancy_clamp_max < 1.0))
    return bad("need 0 < occupancy_clamp_min < 0.5 < occupancy_clamp_max < 1");
  if (!(occupied_threshold > occupancy_clamp_min && occupied_threshold < occupancy_clamp_max))
    return bad("occupied_threshold must lie between the occupancy clamps");
  if (!(max_range_m > 0.0 && std::isfinite(max_range_m))) return bad("max_range_m must be > 0");
  if (!(max_ray_length_m > 0.0 && std::isfinite(max_ray_length_m)))
    return bad("max_ray_length_m must be > 0");
  if (!(surface_min_gap_m >= 0.0 && std::isfinite(surface_min_gap_m)))
    return bad("surface_min_gap_m must be >= 0");
  if (!(obstacle_min_height_m > 0.0 && std::isfinite(obstacle_min_height_m)))
    return bad("obstacle_min_height_m must be > 0");
  if (!(robot_height_m >= 0.0 && std::isfinite(robot_height_m)))
    return bad("robot_height_m must be >= 0");
  if (!(max_step_m > 0.0 && std::isfinite(max_step_m))) return bad("max_step_m must be > 0");
  if (vegetation_cost_max < 0 || vegetation_cost_max > 99)
    return bad("vegetation_cost_max must be in [0, 99]");
  if (!(vegetation_lethal_probability > 0.0) || std::isnan(vegetation_lethal_probability))
    return bad("vegetation_lethal_probability must be > 0 (> 1 = never lethal)");
  if (unclassified_cost < -1 || unclassified_cost > 99)
    return bad("unclassified_cost must be -1 (unknown) or in [0, 99]");
  if (frame_id.empty()) return bad("frame_id must not be empty");
  return true;
}

// ------------------------------------------------------------------------------------- map

VegetationMap::VegetationMap(const VegetationMapConfig& config)
    : config_(config), buf_(new Buffers) {
  std::string why;
  if (!config_.validate(&why)) throw std::invalid_argument("VegetationMapConfig: " + why);
  tree_.reset(new VegetationOcTree(config_.resolution_m));
  applyConfigToTree();
}

VegetationMap::~VegetationMap() = default;

void VegetationMap::applyConfigToTree() {
  tree_->setProbHit(config_.prob_hit);
  tree_->setProbMiss(config_.prob_miss);
  tree_->setClampingThresMin(config_.occupancy_clamp_min);
  tree_->setClampingThresMax(config_.occupancy_clamp_max);
  prior_log_odds_ = logit(config_.prior);
  prior_f_ = static_cast<float>(config_.prior);
  tree_->setVegetationClamp(
      static_cast<float>(logit(config_.vegetation_clamp_min) - prior_log_odds_),
      static_cast<float>(logit(config_.vegetation_clamp_max) - prior_log_odds_));
  occupied_log_odds_ = static_cast<float>(logit(config_.occupied_threshold));
}

bool VegetationMap::setVegetationClamp(double clamp_min, double clamp_max, std::string* why) {
  VegetationMapConfig c = config_;
  c.vegetation_clamp_min = clamp_min;
  c.vegetation_clamp_max = clamp_max;
  if (!c.validate(why)) return false;
  config_ = c;
  applyConfigToTree();
  return true;
}

double VegetationMap::probability(float evidence) const {
  return 1.0 / (1.0 + std::exp(-(static_cast<double>(evidence) + prior_log_odds_)));
}

void VegetationMap::reset() {
  tree_.reset(new VegetationOcTree(config_.resolution_m));
  applyConfigToTree();
  layers_ = MapLayers();
  layer_kx0_ = layer_ky0_ = 0;
  heights_ = Grid2D<ColumnHeight>();
  height_kx0_ = height_ky0_ = 0;
  buf_->dirty_tiles.clear();
  buf_->dirty_set.clear();
  have_z_ = false;
}

void VegetationMap::markDirty(int kx, int ky) {
  const uint64_t tile =
      static_cast<uint64_t>(kx >> kTileBits) | (static_cast<uint64_t>(ky >> kTileBits) << 16);
  bool inserted;
  buf_->dirty_set.findOrInsert(tile, 0, &inserted);
  if (inserted) buf_->dirty_tiles.push_back(tile);
}

namespace {

/// OctoMap's computeRayKeys (Amanatides & Woo), writing into the free set directly: every
/// voxel from the origin's up to, excluding, the end point's.
void castRay(const VegetationOcTree& tree, const Eigen::Vector3d& origin,
             const Eigen::Vector3d& end, KeyMap* set, std::vector<uint64_t>* keys,
             uint64_t* traversed) {
  octomap::OcTreeKey ko, ke;
  if (!tree.coordToKeyChecked(origin.x(), origin.y(), origin.z(), ko) ||
      !tree.coordToKeyChecked(end.x(), end.y(), end.z(), ke))
    return;
  if (ko == ke) return;
  bool ins;
  const uint64_t po = packKey(ko);
  set->findOrInsert(po, 0, &ins);
  if (ins) keys->push_back(po);
  ++*traversed;
  Eigen::Vector3d dir = end - origin;
  const double length = dir.norm();
  dir /= length;
  int step[3];
  double t_max[3], t_delta[3];
  const double res = tree.getResolution();
  int cur[3] = {ko[0], ko[1], ko[2]};
  for (int i = 0; i < 3; ++i) {
    step[i] = dir[i] > 0.0 ? 1 : (dir[i] < 0.0 ? -1 : 0);
    if (step[i] != 0) {
      const double border = tree.keyToCoord(static_cast<octomap::key_type>(cur[i])) +
                            static_cast<float>(step[i] * res * 0.5);
      t_max[i] = (border - origin[i]) / dir[i];
      t_delta[i] = res / std::abs(dir[i]);
    } else {
      t_max[i] = t_delta[i] = std::numeric_limits<double>::max();
    }
  }
  const int end_k[3] = {ke[0], ke[1], ke[2]};
  while (true) {
    int dim;
    if (t_max[0] < t_max[1])
      dim = t_max[0] < t_max[2] ? 0 : 2;
    else
      dim = t_max[1] < t_max[2] ? 1 : 2;
    cur[dim] += step[dim];
    t_max[dim] += t_delta[dim];
    if (cur[0] == end_k[0] && cur[1] == end_k[1] && cur[2] == end_k[2]) break;
    if (std::min(std::min(t_max[0], t_max[1]), t_max[2]) > length) break;
    if (cur[dim] < 0 || cur[dim] > 65535) break;
    const uint64_t p = static_cast<uint64_t>(cur[0]) | (static_cast<uint64_t>(cur[1]) << 16) |
                       (static_cast<uint64_t>(cur[2]) << 32);
    set->findOrInsert(p, 0, &ins);
    if (ins) keys->push_back(p);
    ++*traversed;
  }
}

bool finiteTransform(const Eigen::Isometry3d& t) { return t.matrix().allFinite(); }

}  // namespace

bool VegetationMap::insertSweep(const Sweep& sweep, const std::vector<float>& p_vegetation,
                                const Eigen::Isometry3d& map_T_sweep, std::string* err) {
  if (p_vegetation.size() != sweep.points.size()) {
    ++stats_.sweeps_rejected;
    if (err)
      *err = "sweep has " + std::to_string(sweep.points.size()) + " points but " +
             std::to_string(p_vegetation.size()) + " vegetation probabilities";
    return false;
  }
  if (!finiteTransform(map_T_sweep)) {
    ++stats_.sweeps_rejected;
    if (err) *err = "non-finite map_T_sweep";
    return false;
  }
  Buffers& b = *buf_;
  b.hit_index.clear();
  b.hits.clear();
  b.free_set.clear();
  b.free_keys.clear();

  // Per-line laser origins in the map frame (needed for ray casting only).
  const bool organized =
      sweep.beams > 0 && static_cast<std::size_t>(sweep.scans) * sweep.beams == sweep.points.size();
  bool have_origins = organized && sweep.rows.size() == sweep.scans;
  if (have_origins) {
    b.origins.resize(sweep.scans);
    for (uint32_t r = 0; r < sweep.scans; ++r) {
      const float* o = sweep.rows[r].origin;
      b.origins[r] = map_T_sweep * Eigen::Vector3d(o[0], o[1], o[2]);
      if (!b.origins[r].allFinite()) have_origins = false;
    }
  }
  // The two input checks of the insertion loop below, shared with the guard so that a point
  // the loop refuses (non-finite xyz, p outside [0, 1]) cannot hide a class change either.
  auto finitePoint = [&](std::size_t k) {
    const SweepPoint& sp = sweep.points[k];
    return std::isfinite(sp.x) && std::isfinite(sp.y) && std::isfinite(sp.z);
  };
  auto validProbability = [&](std::size_t k) {
    return p_vegetation[k] >= 0.0f && p_vegetation[k] <= 1.0f;
  };
  // Class changes along each scan line; a point's neighbour is the nearest one with evidence
  // (points beyond max_range or off the tree still take part: they are classified far less).
  const bool guard = config_.transition_guard && organized;
  if (guard) {
    b.at_transition.assign(sweep.points.size(), 0);
    for (uint32_t r = 0; r < sweep.scans; ++r) {
      std::size_t last = sweep.points.size();
      for (uint32_t c = 0; c < sweep.beams; ++c) {
        const std::size_t k = static_cast<std::size_t>(r) * sweep.beams + c;
        const float pv = p_vegetation[k];
        if (!finitePoint(k) || !validProbability(k) || pv == prior_f_) continue;
        if (last != sweep.points.size() && (p_vegetation[last] >= 0.5f) != (pv >= 0.5f))
          b.at_transition[last] = b.at_transition[k] = 1;
        last = k;
      }
    }
  }
  const bool cast = config_.ray_casting && have_origins;
  if (config_.ray_casting && !have_origins) ++stats_.sweeps_without_origins;

  const double max_range = config_.max_range_m, max_ray = config_.max_ray_length_m;
  const float ev_min = tree_->vegetationClampMin(), ev_max = tree_->vegetationClampMax();
  const Eigen::Matrix3d rot = map_T_sweep.linear();
  const Eigen::Vector3d trans = map_T_sweep.translation();
  for (std::size_t k = 0; k < sweep.points.size(); ++k) {
    const SweepPoint& sp = sweep.points[k];
    ++stats_.points;
    if (!finitePoint(k)) {
      ++stats_.points_invalid;
      continue;
    }
    const float pv = p_vegetation[k];
    if (!validProbability(k)) {
      ++stats_.points_bad_probability;
      continue;
    }
    const Eigen::Vector3d pt = rot * Eigen::Vector3d(sp.x, sp.y, sp.z) + trans;
    const Eigen::Vector3d* origin = cast ? &b.origins[k / sweep.beams] : nullptr;
    double range = sp.range;
    if (!(std::isfinite(range) && range > 0.0)) {
      range = 0.0;
      if (have_origins) range = (pt - b.origins[k / sweep.beams]).norm();
    }
    if (range > max_range) {
      ++stats_.points_beyond_range;
      if (origin) {
        const Eigen::Vector3d d = pt - *origin;
        const double n = d.norm();
        if (n > 0)
          castRay(*tree_, *origin, *origin + d * (std::min(max_ray, max_range) / n), &b.free_set,
                  &b.free_keys, &stats_.ray_voxels);
      }
      continue;
    }
    octomap::OcTreeKey key;
    if (!tree_->coordToKeyChecked(pt.x(), pt.y(), pt.z(), key)) {
      ++stats_.points_outside_map;
      continue;
    }
    ++stats_.points_inserted;
    bool inserted;
    const uint64_t packed = packKey(key);
    uint32_t* idx =
        b.hit_index.findOrInsert(packed, static_cast<uint32_t>(b.hits.size()), &inserted);
    if (inserted) b.hits.push_back(HitAcc{packed, 0.0f, 0, 0.0f, 0});
    HitAcc& h = b.hits[*idx];
    h.dz_sum += static_cast<float>(pt.z() - tree_->keyToCoord(key[2]));
    ++h.points;
    if (pv == prior_f_) {
      ++stats_.points_no_evidence;
    } else if (guard && b.at_transition[k]) {
      ++stats_.points_at_transition;
    } else {
      const double pc = std::min(std::max(static_cast<double>(pv), 1e-6), 1.0 - 1e-6);
      const float e = static_cast<float>(logit(pc) - prior_log_odds_);
      h.evidence += std::min(std::max(e, ev_min), ev_max);
      ++h.observations;
    }
    if (origin) {
      const Eigen::Vector3d d = pt - *origin;
      const double n = d.norm();
      if (n > max_ray) {
        castRay(*tree_, *origin, *origin + d * (max_ray / n), &b.free_set, &b.free_keys,
                &stats_.ray_voxels);
      } else {
        castRay(*tree_, *origin, pt, &b.free_set, &b.free_keys, &stats_.ray_voxels);
      }
    }
  }

  if (config_.sub_voxel_heights) updateHeights();
  // One update per voxel: hits (summed evidence), then cleared voxels that were not hit.
  b.updates.clear();
  b.updates.reserve(b.hits.size() + b.free_keys.size());
  const float hit_log = tree_->getProbHitLog(), miss_log = tree_->getProbMissLog();
  for (const HitAcc& h : b.hits) {
    VoxelUpdate u;
    u.key = unpackKey(h.packed);
    u.morton = VegetationOcTree::mortonCode(u.key);
    u.occupancy = hit_log;
    u.evidence = h.evidence;
    u.observations = h.observations;
    b.updates.push_back(u);
  }
  const std::size_t n_hits = b.updates.size();
  for (uint64_t f : b.free_keys) {
    if (b.hit_index.contains(f)) continue;
    VoxelUpdate u;
    u.key = unpackKey(f);
    u.morton = VegetationOcTree::mortonCode(u.key);
    u.occupancy = miss_log;
    b.updates.push_back(u);
  }
  stats_.voxel_hit_updates += n_hits;
  stats_.voxel_free_updates += b.updates.size() - n_hits;
  std::sort(b.updates.begin(), b.updates.end(),
            [](const VoxelUpdate& x, const VoxelUpdate& y) { return x.morton < y.morton; });
  b.changed.clear();
  tree_->applyBatch(b.updates, occupied_log_odds_, &b.changed);
  for (const octomap::OcTreeKey& k : b.changed) {
    markDirty(k[0], k[1]);
    if (!have_z_) {
      have_z_ = true;
      z_key_min_ = z_key_max_ = k[2];
    } else {
      z_key_min_ = std::min<int>(z_key_min_, k[2]);
      z_key_max_ = std::max<int>(z_key_max_, k[2]);
    }
  }
  ++stats_.sweeps;
  return true;
}

namespace {

/// The key window [nx0, nx1] x [ny0, ny1] that holds keys [kx0, kx1] x [ky0, ky1] and, if
/// `have`, the current window (origin cx0, cy0, size sx x sy); grown by a margin on each side
/// so a growing map reallocates rarely, clipped to the 16-bit key range.
void grownKeyWindow(int kx0, int ky0, int kx1, int ky1, bool have, int cx0, int cy0, int sx, int sy,
                    int* nx0, int* ny0, int* nx1, int* ny1) {
  constexpr int kMargin = 64;
  *nx0 = kx0 - kMargin, *ny0 = ky0 - kMargin, *nx1 = kx1 + kMargin, *ny1 = ky1 + kMargin;
  if (have) {
    *nx0 = std::min(*nx0, cx0);
    *ny0 = std::min(*ny0, cy0);
    *nx1 = std::max(*nx1, cx0 + sx - 1);
    *ny1 = std::max(*ny1, cy0 + sy - 1);
  }
  *nx0 = std::max(*nx0, 0);
  *ny0 = std::max(*ny0, 0);
  *nx1 = std::min(*nx1, 65535);
  *ny1 = std::min(*ny1, 65535);
}

}  // namespace

// ---------------------------------------------------------------------- sub-voxel heights

void VegetationMap::ensureHeights(int kx0, int ky0, int kx1, int ky1) {
  const int sx = heights_.sizeX(), sy = heights_.sizeY();
  if (!heights_.empty() && kx0 >= height_kx0_ && ky0 >= height_ky0_ && kx1 < height_kx0_ + sx &&
      ky1 < height_ky0_ + sy)
    return;
  int nx0, ny0, nx1, ny1;
  grownKeyWindow(kx0, ky0, kx1, ky1, !heights_.empty(), height_kx0_, height_ky0_, sx, sy, &nx0,
                 &ny0, &nx1, &ny1);
  const int w = nx1 - nx0 + 1, h = ny1 - ny0 + 1;
  if (heights_.empty()) {
    const double res = tree_->getResolution();
    heights_ =
        Grid2D<ColumnHeight>((nx0 - 32768) * res, (ny0 - 32768) * res, res, w, h, ColumnHeight());
  } else {
    heights_.reshape(nx0 - height_kx0_, ny0 - height_ky0_, w, h);
  }
  height_kx0_ = nx0;
  height_ky0_ = ny0;
}

const ColumnHeight* VegetationMap::columnHeight(int kx, int ky) const {
  const int ix = kx - height_kx0_, iy = ky - height_ky0_;
  if (!heights_.inside(ix, iy)) return nullptr;
  const ColumnHeight& c = heights_.at(ix, iy);
  return c.top_n || c.bottom_n ? &c : nullptr;
}

// Follows the lowest run of every hit column without reading the tree: hits at or just above
// the tracked top (within surface_min_gap) raise the top, hits far above are other patches
// (a table, a canopy), hits far below start a new lowest run (ground seen under a table).
// Where the tree's run ends elsewhere (ray casting cleared a voxel), extraction falls back to
// the voxel centres, so tracking errors cost precision, never correctness.
void VegetationMap::updateHeights() {
  Buffers& b = *buf_;
  if (b.hits.empty()) return;
  int kx0 = 65535, ky0 = 65535, kx1 = 0, ky1 = 0;
  b.hit_order.resize(b.hits.size());
  for (std::size_t i = 0; i < b.hits.size(); ++i) {
    b.hit_order[i] = static_cast<uint32_t>(i);
    const int kx = static_cast<int>(b.hits[i].packed & 0xFFFF);
    const int ky = static_cast<int>((b.hits[i].packed >> 16) & 0xFFFF);
    kx0 = std::min(kx0, kx);
    kx1 = std::max(kx1, kx);
    ky0 = std::min(ky0, ky);
    ky1 = std::max(ky1, ky);
  }
  ensureHeights(kx0, ky0, kx1, ky1);
  // packed = x | y << 16 | z << 32: ascending packed is ascending z within every column
  std::sort(b.hit_order.begin(), b.hit_order.end(),
            [&](uint32_t x, uint32_t y) { return b.hits[x].packed < b.hits[y].packed; });
  const double q = tree_->getResolution() / 254.0;
  const int gap = std::max(
      1, static_cast<int>(std::ceil(config_.surface_min_gap_m / tree_->getResolution() - 1e-9)));
  for (uint32_t i : b.hit_order) {
    const HitAcc& h = b.hits[i];
    const int kx = static_cast<int>(h.packed & 0xFFFF),
              ky = static_cast<int>((h.packed >> 16) & 0xFFFF);
    const int z = static_cast<int>(h.packed >> 32);
    ColumnHeight& c = heights_.at(kx - height_kx0_, ky - height_ky0_);
    auto resetTop = [&] {
      c.top_key = static_cast<uint16_t>(z);
      c.top_mean = 0;
      c.top_n = 0;
      mergeMean(&c.top_mean, &c.top_n, h.dz_sum, h.points, q);
    };
    auto resetBottom = [&] {
      c.bottom_key = static_cast<uint16_t>(z);
      c.bottom_mean = 0;
      c.bottom_n = 0;
      mergeMean(&c.bottom_mean, &c.bottom_n, h.dz_sum, h.points, q);
    };
    if (!c.top_n && !c.bottom_n) {
      resetTop();
      resetBottom();
      continue;
    }
    if (z < c.bottom_key - gap) {  // a new lowest run
      resetTop();
      resetBottom();
      continue;
    }
    if (z < c.bottom_key)
      resetBottom();
    else if (z == c.bottom_key)
      mergeMean(&c.bottom_mean, &c.bottom_n, h.dz_sum, h.points, q);
    if (z == c.top_key)
      mergeMean(&c.top_mean, &c.top_n, h.dz_sum, h.points, q);
    else if (z > c.top_key && z <= c.top_key + gap)
      resetTop();
  }
}

// -------------------------------------------------------------------------------- surfaces

void VegetationMap::extractSurfacesKeys(int kx0, int ky0, int kx1, int ky1,
                                        std::vector<SurfacePatch>* out) const {
  if (!have_z_ || tree_->getRoot() == nullptr) return;
  kx0 = std::max(kx0, 0);
  ky0 = std::max(ky0, 0);
  kx1 = std::min(kx1, 65535);
  ky1 = std::min(ky1, 65535);
  if (kx1 < kx0 || ky1 < ky0) return;
  const int w = kx1 - kx0 + 1;
  auto& entries = buf_->entries;
  entries.clear();
  const octomap::OcTreeKey kmin(static_cast<octomap::key_type>(kx0),
                                static_cast<octomap::key_type>(ky0),
                                static_cast<octomap::key_type>(z_key_min_));
  const octomap::OcTreeKey kmax(static_cast<octomap::key_type>(kx1),
                                static_cast<octomap::key_type>(ky1),
                                static_cast<octomap::key_type>(z_key_max_));
  const unsigned depth = tree_->getTreeDepth();
  for (auto it = tree_->begin_leafs_bbx(kmin, kmax), end = tree_->end_leafs_bbx(); it != end;
       ++it) {
    if (!(it->getLogOdds() > occupied_log_odds_)) continue;
    const octomap::OcTreeKey ik = it.getIndexKey();
    const int n = 1 << (depth - it.getDepth());
    const int x0 = std::max<int>(ik[0], kx0), x1 = std::min<int>(ik[0] + n - 1, kx1);
    const int y0 = std::max<int>(ik[1], ky0), y1 = std::min<int>(ik[1] + n - 1, ky1);
    const int z0 = std::max<int>(ik[2], z_key_min_), z1 = std::min<int>(ik[2] + n - 1, z_key_max_);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const uint64_t col = static_cast<uint64_t>(y - ky0) * w + (x - kx0);
        for (int z = z0; z <= z1; ++z)
          entries.push_back(Buffers::Entry{(col << 16) | static_cast<uint64_t>(z), &*it});
      }
  }
  std::sort(entries.begin(), entries.end(),
            [](const Buffers::Entry& a, const Buffers::Entry& b) { return a.sort < b.sort; });
  const double res = tree_->getResolution();
  const int gap = std::max(1, static_cast<int>(std::ceil(config_.surface_min_gap_m / res - 1e-9)));
  const double lmin = std::log(config_.vegetation_clamp_min / (1 - config_.vegetation_clamp_min));
  const double lmax = std::log(config_.vegetation_clamp_max / (1 - config_.vegetation_clamp_max));
  std::size_t i = 0;
  while (i < entries.size()) {
    const uint64_t col = entries[i].sort >> 16;
    const int kx = kx0 + static_cast<int>(col % w), ky = ky0 + static_cast<int>(col / w);
    const float cx = static_cast<float>(tree_->keyToCoord(static_cast<octomap::key_type>(kx)));
    const float cy = static_cast<float>(tree_->keyToCoord(static_cast<octomap::key_type>(ky)));
    while (i < entries.size() && (entries[i].sort >> 16) == col) {
      // one run
      const int zb = static_cast<int>(entries[i].sort & 0xFFFF);
      int zt = zb;
      double ev = 0.0;
      uint32_t count = 0;
      while (true) {
        const VegetationOcTreeNode* nd = entries[i].node;
        if (nd->count() > 0) {
          ev += nd->vegetationEvidence();
          count += nd->count();
        }
        zt = static_cast<int>(entries[i].sort & 0xFFFF);
        ++i;
        if (i >= entries.size() || (entries[i].sort >> 16) != col) break;
        const int zn = static_cast<int>(entries[i].sort & 0xFFFF);
        if (zn - zt - 1 >= gap) break;
      }
      SurfacePatch p;
      p.x = cx;
      p.y = cy;
      p.z = static_cast<float>(tree_->keyToCoord(static_cast<octomap::key_type>(zt)));
      p.depth = static_cast<float>((zt - zb + 1) * res);
      if (const ColumnHeight* h = columnHeight(kx, ky)) {
        const bool top = h->top_n && h->top_key == zt, bottom = h->bottom_n && h->bottom_key == zb;
        const double q = res / 254.0;
        const double top_z = top ? p.z + h->top_mean * q : p.z + 0.5 * res;
        const double zb_c = tree_->keyToCoord(static_cast<octomap::key_type>(zb));
        const double bottom_z = bottom ? zb_c + h->bottom_mean * q : zb_c - 0.5 * res;
        if (top) p.surface_z = static_cast<float>(top_z);
        if (top || bottom) p.height = static_cast<float>(std::max(0.0, top_z - bottom_z));
      }
      const double l = std::min(std::max(ev + prior_log_odds_, lmin), lmax);
      p.p_vegetation = count ? static_cast<float>(1.0 / (1.0 + std::exp(-l))) : prior_f_;
      p.count = count;
      p.kx = static_cast<uint16_t>(kx);
      p.ky = static_cast<uint16_t>(ky);
      out->push_back(p);
    }
  }
}

void VegetationMap::extractSurfaces(double min_x, double min_y, double max_x, double max_y,
                                    std::vector<SurfacePatch>* out) const {
  if (!(min_x <= max_x && min_y <= max_y)) return;
  const double f = 1.0 / tree_->getResolution();
  // Columns whose centre lies inside: key k has centre (k - 32768 + 0.5) * res.
  auto lo = [&](double v) { return static_cast<int>(std::ceil(v * f - 0.5)) + 32768; };
  auto hi = [&](double v) { return static_cast<int>(std::floor(v * f - 0.5)) + 32768; };
  const double lim = 32768.0 / f;
  if (!(std::abs(min_x) < lim * 2 && std::abs(max_x) < lim * 2 && std::abs(min_y) < lim * 2 &&
        std::abs(max_y) < lim * 2))
    return;
  extractSurfacesKeys(lo(min_x), lo(min_y), hi(max_x), hi(max_y), out);
}

int VegetationMap::drivablePatch(const SurfacePatch* patches, std::size_t n,
                                 ColumnState* state) const {
  if (n == 0) {
    if (state) *state = ColumnState::Unknown;
    return -1;
  }
  const SurfacePatch& g = patches[0];
  bool obstacle = g.extent() >= config_.obstacle_min_height_m - 1e-6;
  if (n > 1) {
    const double res = tree_->getResolution();
    // bottom face of the next patch above minus the top face of this one
    const double clearance = (patches[1].z - patches[1].depth + 0.5 * res) - (g.z + 0.5 * res);
    if (clearance < config_.robot_height_m) obstacle = true;
  }
  if (state) *state = obstacle ? ColumnState::Obstacle : ColumnState::Surface;
  return 0;
}

// ---------------------------------------------------------------------------------- layers

void VegetationMap::ensureLayers(int kx0, int ky0, int kx1, int ky1) {
  const double res = tree_->getResolution();
  const int sx = layers_.vegetation.sizeX(), sy = layers_.vegetation.sizeY();
  if (!layers_.vegetation.empty() && kx0 >= layer_kx0_ && ky0 >= layer_ky0_ &&
      kx1 < layer_kx0_ + sx && ky1 < layer_ky0_ + sy)
    return;
  int nx0, ny0, nx1, ny1;
  grownKeyWindow(kx0, ky0, kx1, ky1, !layers_.vegetation.empty(), layer_kx0_, layer_ky0_, sx, sy,
                 &nx0, &ny0, &nx1, &ny1);
  const int w = nx1 - nx0 + 1, h = ny1 - ny0 + 1;
  if (layers_.vegetation.empty()) {
    const double ox = (nx0 - 32768) * res, oy = (ny0 - 32768) * res;
    layers_.vegetation = Grid2D<int8_t>(ox, oy, res, w, h, -1);
    layers_.elevation = Grid2D<float>(ox, oy, res, w, h, std::numeric_limits<float>::quiet_NaN());
    layers_.cost = Grid2D<int8_t>(ox, oy, res, w, h, -1);
    layers_.state = Grid2D<uint8_t>(ox, oy, res, w, h, static_cast<uint8_t>(ColumnState::Unknown));
  } else {
    const int dx = nx0 - layer_kx0_, dy = ny0 - layer_ky0_;
    layers_.vegetation.reshape(dx, dy, w, h);
    layers_.elevation.reshape(dx, dy, w, h);
    layers_.cost.reshape(dx, dy, w, h);
    layers_.state.reshape(dx, dy, w, h);
  }
  layer_kx0_ = nx0;
  layer_ky0_ = ny0;
}

void VegetationMap::recomputeColumns(int kx0, int ky0, int kx1, int ky1) {
  for (int ky = ky0; ky <= ky1; ++ky)
    for (int kx = kx0; kx <= kx1; ++kx) {
      const int ix = kx - layer_kx0_, iy = ky - layer_ky0_;
      layers_.vegetation.at(ix, iy) = -1;
      layers_.elevation.at(ix, iy) = std::numeric_limits<float>::quiet_NaN();
      layers_.state.at(ix, iy) = static_cast<uint8_t>(ColumnState::Unknown);
    }
  std::vector<SurfacePatch> patches;
  extractSurfacesKeys(kx0, ky0, kx1, ky1, &patches);
  std::size_t i = 0;
  while (i < patches.size()) {
    std::size_t j = i + 1;
    while (j < patches.size() && patches[j].kx == patches[i].kx && patches[j].ky == patches[i].ky)
      ++j;
    ColumnState st;
    const int d = drivablePatch(&patches[i], j - i, &st);
    if (d >= 0) {
      const SurfacePatch& p = patches[i + d];
      const int ix = p.kx - layer_kx0_, iy = p.ky - layer_ky0_;
      layers_.vegetation.at(ix, iy) =
          p.count ? static_cast<int8_t>(std::lround(100.0 * p.p_vegetation)) : int8_t(-1);
      layers_.elevation.at(ix, iy) = p.topZ();
      layers_.state.at(ix, iy) = static_cast<uint8_t>(st);
    }
    i = j;
  }
  stats_.layer_cells += static_cast<uint64_t>(kx1 - kx0 + 1) * (ky1 - ky0 + 1);
}

void VegetationMap::recomputeCost(int kx0, int ky0, int kx1, int ky1) {
  const int sx = layers_.cost.sizeX(), sy = layers_.cost.sizeY();
  const int ix0 = std::max(0, kx0 - layer_kx0_), iy0 = std::max(0, ky0 - layer_ky0_);
  const int ix1 = std::min(sx - 1, kx1 - layer_kx0_), iy1 = std::min(sy - 1, ky1 - layer_ky0_);
  const double step = config_.max_step_m + 1e-6;
  for (int iy = iy0; iy <= iy1; ++iy)
    for (int ix = ix0; ix <= ix1; ++ix) {
      const auto st = static_cast<ColumnState>(layers_.state.at(ix, iy));
      int8_t c;
      if (st == ColumnState::Unknown) {
        c = -1;
      } else if (st == ColumnState::Obstacle) {
        c = 100;
      } else {
        const float z = layers_.elevation.at(ix, iy);
        bool lethal = false;
        for (int dy = -1; dy <= 1 && !lethal; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            if (!dx && !dy) continue;
            const int nx = ix + dx, ny = iy + dy;
            if (!layers_.elevation.inside(nx, ny)) continue;
            const float zn = layers_.elevation.at(nx, ny);
            if (std::isfinite(zn) && std::abs(zn - z) > step) {
              lethal = true;
              break;
            }
          }
        const int8_t v = layers_.vegetation.at(ix, iy);
        if (v >= 0 && v / 100.0 >= config_.vegetation_lethal_probability) lethal = true;
        if (lethal)
          c = 100;
        else if (v < 0)
          c = static_cast<int8_t>(config_.unclassified_cost);
        else
          c = static_cast<int8_t>(std::lround(config_.vegetation_cost_max * (v / 100.0)));
      }
      layers_.cost.at(ix, iy) = c;
    }
}

std::size_t VegetationMap::updateLayers() {
  Buffers& b = *buf_;
  if (b.dirty_tiles.empty()) return 0;
  std::sort(b.dirty_tiles.begin(), b.dirty_tiles.end());
  const int t = 1 << kTileBits;
  int kx0 = 65535, ky0 = 65535, kx1 = 0, ky1 = 0;
  for (uint64_t tile : b.dirty_tiles) {
    const int tx = static_cast<int>(tile & 0xFFFF) * t, ty = static_cast<int>(tile >> 16) * t;
    kx0 = std::min(kx0, tx);
    ky0 = std::min(ky0, ty);
    kx1 = std::max(kx1, tx + t - 1);
    ky1 = std::max(ky1, ty + t - 1);
  }
  ensureLayers(kx0 - 1, ky0 - 1, kx1 + 1, ky1 + 1);
  for (uint64_t tile : b.dirty_tiles) {
    const int tx = static_cast<int>(tile & 0xFFFF) * t, ty = static_cast<int>(tile >> 16) * t;
    recomputeColumns(tx, ty, tx + t - 1, ty + t - 1);
  }
  // Cost one column beyond every dirty tile: the step test reads the neighbours' elevation.
  for (uint64_t tile : b.dirty_tiles) {
    const int tx = static_cast<int>(tile & 0xFFFF) * t, ty = static_cast<int>(tile >> 16) * t;
    recomputeCost(tx - 1, ty - 1, tx + t, ty + t);
  }
  const std::size_t cells = b.dirty_tiles.size() * static_cast<std::size_t>(t * t);
  b.dirty_tiles.clear();
  b.dirty_set.clear();
  ++stats_.layer_updates;
  return cells;
}

std::size_t VegetationMap::rebuildLayers() {
  layers_ = MapLayers();
  layer_kx0_ = layer_ky0_ = 0;
  buf_->dirty_tiles.clear();
  buf_->dirty_set.clear();
  have_z_ = false;
  if (tree_->getRoot() == nullptr) return 0;
  const unsigned depth = tree_->getTreeDepth();
  for (auto it = tree_->begin_leafs(), end = tree_->end_leafs(); it != end; ++it) {
    if (!(it->getLogOdds() > occupied_log_odds_)) continue;
    const octomap::OcTreeKey ik = it.getIndexKey();
    const int n = 1 << (depth - it.getDepth());
    for (int y = ik[1]; y < ik[1] + n; y += 1 << kTileBits)
      for (int x = ik[0]; x < ik[0] + n; x += 1 << kTileBits) markDirty(x, y);
    if (!have_z_) {
      have_z_ = true;
      z_key_min_ = ik[2];
      z_key_max_ = ik[2] + n - 1;
    } else {
      z_key_min_ = std::min<int>(z_key_min_, ik[2]);
      z_key_max_ = std::max<int>(z_key_max_, ik[2] + n - 1);
    }
  }
  return updateLayers();
}

double VegetationMap::bytesPerVoxel() const {
  const std::size_t leaves = tree_->getNumLeafNodes();
  return leaves ? static_cast<double>(tree_->memoryUsage()) / leaves : 0.0;
}

}  // namespace vegetation_nav
