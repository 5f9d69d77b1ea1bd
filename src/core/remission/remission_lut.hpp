#pragma once
// Private to src/core/remission/: building the RemissionClassifier's lookup table, the plain
// node grid and the sub-tables of the cells where the plain grid is not good enough.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "vegetation_nav/core/learning/svm.hpp"
#include "vegetation_nav/core/remission/remission_classifier.hpp"

namespace vegetation_nav {
namespace remission_lut {

inline double sigmoid(double z) {
  return z >= 0 ? 1.0 / (1.0 + std::exp(-z)) : std::exp(z) / (1.0 + std::exp(z));
}

/// A table value as stored: no subnormals (slow arithmetic, and bit 0 flags refined cells),
/// bit 0 cleared. Changes a value by at most one unit in the last place (or by 1e-30).
float tableValue(double v);

/// The RBF expansion of a 3-feature model, evaluated on regular grids. The kernel factorizes
/// over features, exp(-g|x-s|^2) = prod_j exp(-g (x_j - s_j)^2), so on a grid the per-axis
/// factors are tabulated once and each node costs one dot product over the support vectors
/// instead of |SV| exponentials.
class RbfGrid {
 public:
  explicit RbfGrid(const SvmClassifier& svm);
  std::size_t supportVectors() const { return nsv_; }
  /// out[i] = exp(-gamma (xs - sv_i,j)^2) for the raw coordinate x on axis j.
  void axisFactors(int j, double x, double* out) const;
  /// w[i] = coef_i e0[i] e1[i]: the first two axes' part of each support vector's term.
  void weights(const double* e0, const double* e1, double* w) const;
  /// Calibrated logit -(A f + B) from weights() and the third axis' factors.
  double logit(const double* w, const double* e2) const;
  /// Logits at the nodes lo[j] + k step[j] (k < n[j], raw feature units) into
  /// out[(k0 n1 + k1) n2 + k2], with `threads` workers over k0.
  void eval(const double lo[3], const double step[3], const int n[3], double* out,
            int threads) const;

 private:
  std::size_t nsv_ = 0;
  std::vector<double> sv_, coef_;  // sv: nsv x 3 in scaled units
  double rho_ = 0.0, gamma_ = 0.0, a_ = -1.0, b_ = 0.0;
  FeatureScaling scaling_;  ///< the model's (min-max, and asinh where it has one)
};

/// How a refined cell is stored, packed in 32 bits so that the lookup reads one word: bits
/// 0-8 log2 of the subdivision per axis (3 bits each: r0, r1, r2), bit 9 = evaluated exactly,
/// bit 10 = the sub-table holds the logit -(A f + B) instead of P, bits 11-31 = offset of the
/// sub-table / 4 (sub-tables start at multiples of 4 floats: up to 32 MB of them).
struct CellCode {
  static constexpr uint32_t kExact = 1u << 9;
  static constexpr uint32_t kLogit = 1u << 10;
  static constexpr std::size_t kMaxFloats = std::size_t(1) << 23;
  static uint32_t encode(std::size_t offset, const int log2_r[3], bool exact, bool logit) {
    return static_cast<uint32_t>(log2_r[0] | (log2_r[1] << 3) | (log2_r[2] << 6)) |
           (exact ? kExact : 0u) | (logit ? kLogit : 0u) |
           static_cast<uint32_t>((offset / 4) << 11);
  }
  static int r(uint32_t code, int axis) { return 1 << ((code >> (3 * axis)) & 7u); }
  static std::size_t offset(uint32_t code) { return std::size_t(code >> 11) * 4; }
};

/// The refined cells of a table (see RemissionClassifierConfig::lut_refine).
struct Refinement {
  std::vector<uint32_t> code;  ///< per node: its cell's CellCode (where flagged)
  std::vector<float> values;   ///< the sub-tables, one after the other
  std::size_t refined = 0, exact = 0;
};

/// The most nodes tableNodes() grows a table to (64 MB of floats).
constexpr std::size_t kMaxTableNodes = std::size_t(16) << 20;

/// Nodes per axis for `svm` over `box`: at least n[] (the configured counts), and at least
/// config.lut_nodes_per_length_scale per RBF length scale l (in the model's scaled units).
/// False if that takes more than kMaxTableNodes nodes: no table resolves the model.
bool tableNodes(const SvmClassifier& svm, const RemissionFeatureBox& box,
                const RemissionClassifierConfig& config, int n[3]);

/// The table of P (or of the logit, config.lut_interpolate_logit) at the nodes
/// lo[j] + k step[j], k < n[j], remission fastest; NaN at nodes with no training data around
/// them (coverage); refined as config.lut_refine says.
void buildTable(const SvmClassifier& svm, const RemissionClassifierConfig& config,
                const RemissionCoverage& coverage, const int n[3], const double lo[3],
                const double step[3], std::vector<float>* table, Refinement* refined);

/// Finds the cells of `table` (nodes at lo[j] + k step[j], n[j] per axis, remission fastest,
/// values P or the logit as config.lut_interpolate_logit says, bit 0 clear, NaN = uncovered;
/// z: the logit at every node) that trilinear interpolation does not serve within the
/// configured error, builds their sub-tables and flags them in bit 0 of their first corner.
void refineTable(const RbfGrid& rbf, const RemissionClassifierConfig& config, const int n[3],
                 const double lo[3], const double step[3], const std::vector<float>& z,
                 std::vector<float>* table, Refinement* out);

}  // namespace remission_lut
}  // namespace vegetation_nav
