// The remission classifier's parameter list (one description for the nodelet's private
// parameters, the tools' --set and the config/*.yaml defaults test).
#include "vegetation_nav/core/remission/remission_classifier.hpp"

namespace vegetation_nav {

void RemissionClassifierConfig::visit(ConfigVisitor& v) {
  v.field("max_range", &max_range, 0.01, 999.0, "[m] classify only closer points (paper: 5 m)");
  v.field("prior", &prior, 0.001, 0.999, "p for points without evidence (0.5 = neutral)");
  v.field("use_lut", &use_lut, "false: exact libsvm evaluation per point (slow)");
  v.field("lut_range_nodes", &lut_range_nodes, 2, 4096, "lookup-table nodes along range");
  v.field("lut_incidence_nodes", &lut_incidence_nodes, 2, 4096, "lookup-table nodes along incidence");
  v.field("lut_remission_nodes", &lut_remission_nodes, 2, 4096, "lookup-table nodes along remission");
  v.field("lut_interpolate_logit", &lut_interpolate_logit,
          "true: interpolate the logit instead of P (smaller error where P saturates)");
  v.field("lut_threads", &lut_threads, 1, 256, "threads building the table at load");
  v.field("use_coverage", &use_coverage,
          "false: trust the SVM where the training set had no data (ignore the coverage mask)");
}

}  // namespace vegetation_nav
