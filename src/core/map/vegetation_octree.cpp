#include "vegetation_nav/core/map/vegetation_octree.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <istream>
#include <ostream>
#include <sstream>

namespace vegetation_nav {

static_assert(sizeof(VegetationOcTreeNode) == 16,
              "VegetationOcTreeNode is meant to stay 16 bytes (children pointer, float, 2 x 16 bit)");

// ------------------------------------------------------------------------------------ node

void VegetationOcTreeNode::setVegetationEvidence(float evidence, float lo, float hi) {
  float e = std::min(std::max(evidence, lo), hi);
  e = std::min(std::max(e, -kVegetationLogOddsMax), kVegetationLogOddsMax);
  vegetation_ = static_cast<int16_t>(std::lround(e / kVegetationLogOddsStep));
}

void VegetationOcTreeNode::updateVegetationChildren() {
  if (children == nullptr) return;
  int32_t sum = 0, n = 0;
  uint16_t max_count = 0;
  for (unsigned i = 0; i < 8; ++i) {
    const auto* c = static_cast<const VegetationOcTreeNode*>(children[i]);
    if (c == nullptr || c->count_ == 0) continue;
    sum += c->vegetation_;
    ++n;
    max_count = std::max(max_count, c->count_);
  }
  vegetation_ = n ? static_cast<int16_t>(std::lround(static_cast<double>(sum) / n)) : 0;
  count_ = max_count;
}

void VegetationOcTreeNode::updateOccupancyChildren() {
  octomap::OcTreeNode::updateOccupancyChildren();
  updateVegetationChildren();
}

std::istream& VegetationOcTreeNode::readData(std::istream& s) {
  s.read(reinterpret_cast<char*>(&value), sizeof(value));
  s.read(reinterpret_cast<char*>(&vegetation_), sizeof(vegetation_));
  s.read(reinterpret_cast<char*>(&count_), sizeof(count_));
  return s;
}

std::ostream& VegetationOcTreeNode::writeData(std::ostream& s) const {
  s.write(reinterpret_cast<const char*>(&value), sizeof(value));
  s.write(reinterpret_cast<const char*>(&vegetation_), sizeof(vegetation_));
  s.write(reinterpret_cast<const char*>(&count_), sizeof(count_));
  return s;
}

// ------------------------------------------------------------------------------------ tree

VegetationOcTree::StaticMemberInitializer VegetationOcTree::vegetationOcTreeMemberInit;

VegetationOcTree::VegetationOcTree(double resolution)
    : octomap::OccupancyOcTreeBase<VegetationOcTreeNode>(resolution) {
  vegetationOcTreeMemberInit.ensureLinking();
}

void VegetationOcTree::setVegetationClamp(float evidence_min, float evidence_max) {
  veg_min_ = std::max(evidence_min, -VegetationOcTreeNode::kVegetationLogOddsMax);
  veg_max_ = std::min(evidence_max, VegetationOcTreeNode::kVegetationLogOddsMax);
}

bool VegetationOcTree::isNodeCollapsible(const VegetationOcTreeNode* node) const {
  if (!nodeChildExists(node, 0)) return false;
  const VegetationOcTreeNode* first = getNodeChild(node, 0);
  if (nodeHasChildren(first)) return false;
  for (unsigned i = 1; i < 8; ++i) {
    if (!nodeChildExists(node, i)) return false;
    const VegetationOcTreeNode* c = getNodeChild(node, i);
    if (nodeHasChildren(c)) return false;
    if (c->getLogOdds() != first->getLogOdds() || c->vegetationRaw() != first->vegetationRaw() ||
        c->count() != first->count())
      return false;
  }
  return true;
}

namespace {
inline uint64_t spread3(uint64_t v) {  // 16 bits -> every third bit of 48
  v &= 0xFFFFull;
  v = (v | (v << 16)) & 0x0000FF0000FFull;
  v = (v | (v << 8)) & 0x00F00F00F00Full;
  v = (v | (v << 4)) & 0x0C30C30C30C3ull;
  v = (v | (v << 2)) & 0x249249249249ull;
  return v;
}
}  // namespace

uint64_t VegetationOcTree::mortonCode(const octomap::OcTreeKey& key) {
  return spread3(key[0]) | (spread3(key[1]) << 1) | (spread3(key[2]) << 2);
}

VegetationOcTreeNode* VegetationOcTree::updateVegetation(const octomap::OcTreeKey& key,
                                                         float evidence, uint32_t observations) {
  std::vector<VoxelUpdate> one(1);
  one[0].key = key;
  one[0].morton = mortonCode(key);
  one[0].evidence = evidence;
  one[0].observations = observations;
  applyBatch(one);
  return search(key);
}

struct VegetationOcTree::BatchCtx {
  std::size_t leaves_changed = 0;
  float occupied_log_odds = 0.0f;
  std::vector<octomap::OcTreeKey>* state_changed = nullptr;
};

bool VegetationOcTree::leafUnchanged(const VegetationOcTreeNode* node, const VoxelUpdate* b,
                                     const VoxelUpdate* e) const {
  const float v = node->getLogOdds();
  for (const VoxelUpdate* u = b; u != e; ++u) {
    if (u->observations != 0 || u->evidence != 0.0f) return false;
    if (u->occupancy > 0.0f && v < clamping_thres_max) return false;
    if (u->occupancy < 0.0f && v > clamping_thres_min) return false;
  }
  return true;
}

bool VegetationOcTree::applyLeaf(VegetationOcTreeNode* node, bool created, const VoxelUpdate& u,
                                 BatchCtx* ctx) const {
  const bool occupied_before = !created && node->getLogOdds() > ctx->occupied_log_odds;
  bool changed = created, veg_changed = false;
  if (u.occupancy != 0.0f) {
    const float before = node->getLogOdds();
    updateNodeLogOdds(node, u.occupancy);
    changed = changed || node->getLogOdds() != before;
  }
  if (u.observations != 0 || u.evidence != 0.0f) {
    const int16_t before = node->vegetationRaw();
    const uint16_t count_before = node->count();
    node->setVegetationEvidence(node->vegetationEvidence() + u.evidence, veg_min_, veg_max_);
    node->addCount(u.observations);
    veg_changed = node->vegetationRaw() != before || node->count() != count_before;
    changed = changed || veg_changed;
  }
  if (changed) ++ctx->leaves_changed;
  if (ctx->state_changed &&
      (veg_changed || occupied_before != (node->getLogOdds() > ctx->occupied_log_odds)))
    ctx->state_changed->push_back(u.key);
  return changed;
}

bool VegetationOcTree::applyBatchRecurs(VegetationOcTreeNode* node, bool node_just_created,
                                        unsigned depth, const VoxelUpdate* b,
                                        const VoxelUpdate* e, BatchCtx* ctx) {
  if (depth == tree_depth) {
    // Unique keys: exactly one update reaches a leaf.
    return applyLeaf(node, node_just_created, *b, ctx);
  }
  // A pruned node (no children, not new) stands for eight equal leaves: leave it alone when
  // no update would change it (OctoMap's updateNode skips saturated leaves the same way).
  if (!node_just_created && !nodeHasChildren(node) && leafUnchanged(node, b, e)) return false;
  const unsigned shift = 3 * (tree_depth - 1 - depth);
  bool changed = node_just_created, expanded = false;
  const VoxelUpdate* it = b;
  while (it != e) {
    const unsigned pos = static_cast<unsigned>((it->morton >> shift) & 7u);
    const VoxelUpdate* jt = it + 1;
    while (jt != e && static_cast<unsigned>((jt->morton >> shift) & 7u) == pos) ++jt;
    bool created = false;
    if (!nodeChildExists(node, pos)) {
      if (!nodeHasChildren(node) && !node_just_created) {
        expandNode(node);  // pruned: the children get the parent's data
        expanded = true;
      } else {
        createNodeChild(node, pos);
        created = true;
      }
    }
    if (applyBatchRecurs(getNodeChild(node, pos), created, depth + 1, it, jt, ctx)) changed = true;
    it = jt;
  }
  if ((changed || expanded) && !pruneNode(node)) node->updateOccupancyChildren();
  return changed;
}

std::size_t VegetationOcTree::applyBatch(const std::vector<VoxelUpdate>& updates,
                                         float occupied_log_odds,
                                         std::vector<octomap::OcTreeKey>* state_changed) {
  if (updates.empty()) return 0;
  bool created_root = false;
  if (root == nullptr) {
    root = new VegetationOcTreeNode();
    ++tree_size;
    created_root = true;
  }
  BatchCtx ctx;
  ctx.occupied_log_odds = occupied_log_odds;
  ctx.state_changed = state_changed;
  applyBatchRecurs(root, created_root, 0, updates.data(), updates.data() + updates.size(), &ctx);
  return ctx.leaves_changed;
}

namespace {
bool identicalRecurs(const VegetationOcTree& a, const VegetationOcTreeNode* na,
                     const VegetationOcTree& b, const VegetationOcTreeNode* nb) {
  if (!(*na == *nb)) return false;
  for (unsigned i = 0; i < 8; ++i) {
    const bool ea = a.nodeChildExists(na, i), eb = b.nodeChildExists(nb, i);
    if (ea != eb) return false;
    if (ea && !identicalRecurs(a, a.getNodeChild(na, i), b, b.getNodeChild(nb, i))) return false;
  }
  return true;
}
}  // namespace

bool VegetationOcTree::identical(const VegetationOcTree& other) const {
  if (resolution != other.resolution) return false;
  if ((root == nullptr) != (other.root == nullptr)) return false;
  if (root == nullptr) return true;
  return identicalRecurs(*this, root, other, other.root);
}

void VegetationOcTree::writePayload(std::string* out) const {
  std::ostringstream s(std::ios::out | std::ios::binary);
  writeData(s);  // OcTreeBaseImpl: NODE::writeData + child flags, depth first
  *out = s.str();
}

namespace {
struct PayloadReader {
  explicit PayloadReader(const std::string& d) : data(d) {}
  const std::string& data;
  std::size_t pos = 0;
  std::string error;

