#pragma once
/// @file The vegetation map's counters (VegetationMapStats, the tf wait queue, the saver) as
/// /diagnostics key-values, with the status level they imply.
#include <diagnostic_updater/DiagnosticStatusWrapper.h>

#include "vegetation_nav/core/map/map_saver.hpp"
#include "vegetation_nav/ros/tf_wait_queue.hpp"

namespace vegetation_nav {

/// Sets the summary (ERROR: a failed save; WARN: input dropped or skipped; else OK) and adds
/// every counter. `clouds_rejected`: messages that were no classified sweep or had no tf.
void addMapDiagnostics(const VegetationMapStats& map, std::size_t nodes,
                       const TfWaitQueueStats& queue, uint64_t clouds_rejected,
                       const MapSaver::Status& saver, const std::string& map_file, double wall_now,
                       diagnostic_updater::DiagnosticStatusWrapper* stat);

}  // namespace vegetation_nav
