// Map files: one file holding a text header (flat `key: value` metadata, KeyValueFile) and the
// tree payload (OctoMap's node stream with our node data), written atomically. Layout:
//
//   VEGNAV_MAP\n
//   # comment lines\n
//   key: value\n ...            (KeyValueFile; format_version, resolution, prior, ...)
//   end_header\n
//   <payload_bytes bytes: per node, depth first: float occupancy log-odds, int16 vegetation
//    evidence (steps of 1/1024 log-odds), uint16 count, uint8 child flags; little endian>
//
// Integrity: payload_bytes and an FNV-1a 64 checksum of the payload are in the header, and
// the payload parser checks the structure itself, so a truncated, bit-flipped or foreign file
// is refused before anything of the running map is touched.
#include <chrono>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <ctime>

#include "vegetation_nav/core/io/atomic_file.hpp"
#include "vegetation_nav/core/io/key_value_file.hpp"
#include "vegetation_nav/core/map/vegetation_map.hpp"

namespace vegetation_nav {

const char* const VegetationMap::kMagic = "VEGNAV_MAP";

namespace {

constexpr const char* kEndHeader = "end_header\n";
constexpr std::size_t kMaxHeaderBytes = 64 * 1024;

uint64_t fnv1a64(const std::string& s) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

std::string hex64(uint64_t v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%016" PRIx64, v);
  return buf;
}

std::string utcNow() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm;
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

/// What a file that is not ours looks like, for the error message.
std::string describeForeign(const std::string& data) {
  if (data.empty()) return "the file is empty";
  if (data.compare(0, 28, "# Octomap OcTree binary file") == 0)
    return "it is a plain OctoMap .bt file (occupancy only, no vegetation data); "
           "vegetation maps start with 'VEGNAV_MAP'";
  if (data.compare(0, 21, "# Octomap OcTree file") == 0)
    return "it is a plain OctoMap .ot file, not a vegetation map (no 'VEGNAV_MAP' header)";
  return "not a vegetation map (it does not start with 'VEGNAV_MAP')";
}

}  // namespace

std::string VegetationMap::serialize(const std::string& creator) const {
  std::string payload;
  tree_->writePayload(&payload);
  KeyValueFile kv;
  kv.set("format_version", std::to_string(kFormatVersion));
  kv.set("tree_type", tree_->getTreeType());
  kv.set("resolution", tree_->getResolution());
  kv.set("frame_id", config_.frame_id);
  kv.set("prior", config_.prior);
  kv.set("vegetation_clamp_min", config_.vegetation_clamp_min);
  kv.set("vegetation_clamp_max", config_.vegetation_clamp_max);
  kv.set("vegetation_log_odds_step",
         static_cast<double>(VegetationOcTreeNode::kVegetationLogOddsStep));
  kv.set("prob_hit", config_.prob_hit);
  kv.set("prob_miss", config_.prob_miss);
  kv.set("occupancy_clamp_min", config_.occupancy_clamp_min);
  kv.set("occupancy_clamp_max", config_.occupancy_clamp_max);
  kv.set("created_utc", utcNow());
  kv.set("creator", creator.empty() ? std::string("vegetation_nav") : creator);
  kv.set("sweeps_inserted", std::to_string(stats_.sweeps));
  kv.set("nodes", std::to_string(tree_->size()));
  kv.set("payload_bytes", std::to_string(payload.size()));
  kv.set("payload_fnv1a64", hex64(fnv1a64(payload)));
  std::string out = std::string(kMagic) + "\n";
  out += "# vegetation_nav vegetation map (OctoMap tree + vegetation log-odds per voxel).\n"
         "# After 'end_header': payload_bytes of nodes, depth first: float32 occupancy log-odds,\n"
         "# int16 vegetation evidence (x vegetation_log_odds_step, relative to logit(prior)),\n"
         "# uint16 observation count, uint8 child flags; little endian.\n";
  out += kv.toString();
  out += kEndHeader;
  out += payload;
  return out;
}

bool VegetationMap::save(const std::string& path, std::string* err) {
  std::string why;
  if (!writeFileAtomic(path, serialize(), &why)) {
    ++stats_.save_failures;
    if (err) *err = "saving the vegetation map failed (previous file kept): " + why;
    return false;
  }
  ++stats_.saves;
  return true;
}

bool VegetationMap::load(const std::string& path, std::string* err) {
  std::string data, why;
  if (!readFile(path, &data, &why)) {
    ++stats_.load_failures;
    if (err) *err = "cannot read map file: " + why;
    return false;
  }
  return deserialize(data, path, err);
}

bool VegetationMap::deserialize(const std::string& data, const std::string& name,
                                std::string* err) {
  auto fail = [&](const std::string& what) {
    ++stats_.load_failures;
    if (err) *err = "map file '" + name + "' refused (map in memory kept): " + what;
    return false;
  };
  const std::string magic = std::string(kMagic) + "\n";
  if (data.compare(0, magic.size(), magic) != 0) return fail(describeForeign(data));
  const std::size_t end = data.find(std::string("\n") + kEndHeader, magic.size() - 1);
  if (end == std::string::npos || end > kMaxHeaderBytes)
    return fail("no 'end_header' line (truncated header?)");
  const std::string header = data.substr(magic.size(), end + 1 - magic.size());
  const std::size_t payload_at = end + 1 + std::string(kEndHeader).size();
  KeyValueFile kv;
  std::string why;
  if (!kv.parse(header, &why)) return fail("malformed header: " + why);
  long version = 0;
  if (!kv.getInt("format_version", &version, &why)) return fail(why);
  if (version != kFormatVersion)
    return fail("format_version " + std::to_string(version) + " is not supported (this build " +
                "reads version " + std::to_string(kFormatVersion) + ")");
  std::string tree_type, frame;
  if (!kv.getString("tree_type", &tree_type, &why)) return fail(why);
  if (tree_type != "VegetationOcTree") return fail("tree_type '" + tree_type + "' is not VegetationOcTree");
  double step = 0.0;
  if (!kv.getDouble("vegetation_log_odds_step", &step, &why)) return fail(why);
  if (step != static_cast<double>(VegetationOcTreeNode::kVegetationLogOddsStep))
    return fail("vegetation_log_odds_step " + std::to_string(step) + " differs from this build's");
  if (!kv.getString("frame_id", &frame, &why)) return fail(why);
  if (frame != config_.frame_id)
    return fail("the map is in frame '" + frame + "', this map is configured for '" +
                config_.frame_id + "'");
  VegetationMapConfig c = config_;
  if (!kv.getDouble("resolution", &c.resolution_m, &why) || !kv.getDouble("prior", &c.prior, &why) ||
      !kv.getDouble("vegetation_clamp_min", &c.vegetation_clamp_min, &why) ||
      !kv.getDouble("vegetation_clamp_max", &c.vegetation_clamp_max, &why))
    return fail(why);
  if (!c.validate(&why)) return fail("metadata out of range: " + why);
  long payload_bytes = 0;
  std::string checksum;
  if (!kv.getInt("payload_bytes", &payload_bytes, &why) ||
      !kv.getString("payload_fnv1a64", &checksum, &why))
    return fail(why);
  const std::size_t have = data.size() - std::min(data.size(), payload_at);
  if (payload_bytes < 0 || static_cast<std::size_t>(payload_bytes) != have)
    return fail("truncated or padded: the header announces " + std::to_string(payload_bytes) +
                " payload bytes, the file has " + std::to_string(have));
  const std::string payload = data.substr(payload_at);
  if (hex64(fnv1a64(payload)) != checksum)
    return fail("corrupt: payload checksum " + hex64(fnv1a64(payload)) + " != " + checksum +
                " in the header");
  std::unique_ptr<VegetationOcTree> tree(new VegetationOcTree(c.resolution_m));
  if (!tree->readPayload(payload, &why)) return fail("corrupt tree data: " + why);

  // Accepted: swap in the new tree with the file's map-defining parameters.
  config_ = c;
  tree_.swap(tree);
  applyConfigToTree();
  // The file holds no sub-voxel heights: the loaded columns use voxel centres until re-seen.
  heights_ = Grid2D<ColumnHeight>();
  height_kx0_ = height_ky0_ = 0;
  // The loaded tree keeps OctoMap's sensor model of this config, the file's clamps for data.
  rebuildLayers();
  ++stats_.loads;
  return true;
}

}  // namespace vegetation_nav
