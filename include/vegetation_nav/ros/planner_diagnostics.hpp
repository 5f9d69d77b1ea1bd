#pragma once
/// @file The planning stage's counters as /diagnostics key-values (GlobalPlanner and
/// PathFollower nodelets), so the nodelets stay thin and the keys stay the same everywhere.
#include <diagnostic_updater/DiagnosticStatusWrapper.h>

#include <atomic>
#include <mutex>
#include <string>

#include "vegetation_nav/core/planning/path_follower.hpp"
#include "vegetation_nav/core/planning/replanner.hpp"

namespace vegetation_nav {

void addPlannerDiagnostics(const planning::ReplannerStats& r, const planning::GlobalPlannerStats& p,
                           diagnostic_updater::DiagnosticStatusWrapper* stat);
void addFollowerDiagnostics(const planning::PathFollowerStats& f,
                            diagnostic_updater::DiagnosticStatusWrapper* stat);

/// OK for statuses that need nothing ("idle", "solved", "goal_reached", "following", ...),
/// WARN for everything else (an unreachable goal, no map, no tf, a blocked or stale path).
uint8_t statusLevel(const std::string& status);

/// The GlobalPlanner nodelet's status and counters, written by its worker thread and read by
/// the diagnostics timer. Thread-safe.
class PlannerStatusBoard {
 public:
  /// Records the status; true when it is to be published (it changed, or `always`).
  bool set(const std::string& status, const std::string& message, bool always);
  std::string status() const;
  void setFrame(const std::string& frame);
  /// Copies the replanner's counters (call from the thread that owns it).
  void snapshot(const planning::Replanner& r);
  /// Summary (level from statusLevel()) and every counter.
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper* stat) const;

  std::atomic<uint64_t> grids_rejected{0}, grids_skipped{0}, goals_rejected{0}, tf_failures{0};

 private:
  mutable std::mutex mutex_;
  std::string status_, message_, frame_;
  planning::ReplannerStats stats_;
  planning::GlobalPlannerStats planner_;
};

}  // namespace vegetation_nav
