#pragma once
/// @file The self-supervised labeller's counters as /diagnostics key-values.
#include <diagnostic_updater/DiagnosticStatusWrapper.h>

#include "vegetation_nav/core/vibration/labeller.hpp"

namespace vegetation_nav {

/// Adds the IMU window and labelling counters of `p` to `stat`.
void addLabellerDiagnostics(const LabellingPipeline& p,
                            diagnostic_updater::DiagnosticStatusWrapper* stat);

}  // namespace vegetation_nav