  bool fail(const std::string& what) {
    if (error.empty()) error = what + " at byte " + std::to_string(pos);
    return false;
  }
};

bool readNodeRecurs(VegetationOcTree* tree, VegetationOcTreeNode* node, unsigned depth,
                    unsigned tree_depth, PayloadReader* r) {
  constexpr std::size_t need = VegetationOcTreeNode::kDataBytes + 1;
  if (r->data.size() - r->pos < need) return r->fail("tree data ends inside a node");
  float value;
  int16_t veg;
  uint16_t count;
  const char* p = r->data.data() + r->pos;
  std::memcpy(&value, p, sizeof(value));
  std::memcpy(&veg, p + 4, sizeof(veg));
  std::memcpy(&count, p + 6, sizeof(count));
  const uint8_t flags = static_cast<uint8_t>(p[8]);
  if (!std::isfinite(value)) return r->fail("non-finite occupancy");
  if (depth == tree_depth && flags != 0) return r->fail("a leaf at full depth has children");
  node->setLogOdds(value);
  node->setVegetationRaw(veg);
  node->setCount(count);
  r->pos += need;
  for (unsigned i = 0; i < 8; ++i) {
    if (!(flags & (1u << i))) continue;
    VegetationOcTreeNode* child = tree->createNodeChild(node, i);
    if (!readNodeRecurs(tree, child, depth + 1, tree_depth, r)) return false;
  }
  return true;
}
}  // namespace

bool VegetationOcTree::readPayload(const std::string& data, std::string* err) {
  clear();
  if (data.empty()) return true;
  root = new VegetationOcTreeNode();
  tree_size = 1;
  size_changed = true;
  PayloadReader r(data);
  if (!readNodeRecurs(this, root, 0, tree_depth, &r)) {
    if (err) *err = r.error;
    clear();
    return false;
  }
  if (r.pos != data.size()) {
    if (err) *err = std::to_string(data.size() - r.pos) + " bytes after the end of the tree";
    clear();
    return false;
  }
  return true;
}

}  // namespace vegetation_nav
