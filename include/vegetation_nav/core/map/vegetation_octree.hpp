#pragma once
/// @file An OctoMap occupancy tree whose nodes also carry vegetation evidence (Wurm et al.
/// 2009, Sec. V-B, eq. 12), built like octomap's ColorOcTree: a node subclass that copies,
/// compares, reads and writes the extra data, and a tree registered with OctoMap's tree
/// factory. Unlike ColorOcTree, pruning compares the vegetation data too, so a pruned node
/// never loses what its children knew.
///
/// Node layout (16 bytes on 64-bit, measured by bench_map and a static_assert):
///   children pointer (8) | occupancy log-odds float (4) | vegetation int16 (2) | count uint16 (2)
/// The vegetation value is the accumulated log-odds evidence sum_t [logit P(v|z_t) - logit P(v)]
/// quantized in steps of kVegetationLogOddsStep; the vegetation log-odds of the voxel is that
/// plus logit(prior) (the prior lives in the map, not in every node), so a node that never saw
/// evidence holds 0 = "exactly the prior", whatever the prior is.
#include <octomap/OcTreeNode.h>
#include <octomap/OccupancyOcTreeBase.h>

#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

namespace vegetation_nav {

class VegetationOcTree;

/// One voxel: OctoMap occupancy plus vegetation evidence and an observation count.
class VegetationOcTreeNode : public octomap::OcTreeNode {
 public:
  friend class VegetationOcTree;

  /// [log-odds] quantization step of the stored vegetation evidence (int16: +-32 log-odds).
  static constexpr float kVegetationLogOddsStep = 1.0f / 1024.0f;
  static constexpr float kVegetationLogOddsMax = 32767 * kVegetationLogOddsStep;

  VegetationOcTreeNode() : octomap::OcTreeNode() {}
  /// Copies the data of one node; like OctoMap's own copy constructor it does NOT copy
  /// children as VegetationOcTreeNode (OcTreeDataNode slices them), which is why
  /// VegetationOcTree cannot be copied.
  VegetationOcTreeNode(const VegetationOcTreeNode& rhs)
      : octomap::OcTreeNode(rhs), vegetation_(rhs.vegetation_), count_(rhs.count_) {}

  /// Occupancy, vegetation and count all equal (what pruning requires).
  bool operator==(const VegetationOcTreeNode& rhs) const {
    return rhs.value == value && rhs.vegetation_ == vegetation_ && rhs.count_ == count_;
  }
  void copyData(const VegetationOcTreeNode& from) {
    octomap::OcTreeNode::copyData(from);
    vegetation_ = from.vegetation_;
    count_ = from.count_;
  }

  /// [log-odds] accumulated vegetation evidence (0 = no evidence, the prior).
  float vegetationEvidence() const { return vegetation_ * kVegetationLogOddsStep; }
  /// Raw quantized evidence (file I/O, exact comparisons).
  int16_t vegetationRaw() const { return vegetation_; }
  /// Sets the evidence, rounded to the quantization step and clamped to [lo, hi].
  void setVegetationEvidence(float evidence, float lo, float hi);
  void setVegetationRaw(int16_t v) { vegetation_ = v; }
  /// Points with vegetation evidence that hit this voxel (saturates at 65535).
  uint16_t count() const { return count_; }
  void setCount(uint16_t c) { count_ = c; }
  void addCount(uint32_t n) {
    const uint32_t c = count_ + n;
    count_ = static_cast<uint16_t>(c > 65535u ? 65535u : c);
  }
  bool hasVegetationEvidence() const { return count_ > 0; }

  /// Inner nodes: occupancy = max of the children (OctoMap's conservative choice); vegetation
  /// = mean evidence of the children that have evidence (count > 0); count = max child count.
  /// Called by OctoMap's update/prune recursion (it calls NODE::updateOccupancyChildren).
  void updateOccupancyChildren();
  /// Only the vegetation part of updateOccupancyChildren().
  void updateVegetationChildren();

  // File I/O (OctoMap stream layout: per node its data, then a byte of child flags).
  std::istream& readData(std::istream& s);
  std::ostream& writeData(std::ostream& s) const;
  /// Bytes writeData() emits per node.
  static constexpr std::size_t kDataBytes = sizeof(float) + sizeof(int16_t) + sizeof(uint16_t);

