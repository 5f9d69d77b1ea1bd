#pragma once
/// @file The scan front end's counters as /diagnostics key-values and throttled warnings, so
/// the SweepAssembler nodelet stays thin and the keys stay the same in every tool.
#include <diagnostic_updater/DiagnosticStatusWrapper.h>

#include <string>

#include "vegetation_nav/ros/tf_scan_front_end.hpp"

namespace vegetation_nav {

/// Adds every counter of the front end (queue, tf, assembler, normals) to `stat`.
void addScanDiagnostics(const TfScanFrontEnd& front, diagnostic_updater::DiagnosticStatusWrapper* stat);

/// Total of the problems that make the status WARN (bad scans, tf drops, scans missed).
uint64_t scanProblems(const TfScanFrontEnd& front);

/// One human-readable line per kind of problem that grew from `before` to `after` (for a
/// throttled ROS warning); empty when nothing new went wrong.
std::string scanProblemReport(const SweepAssemblerStats& before, const SweepAssemblerStats& after);

}  // namespace vegetation_nav
