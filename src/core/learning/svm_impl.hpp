#pragma once
// Private to src/core/learning/svm*.cpp: the model's state shared by evaluation (svm.cpp),
// training (svm_train.cpp) and model files (svm_model_io.cpp).
#include <libsvm/svm.h>

#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "vegetation_nav/core/learning/svm.hpp"

namespace vegetation_nav {
namespace svm_detail {

constexpr std::size_t kMaxDims = 4096;

inline void setErr(std::string* err, const std::string& msg) {
  if (err) *err = msg;
}

/// libsvm's gamma of the RBF length scale l = 2^log2_l: 1 / (2 l^2).
inline double gammaFromLog2L(double log2_l) { return 1.0 / (2.0 * std::exp2(2.0 * log2_l)); }

/// Oriented decision value of a libsvm model: > 0 = positive class (+1).
inline double orientedDecision(const svm_model* m, const svm_node* x) {
  double dec = 0.0;
  svm_predict_values(m, x, &dec);
  return m->label[0] == 1 ? dec : -dec;
}

}  // namespace svm_detail

struct SvmClassifier::Impl {
  std::size_t dims = 0;
  FeatureScaling scaling;
  double log2_l = 0, log2_c = 0, gamma = 0, cv_accuracy = 0, cv_log_loss = 0, platt_a = -1,
         platt_b = 0;
  std::size_t training_samples = 0, search_samples = 0, disagreements = 0;
  std::vector<SvmGridPoint> grid;
  // Owned model: SVs in libsvm order (first nsv[0] belong to label[0]).
  std::size_t l = 0;
  std::vector<double> sv_dense;  // l * dims, scaled units
  std::vector<double> coef;      // l, oriented: f = sum coef_i k(x, sv_i) - rho_oriented
  std::vector<double> coef_raw;  // l, libsvm's own sv_coef
  std::vector<svm_node> nodes;   // l * (dims + 1)
  std::vector<svm_node*> sv_ptrs;
  double rho = 0.0;  // libsvm's own rho
  int label[2] = {1, -1};
  int nsv[2] = {0, 0};
  double* coef_ptr[1] = {nullptr};
  svm_model model;

  /// Builds nodes/ptrs/svm_model from sv_dense, coef_raw, rho, label, nsv, gamma.
  void finalize();
  /// Copies a freshly trained libsvm model (which points into the training problem).
  void adopt(const svm_model* m);
  /// Oriented raw decision value on scaled features.
  double rawScaled(const double* xs) const;
};

}  // namespace vegetation_nav