 protected:
  int16_t vegetation_ = 0;
  uint16_t count_ = 0;
};

/// One update of a voxel in a batch (VegetationOcTree::applyBatch).
struct VoxelUpdate {
  uint64_t morton = 0;       ///< child indices from the root down, 3 bits per level
  octomap::OcTreeKey key;
  float occupancy = 0.0f;    ///< [log-odds] added to occupancy (clamped by the tree's thresholds)
  float evidence = 0.0f;     ///< [log-odds] added to the vegetation evidence
  uint32_t observations = 0; ///< points with evidence behind `evidence` (added to count)
};

class VegetationOcTree : public octomap::OccupancyOcTreeBase<VegetationOcTreeNode> {
 public:
  /// @param resolution [m] leaf edge length.
  explicit VegetationOcTree(double resolution);
  VegetationOcTree(const VegetationOcTree&) = delete;  // OctoMap's copy slices the nodes
  VegetationOcTree& operator=(const VegetationOcTree&) = delete;

  /// Virtual constructor for OctoMap's tree factory (AbstractOcTree::read of .ot files).
  VegetationOcTree* create() const override { return new VegetationOcTree(resolution); }
  std::string getTreeType() const override { return "VegetationOcTree"; }

  /// Collapsible only if all eight children exist, are leaves and have equal occupancy AND
  /// vegetation evidence AND count (ColorOcTree compares occupancy only and loses colour).
  bool isNodeCollapsible(const VegetationOcTreeNode* node) const override;

  /// Vegetation clamp [log-odds of evidence] applied by applyBatch / updateVegetation.
  void setVegetationClamp(float evidence_min, float evidence_max);
  float vegetationClampMin() const { return veg_min_; }
  float vegetationClampMax() const { return veg_max_; }

  /// Adds evidence to the leaf at `key` (creating it if needed, occupancy untouched) and
  /// counts `observations`; inner nodes and pruning are updated on the way back up.
  VegetationOcTreeNode* updateVegetation(const octomap::OcTreeKey& key, float evidence,
                                         uint32_t observations);

  /// The 48-bit code whose 3-bit groups, most significant first, are the child indices of
  /// `key` from the root down: sorting updates by it gives OctoMap's depth-first order.
  static uint64_t mortonCode(const octomap::OcTreeKey& key);

  /// Applies updates sorted by `morton` with unique keys, descending the tree once for the
  /// whole batch (shared path prefixes are visited once; inner nodes are summarized and
  /// pruned once per batch instead of once per voxel). Leaf semantics are OctoMap's
  /// updateNode: occupancy += update clamped to the thresholds; pruned nodes are expanded
  /// only when an update would change them. Returns the number of leaves changed.
  /// If `state_changed` is given, the keys of leaves whose vegetation data changed or whose
  /// occupancy crossed `occupied_log_odds` (either way; a new leaf counts as unoccupied before)
  /// are appended to it: what can change a surface.
  std::size_t applyBatch(const std::vector<VoxelUpdate>& updates, float occupied_log_odds = 0.0f,
                         std::vector<octomap::OcTreeKey>* state_changed = nullptr);

  /// Structural equality, node by node (data and child layout), for tests and round trips.
  bool identical(const VegetationOcTree& other) const;

  /// Raw tree payload: OctoMap's stream layout (node data, then child flags, depth first).
  void writePayload(std::string* out) const;
  /// Replaces the tree by the payload `data` (as written by writePayload). Checks every
  /// byte against the layout (depth <= 16, leaves have no children, no trailing bytes) instead
  /// of trusting it like OctoMap's readData. False + *err (with the byte offset) on any
  /// mismatch; the tree is cleared then.
  bool readPayload(const std::string& data, std::string* err);

 protected:
  struct BatchCtx;
  bool applyBatchRecurs(VegetationOcTreeNode* node, bool node_just_created, unsigned depth,
                        const VoxelUpdate* begin, const VoxelUpdate* end, BatchCtx* ctx);
  bool leafUnchanged(const VegetationOcTreeNode* node, const VoxelUpdate* begin,
                     const VoxelUpdate* end) const;
  bool applyLeaf(VegetationOcTreeNode* node, bool created, const VoxelUpdate& u,
                 BatchCtx* ctx) const;

  float veg_min_ = -VegetationOcTreeNode::kVegetationLogOddsMax;
  float veg_max_ = VegetationOcTreeNode::kVegetationLogOddsMax;

  /// Registers the tree type with OctoMap's factory once (ColorOcTree's pattern).
  class StaticMemberInitializer {
   public:
    StaticMemberInitializer() {
      VegetationOcTree* tree = new VegetationOcTree(0.1);
      tree->clearKeyRays();
      octomap::AbstractOcTree::registerTreeType(tree);
    }
    /// Referenced from the constructor so the linker keeps the initializer.
    void ensureLinking() {}
  };
  static StaticMemberInitializer vegetationOcTreeMemberInit;
};

}  // namespace vegetation_nav
