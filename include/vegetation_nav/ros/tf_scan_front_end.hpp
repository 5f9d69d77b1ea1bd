#pragma once
/// @file The scan front end on tf (core/sweep/scan_front_end.hpp fed through the tf wait
/// queue): sensor_msgs/LaserScan waits, in order and without blocking, until tf covers the
/// first and the last beam of the line in the fixed frame, then goes to the ScanFrontEnd with
/// both poses (and base_link <- laser for the tilt). The SweepAssembler nodelet (tf2_ros::Buffer
/// + TransformListener), process_bag and label_bag (a tf2::BufferCore filled from the bag)
/// construct this one class.
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2/buffer_core.h>

#include <functional>
#include <string>

#include "vegetation_nav/core/sweep/scan_front_end.hpp"
#include "vegetation_nav/ros/seq_gap_counter.hpp"
#include "vegetation_nav/ros/tf_wait_queue.hpp"

namespace vegetation_nav {

class TfScanFrontEnd {
 public:
  using SweepOut = std::function<void(const Sweep&)>;

  /// `tf` must outlive this. @throws std::invalid_argument if !config.validate().
  TfScanFrontEnd(const ScanFrontEndConfig& config, const tf2::BufferCore* tf);

  /// Queues a scan and releases whatever tf now covers (sweeps go to `out`). Returns true when
  /// the stamp went backwards: the queue and the sweep in progress were dropped and nothing is
  /// released; the caller must clear its tf buffer (it owns it), then drain().
  bool addScan(const sensor_msgs::LaserScanConstPtr& msg, const SweepOut& out);
  /// joint_states: the tilt for tilt_source "joint" (other joints are ignored).
  void addJointState(const sensor_msgs::JointState& msg);
  /// Releases what tf covers now (call when tf may have arrived, e.g. on a timer).
  void drain(const SweepOut& out);
  /// End of input (a bag): decides every waiting scan and flushes the sweep in progress.
  void finish(const SweepOut& out);
  /// Drops everything waiting or assembled (e.g. lazy unsubscribe, tf reset).
  void reset();

  const ScanFrontEndConfig& config() const { return front_.config(); }
  const ScanFrontEndStats& stats() const { return front_.stats(); }
  const SweepAssemblerStats& assemblerStats() const { return front_.assembler().stats(); }
  const TfWaitQueueStats& queueStats() const { return queue_.stats(); }
  /// Lookups that failed although canTransform said yes (counted, the scan dropped).
  uint64_t lookupFailures() const { return lookup_failures_; }
  /// Scans that never reached addScan (gaps in header.seq: a full subscriber queue, the
  /// network, the driver; a bag's recorded losses).
  uint64_t scansMissed() const { return missed_.missed(); }
  /// The last tf problem (for a throttled warning).
  const std::string& lastError() const;
  /// Number of scans waiting for tf.
  std::size_t waiting() const { return queue_.size(); }

  /// The lookups of one released scan (also used by bench_sweep to pose lines ahead of
  /// timing the core). False (counted in lookupFailures) if tf cannot answer after all.
  bool pose(const sensor_msgs::LaserScan& msg, const std::string& frame, bool end_covered,
            PosedScan* out);

 private:

  const tf2::BufferCore* tf_;
  ScanFrontEnd front_;
  TfWaitQueue<sensor_msgs::LaserScanConstPtr> queue_;
  Sweep sweep_;
  PosedScan line_;
  uint64_t lookup_failures_ = 0;
  std::string lookup_error_;
  SeqGapCounter missed_;
};

}  // namespace vegetation_nav
