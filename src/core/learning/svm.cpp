// SvmClassifier: the model in memory and its evaluation (training: svm_train.cpp; model
// files: svm_model_io.cpp; shared state: svm_impl.hpp).
#include "vegetation_nav/core/learning/svm.hpp"

#include <cstring>
#include <limits>

#include "svm_impl.hpp"

namespace vegetation_nav {

using svm_detail::orientedDecision;

void SvmClassifier::Impl::finalize() {
  nodes.resize(l * (dims + 1));
  sv_ptrs.resize(l);
  coef.resize(l);
  const double sgn = label[0] == 1 ? 1.0 : -1.0;
  for (std::size_t i = 0; i < l; ++i) {
    svm_node* row = &nodes[i * (dims + 1)];
    for (std::size_t j = 0; j < dims; ++j) {
      row[j].index = static_cast<int>(j + 1);
      row[j].value = sv_dense[i * dims + j];
    }
    row[dims].index = -1;
    row[dims].value = 0.0;
    sv_ptrs[i] = row;
    coef[i] = sgn * coef_raw[i];
  }
  coef_ptr[0] = coef_raw.data();
  std::memset(&model, 0, sizeof(model));
  model.param.svm_type = C_SVC;
  model.param.kernel_type = RBF;
  model.param.gamma = gamma;
  model.nr_class = 2;
  model.l = static_cast<int>(l);
  model.SV = sv_ptrs.data();
  model.sv_coef = coef_ptr;
  model.rho = &rho;
  model.probA = nullptr;
  model.probB = nullptr;
  model.sv_indices = nullptr;
  model.label = label;
  model.nSV = nsv;
  model.free_sv = 0;
}

void SvmClassifier::Impl::adopt(const svm_model* m) {
  l = static_cast<std::size_t>(m->l);
  sv_dense.assign(l * dims, 0.0);
  coef_raw.resize(l);
  for (std::size_t i = 0; i < l; ++i) {
    for (const svm_node* p = m->SV[i]; p->index != -1; ++p)
      if (p->index >= 1 && static_cast<std::size_t>(p->index) <= dims)
        sv_dense[i * dims + static_cast<std::size_t>(p->index - 1)] = p->value;
    coef_raw[i] = m->sv_coef[0][i];
  }
  rho = m->rho[0];
  label[0] = m->label[0];
  label[1] = m->label[1];
  nsv[0] = m->nSV[0];
  nsv[1] = m->nSV[1];
  finalize();
}

double SvmClassifier::Impl::rawScaled(const double* xs) const {
  const double sgn = label[0] == 1 ? 1.0 : -1.0;
  double sum = 0.0;
  const double* sv = sv_dense.data();
  for (std::size_t i = 0; i < l; ++i, sv += dims) {
    double d2 = 0.0;
    for (std::size_t j = 0; j < dims; ++j) {
      const double d = xs[j] - sv[j];
      d2 += d * d;
    }
    sum += coef[i] * std::exp(-gamma * d2);
  }
  return sum - sgn * rho;
}

SvmClassifier::SvmClassifier() : impl_(new Impl) {}
SvmClassifier::~SvmClassifier() = default;

std::size_t SvmClassifier::dims() const { return impl_->dims; }
double SvmClassifier::gamma() const { return impl_->gamma; }
void SvmClassifier::exportRbf(std::vector<double>* sv, std::vector<double>* coef,
                              double* rho) const {
  *sv = impl_->sv_dense;
  *coef = impl_->coef;
  *rho = (impl_->label[0] == 1 ? 1.0 : -1.0) * impl_->rho;
}
double SvmClassifier::cvAccuracy() const { return impl_->cv_accuracy; }
double SvmClassifier::cvLogLoss() const { return impl_->cv_log_loss; }
double SvmClassifier::log2L() const { return impl_->log2_l; }
double SvmClassifier::log2C() const { return impl_->log2_c; }
double SvmClassifier::plattA() const { return impl_->platt_a; }
double SvmClassifier::plattB() const { return impl_->platt_b; }
std::size_t SvmClassifier::trainingSamples() const { return impl_->training_samples; }
std::size_t SvmClassifier::supportVectors() const { return impl_->l; }
const FeatureScaling& SvmClassifier::scaling() const { return impl_->scaling; }
const std::vector<SvmGridPoint>& SvmClassifier::grid() const { return impl_->grid; }
std::size_t SvmClassifier::plattSignDisagreements() const { return impl_->disagreements; }

double SvmClassifier::rawDecision(const double* x) const {
  const std::size_t d = impl_->dims;
  double xs_small[16];
  std::vector<double> xs_big;
  double* xs = xs_small;
  if (d > 16) {
    xs_big.resize(d);
    xs = xs_big.data();
  }
  for (std::size_t j = 0; j < d; ++j)
    if (!std::isfinite(x[j])) return std::numeric_limits<double>::quiet_NaN();
  impl_->scaling.apply(x, xs);
  svm_node nodes_small[17];
  std::vector<svm_node> nodes_big;
  svm_node* nodes = nodes_small;
  if (d > 16) {
    nodes_big.resize(d + 1);
    nodes = nodes_big.data();
  }
  for (std::size_t j = 0; j < d; ++j) {
    nodes[j].index = static_cast<int>(j + 1);
    nodes[j].value = xs[j];
  }
  nodes[d].index = -1;
  nodes[d].value = 0.0;
  return orientedDecision(&impl_->model, nodes);
}

double SvmClassifier::rawDecisionScaled(const double* xs) const { return impl_->rawScaled(xs); }

double SvmClassifier::probabilityFromRaw(double f) const {
  return plattProbability(impl_->platt_a, impl_->platt_b, f);
}

double SvmClassifier::decision(const double* x) const {
  return -(impl_->platt_a * rawDecision(x) + impl_->platt_b);
}
double SvmClassifier::probability(const double* x) const {
  return probabilityFromRaw(rawDecision(x));
}
int SvmClassifier::predict(const double* x) const { return decision(x) >= 0.0 ? 1 : 0; }

}  // namespace vegetation_nav
