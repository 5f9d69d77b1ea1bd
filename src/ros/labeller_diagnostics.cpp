#include "vegetation_nav/ros/labeller_diagnostics.hpp"

namespace vegetation_nav {

void addLabellerDiagnostics(const LabellingPipeline& p,
                            diagnostic_updater::DiagnosticStatusWrapper* stat) {
  const VibrationStreamStats& w = p.windowStats();
  const VibrationLabellerStats& l = p.labellerStats();
  stat->add("imu_samples", w.imu_samples);
  stat->add("imu_nan", w.nan_samples);
  stat->add("imu_gaps", w.gaps);
  stat->add("imu_out_of_order", w.out_of_order);
  stat->add("windows_complete", w.windows_complete);
  stat->add("windows_broken", w.windows_broken);
  stat->add("windows_no_odom", w.windows_no_odom);
  stat->add("windows_no_pose", l.windows_no_pose);
  stat->add("windows_vegetation", l.windows_vegetation);
  stat->add("windows_street", l.windows_street);
  stat->add("windows_low_probability", l.windows_low_probability);
  stat->add("sweeps", l.sweeps);
  stat->add("indexed_points", p.labeller().indexedPoints());
  stat->add("candidates", l.candidates);
  stat->add("samples_vegetation", l.kept_vegetation);
  stat->add("samples_street", l.kept_street);
  stat->add("dropped_border", l.dropped_border);
  stat->add("dropped_low_probability", l.dropped_low_probability);
  stat->add("share_kept", l.shareKept());
}

}  // namespace vegetation_nav
