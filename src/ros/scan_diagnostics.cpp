#include "vegetation_nav/ros/scan_diagnostics.hpp"

namespace vegetation_nav {

void addScanDiagnostics(const TfScanFrontEnd& f, diagnostic_updater::DiagnosticStatusWrapper* stat) {
  const SweepAssemblerStats& s = f.assemblerStats();
  const TfWaitQueueStats& q = f.queueStats();
  const ScanFrontEndStats& fe = f.stats();
  stat->add("scans_in", q.pushed);
  stat->add("scans_missed", f.scansMissed());
  stat->add("scans_received", fe.scans);
  stat->add("scans_accepted", s.scans_accepted);
  stat->add("scans_waiting_for_tf", f.waiting());
  stat->add("scans_size_mismatch", s.scans_size_mismatch);
  stat->add("scans_no_intensities", s.scans_no_intensities);
  stat->add("scans_empty", s.scans_empty);
  stat->add("scans_bad_increment", s.scans_bad_increment);
  stat->add("scans_bad_pose", s.scans_bad_pose);
  stat->add("scans_duplicate_stamp", s.scans_duplicate_stamp);
  stat->add("scans_no_tilt", fe.scans_no_tilt);
  stat->add("time_backwards", s.time_backwards + q.time_jumps + fe.time_jumps);
  stat->add("tf_missing", q.dropped_timeout + q.dropped_overflow + q.dropped_no_frame +
                              q.dropped_time_jump + f.lookupFailures());
  stat->add("tf_too_old", q.dropped_too_old);
  stat->add("tf_partial_line", q.released_partial);
  stat->add("beams_invalid", s.beams_invalid);
  stat->add("beams_out_of_range", s.beams_out_of_range);
  stat->add("points_valid", s.points_valid);
  stat->add("sweeps_emitted", s.sweeps_emitted);
  stat->add("sweeps_discarded_short", s.sweeps_discarded_short);
  stat->add("sweeps_forced", s.sweeps_forced);
  stat->add("sweeps_cut_by_gap", s.sweeps_cut_by_gap);
  stat->add("beam_count_changes", s.beam_count_changes);
  stat->add("normals_estimated", s.normals.estimated);
  stat->add("normals_few_neighbors", s.normals.few_neighbors);
  stat->add("normals_degenerate", s.normals.degenerate + s.normals.in_scan_plane);
  stat->add("normals_rough", s.normals.rough);
  stat->add("normals_scan_stride", s.normals.scan_stride_used);
  stat->add("joint_samples", fe.joint_samples);
  stat->add("joint_rejected", fe.joint_rejected);
}

uint64_t scanProblems(const TfScanFrontEnd& f) {
  const SweepAssemblerStats& s = f.assemblerStats();
  return s.scans_size_mismatch + s.scans_no_intensities + s.scans_empty + s.scans_bad_increment + s.scans_bad_pose +
         s.scans_duplicate_stamp + f.queueStats().dropped() + f.lookupFailures() +
         f.stats().scans_no_tilt + f.scansMissed();
}

std::string scanProblemReport(const SweepAssemblerStats& a, const SweepAssemblerStats& b) {
  std::string r;
  auto add = [&r](uint64_t was, uint64_t now, const char* what) {
    if (now > was) r += (r.empty() ? "" : "; ") + std::string(what) + " (" + std::to_string(now) + " so far)";
  };
  add(a.scans_size_mismatch, b.scans_size_mismatch, "scan with intensities.size() != ranges.size() dropped");
  add(a.scans_no_intensities, b.scans_no_intensities,
      "scan without intensities dropped: the driver reports no remission (see docs/robot.md; "
      "require_intensities: false accepts such scans, but nothing can be classified)");
  add(a.scans_empty, b.scans_empty, "empty scan dropped");
  add(a.scans_bad_increment, b.scans_bad_increment, "scan with bad angle_increment dropped");
  add(a.scans_bad_pose, b.scans_bad_pose, "scan with non-finite pose, tilt or stamp dropped");
  add(a.scans_duplicate_stamp, b.scans_duplicate_stamp, "duplicate scan stamp dropped");
  add(a.time_backwards, b.time_backwards, "scan stamps went backwards: sweep in progress discarded");
  return r;
}

}  // namespace vegetation_nav
