#include "vegetation_nav/ros/map_diagnostics.hpp"

namespace vegetation_nav {

void addMapDiagnostics(const VegetationMapStats& s, std::size_t nodes, const TfWaitQueueStats& q,
                       uint64_t clouds_rejected, const MapSaver::Status& sv,
                       const std::string& map_file, double wall_now,
                       diagnostic_updater::DiagnosticStatusWrapper* stat) {
  using diagnostic_msgs::DiagnosticStatus;
  if (!sv.last_error.empty())
    stat->summaryf(DiagnosticStatus::ERROR, "last save failed (previous file kept): %s",
                   sv.last_error.c_str());
  else if (q.dropped() > 0 || clouds_rejected > 0 || s.sweeps_rejected > 0 ||
           s.points_bad_probability > 0)
    stat->summary(DiagnosticStatus::WARN, "input dropped or skipped (see the counters)");
  else
    stat->summary(DiagnosticStatus::OK, "ok");
  stat->add("map_file", map_file);
  stat->add("nodes", nodes);
  stat->add("sweeps_inserted", s.sweeps);
  stat->add("sweeps_rejected", s.sweeps_rejected + clouds_rejected);
  stat->add("sweeps_dropped_no_tf", q.dropped());
  stat->add("sweeps_without_origins", s.sweeps_without_origins);
  stat->add("time_jumps", q.time_jumps);
  stat->add("points", s.points);
  stat->add("points_inserted", s.points_inserted);
  stat->add("points_no_evidence", s.points_no_evidence);
  stat->add("points_at_transition", s.points_at_transition);
  stat->add("points_invalid", s.points_invalid);
  stat->add("points_bad_probability", s.points_bad_probability);
  stat->add("points_beyond_range", s.points_beyond_range);
  stat->add("points_outside_map", s.points_outside_map);
  stat->add("voxel_hit_updates", s.voxel_hit_updates);
  stat->add("voxel_free_updates", s.voxel_free_updates);
  stat->add("layer_updates", s.layer_updates);
  stat->add("loads", s.loads);
  stat->add("load_failures", s.load_failures);
  stat->add("saves", sv.saves);
  stat->add("save_failures", sv.failures);
  stat->add("autosaves_skipped_unchanged", sv.skipped_unchanged);
  stat->add("last_save_s_ago", sv.last_save_wall > 0 ? wall_now - sv.last_save_wall : -1.0);
  stat->add("last_save_duration_s", sv.last_save_duration_s);
}

}  // namespace vegetation_nav
