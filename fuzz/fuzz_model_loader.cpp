// libFuzzer target for the SVM model loader (meta + libsvm text). Input = meta text, a NUL
// byte, then the model text (no NUL: the whole input is tried as both). A model that loads
// is also evaluated, and a 3-feature one gets a small lookup table, so the parsed model is
// exercised by libsvm and the table builder too.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <map>
#include <string>

#include "vegetation_nav/core/remission/remission_classifier.hpp"
#include "vegetation_nav/core/learning/svm.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const char* p = reinterpret_cast<const char*>(data);
  const void* nul = std::memchr(p, 0, size);
  std::string meta, model;
  if (nul) {
    const size_t k = static_cast<size_t>(static_cast<const char*>(nul) - p);
    meta.assign(p, k);
    model.assign(p + k + 1, size - k - 1);
  } else {
    meta.assign(p, size);
    model = meta;
  }
  std::string err;
  std::map<std::string, std::string> md;
  auto svm = vegetation_nav::SvmClassifier::loadFromStrings(model, meta, &err, &md);
  if (!svm) {
    if (err.empty()) __builtin_trap();  // a refusal must say why
    return 0;
  }
  if (svm->supportVectors() > 2000) return 0;  // keep iterations fast
  double x[8] = {0.5, 0.2, 1000.0, 1.0, -1.0, 3.0, 0.0, 2.0};
  if (svm->dims() <= 8) {
    const double pr = svm->probability(x);
    if (!(pr >= 0.0 && pr <= 1.0) && !std::isnan(pr)) __builtin_trap();
    if (std::isfinite(svm->decision(x)) && (svm->predict(x) == 1) != (pr >= 0.5)) __builtin_trap();
  }
  if (svm->dims() == 3) {
    vegetation_nav::RemissionClassifierConfig c;
    c.lut_range_nodes = c.lut_incidence_nodes = c.lut_remission_nodes = 4;
    c.lut_nodes_per_length_scale = 0.0;  // keep the table small, whatever the model's l
    c.lut_refine_max_mb = 1.0;            // refined cells (and exact ones past this budget)
    c.lut_threads = 1;
    vegetation_nav::RemissionClassifier rc(c);
    // The training-coverage mask rides in the meta: parse it as RemissionClassifier::load does.
    vegetation_nav::RemissionCoverage coverage;
    if (!vegetation_nav::RemissionCoverage::fromMetadata(md, &coverage, &err)) {
      if (err.empty()) __builtin_trap();
      return 0;
    }
    std::shared_ptr<const vegetation_nav::SvmClassifier> shared(std::move(svm));
    if (rc.setModel(shared, &err, &coverage)) (void)rc.probability(x[0], x[1], x[2]);
  }
  return 0;
}
