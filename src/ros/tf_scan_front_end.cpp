#include "vegetation_nav/ros/tf_scan_front_end.hpp"

#include <cmath>

#include "vegetation_nav/ros/conversions.hpp"

namespace vegetation_nav {
namespace {

TfWaitQueueConfig queueConfig(const ScanFrontEndConfig& c) {
  TfWaitQueueConfig q;
  q.target_frame = c.assembler.fixed_frame;
  q.max_size = static_cast<std::size_t>(std::max(1, c.tf_queue_size));
  q.wait_s = c.tf_wait_s;
  return q;
}

/// Time of the line's last beam (the LMS291 takes ~13 ms per line).
ros::Time lineEnd(const sensor_msgs::LaserScan& m) {
  const std::size_t n = m.ranges.size();
  const double dt = n > 1 ? m.time_increment * static_cast<double>(n - 1) : 0.0;
  if (!(dt > 0.0) || !std::isfinite(dt) || dt >= 1.0) return ros::Time();
  return m.header.stamp + ros::Duration(dt);
}

}  // namespace

TfScanFrontEnd::TfScanFrontEnd(const ScanFrontEndConfig& config, const tf2::BufferCore* tf)
    : tf_(tf), front_(config), queue_(tf, queueConfig(config)) {}

bool TfScanFrontEnd::addScan(const sensor_msgs::LaserScanConstPtr& msg, const SweepOut& out) {
  using Push = TfWaitQueue<sensor_msgs::LaserScanConstPtr>::Push;
  missed_.add(msg->header.seq);
  const Push p = queue_.push(msg, msg->header.frame_id, msg->header.stamp, lineEnd(*msg));
  if (p == Push::TimeJump) {
    // Nothing is released before the caller cleared its tf buffer: old tf would still
    // "cover" the new stamps.
    front_.reset();
    return true;
  }
  drain(out);
  return false;
}

void TfScanFrontEnd::addJointState(const sensor_msgs::JointState& msg) {
  const std::string& joint = front_.config().tilt_joint;
  for (std::size_t k = 0; k < msg.name.size() && k < msg.position.size(); ++k)
    if (msg.name[k] == joint) front_.addJointTilt(msg.header.stamp.toSec(), msg.position[k]);
}

void TfScanFrontEnd::drain(const SweepOut& out) {
  queue_.drain([&](const sensor_msgs::LaserScanConstPtr& m, const std::string& frame,
                   const ros::Time&, bool end_covered) {
    if (pose(*m, frame, end_covered, &line_) && front_.addScan(line_, &sweep_) && out) out(sweep_);
  });
}

void TfScanFrontEnd::finish(const SweepOut& out) {
  queue_.drain(
      [&](const sensor_msgs::LaserScanConstPtr& m, const std::string& frame, const ros::Time&,
          bool end_covered) {
        if (pose(*m, frame, end_covered, &line_) && front_.addScan(line_, &sweep_) && out)
          out(sweep_);
      },
      /*final=*/true);
  if (front_.flush(&sweep_) && out) out(sweep_);
}

void TfScanFrontEnd::reset() {
  queue_.reset();
  missed_.restart();
  front_.reset();
}

const std::string& TfScanFrontEnd::lastError() const {
  return lookup_error_.empty() ? queue_.lastError() : lookup_error_;
}

bool TfScanFrontEnd::pose(const sensor_msgs::LaserScan& msg, const std::string& frame,
                          bool end_covered, PosedScan* out) {
  const ScanFrontEndConfig& c = front_.config();
  const ros::Time end = lineEnd(msg);
  try {
    out->fixed_T_laser_begin =
        fromMsg(tf_->lookupTransform(c.assembler.fixed_frame, frame, msg.header.stamp).transform);
    out->have_end = end_covered && !end.isZero();
    if (out->have_end)
      out->fixed_T_laser_end =
          fromMsg(tf_->lookupTransform(c.assembler.fixed_frame, frame, end).transform);
    out->have_base = c.needsTilt() && c.tilt_source == "tf";
    if (out->have_base)
      out->base_T_laser =
          fromMsg(tf_->lookupTransform(c.base_frame, frame, msg.header.stamp).transform);
  } catch (const std::exception& e) {
    ++lookup_failures_;
    lookup_error_ = e.what();
    return false;
  }
  out->scan = fromMsg(msg);
  return true;
}


}  // namespace vegetation_nav
