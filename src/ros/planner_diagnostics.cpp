#include "vegetation_nav/ros/planner_diagnostics.hpp"

namespace vegetation_nav {

void addPlannerDiagnostics(const planning::ReplannerStats& r, const planning::GlobalPlannerStats& p,
                           diagnostic_updater::DiagnosticStatusWrapper* stat) {
  stat->add("goals", r.goals);
  stat->add("goals_reached", r.goals_reached);
  stat->add("maps", r.maps);
  stat->add("plans", r.plans);
  stat->add("plan_failures", r.failures);
  stat->add("replans_new_goal", r.replans_goal);
  stat->add("replans_first_map", r.replans_first_map);
  stat->add("replans_path_blocked", r.replans_blocked);
  stat->add("replans_path_worse", r.replans_worse);
  stat->add("replans_periodic", r.replans_periodic);
  stat->add("periodic_paths_replaced", r.paths_replaced);
  stat->add("periodic_paths_kept", r.paths_kept);
  stat->add("solved_ompl", p.solved_ompl);
  stat->add("solved_grid_fallback", p.solved_grid);
  stat->add("unreachable_goal", p.unreachable);
  stat->add("goal_off_map", p.goal_off_map);
  stat->add("goal_invalid", p.goal_invalid);
  stat->add("start_invalid", p.start_invalid);
  stat->add("timed_out", p.timed_out + p.approximate);
  stat->add("last_plan_s", p.last_plan_s);
  stat->add("last_path_cost", p.last_cost);
}

void addFollowerDiagnostics(const planning::PathFollowerStats& f,
                            diagnostic_updater::DiagnosticStatusWrapper* stat) {
  stat->add("paths", f.paths);
  stat->add("paths_unchanged", f.paths_unchanged);
  stat->add("paths_rejected", f.bad_paths);
  stat->add("commands", f.commands);
  stat->add("goals_reached", f.goals_reached);
  stat->add("blocked_ahead", f.blocked);
  stat->add("bad_input", f.bad_input);
}

uint8_t statusLevel(const std::string& s) {
  const bool ok = s == "idle" || s == "solved" || s == "goal_reached" || s == "following" ||
                  s == "no_path";
  return ok ? diagnostic_msgs::DiagnosticStatus::OK : diagnostic_msgs::DiagnosticStatus::WARN;
}

bool PlannerStatusBoard::set(const std::string& status, const std::string& message, bool always) {
  std::lock_guard<std::mutex> lock(mutex_);
  message_ = message;
  const bool changed = status != status_;
  status_ = status;
  return changed || always;
}

std::string PlannerStatusBoard::status() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return status_;
}

void PlannerStatusBoard::setFrame(const std::string& frame) {
  std::lock_guard<std::mutex> lock(mutex_);
  frame_ = frame;
}

void PlannerStatusBoard::snapshot(const planning::Replanner& r) {
  std::lock_guard<std::mutex> lock(mutex_);
  stats_ = r.stats();
  planner_ = r.plannerStats();
}

void PlannerStatusBoard::diagnose(diagnostic_updater::DiagnosticStatusWrapper* stat) const {
  std::lock_guard<std::mutex> lock(mutex_);
  stat->summaryf(statusLevel(status_), "%s: %s", status_.c_str(), message_.c_str());
  stat->add("status", status_);
  stat->add("frame", frame_);
  addPlannerDiagnostics(stats_, planner_, stat);
  stat->add("grids_rejected", grids_rejected.load());
  stat->add("grids_skipped", grids_skipped.load());
  stat->add("goals_rejected", goals_rejected.load());
  stat->add("tf_failures", tf_failures.load());
}

}  // namespace vegetation_nav
