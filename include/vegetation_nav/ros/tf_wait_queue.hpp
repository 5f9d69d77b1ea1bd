#pragma once
/// @file The project's ordered, non-blocking tf wait queue: messages wait, in arrival order,
/// until tf can transform their frame into a target frame at their stamp (and, if given, at a
/// second stamp such as the end of a scan line); a message tf never covers is dropped after
/// `wait_s` of newer *message* time and counted. Never blocks, never reorders, loses nothing
/// silently. Works on any tf2::BufferCore: a tf2_ros::Buffer fed by a TransformListener in a
/// nodelet, or a BufferCore filled from a bag in an offline tool — one code path for both.
///
/// Why not tf2_ros::MessageFilter: under a multi-threaded nodelet manager it lost about 2 % of
/// the scans silently (a transformable-request race leaves messages stuck, ros/geometry2#538)
/// and releases the others in no guaranteed order, while a sweep needs every line in order.
///
/// Not thread-safe: the owner serializes push()/drain() (one mutex around both).
#include <ros/time.h>
#include <tf2/buffer_core.h>

#include <cstdint>
#include <deque>
#include <string>

namespace vegetation_nav {

struct TfWaitQueueConfig {
  std::string target_frame = "odom";
  std::size_t max_size = 100;  ///< messages held; beyond, the oldest is dropped (counted)
  double wait_s = 0.5;         ///< [s] of newer message time a message may wait for tf
  bool validate(std::string* why) const;
};

struct TfWaitQueueStats {
  uint64_t pushed = 0;
  uint64_t released = 0;          ///< handed on with tf at every requested stamp
  uint64_t released_partial = 0;  ///< handed on with tf at the stamp only (end not covered)
  uint64_t dropped_timeout = 0;   ///< tf never covered the stamp within wait_s
  uint64_t dropped_too_old = 0;   ///< older than the tf buffer can answer
  uint64_t dropped_overflow = 0;  ///< queue full
  uint64_t dropped_no_frame = 0;  ///< empty frame_id
  uint64_t dropped_time_jump = 0; ///< waiting when time jumped back
  uint64_t time_jumps = 0;        ///< stamps went backwards (bag loop, sim restart)
  uint64_t dropped() const {
    return dropped_timeout + dropped_too_old + dropped_overflow + dropped_no_frame +
           dropped_time_jump;
  }
};

/// tf2 refuses frame ids with a leading slash (tf1 style, still found in old bags).
inline std::string tfFrameId(const std::string& frame_id) {
  return !frame_id.empty() && frame_id[0] == '/' ? frame_id.substr(1) : frame_id;
}

template <class T>
class TfWaitQueue {
 public:
  enum class Push { Queued, TimeJump, NoFrame };

  /// `tf` must outlive the queue.
  TfWaitQueue(const tf2::BufferCore* tf, const TfWaitQueueConfig& config)
      : tf_(tf), config_(config) {}

  /// Queues `payload` (frame `frame_id`, stamp `stamp`; `end` non-zero: also wanted at `end`).
  /// Returns TimeJump when `stamp` is older than the newest stamp seen: everything waiting
  /// is dropped first (the caller should clear its tf buffer and reset what it assembles),
  /// then the message is queued. NoFrame: dropped, counted.
  Push push(T payload, const std::string& frame_id, const ros::Time& stamp,
            const ros::Time& end = ros::Time()) {
    ++stats_.pushed;
    Push result = Push::Queued;
    if (!newest_.isZero() && stamp < newest_) {
      ++stats_.time_jumps;
      stats_.dropped_time_jump += items_.size();
      items_.clear();
      result = Push::TimeJump;
    }
    newest_ = stamp;
    const std::string frame = tfFrameId(frame_id);
    if (frame.empty()) {
      ++stats_.dropped_no_frame;
      last_error_ = "message without frame_id";
      return Push::NoFrame;
    }
    items_.push_back(Item{std::move(payload), frame, stamp, end});
    while (items_.size() > config_.max_size) {
      ++stats_.dropped_overflow;
      last_error_ = "more than " + std::to_string(config_.max_size) + " messages waiting for tf " +
                    config_.target_frame + " <- " + items_.front().frame;
      items_.pop_front();
    }
    return result;
  }

  /// Releases waiting messages in order while tf covers them:
  /// `release(payload, frame, stamp, end_covered)`; `end_covered` is false when an end stamp
  /// was requested but tf did not cover it before the message expired. `final` (end of a bag)
  /// treats every message as expired. Returns the number released.
  template <class Release>
  std::size_t drain(Release&& release, bool final = false) {
    std::size_t n = 0;
    while (!items_.empty()) {
      Item& it = items_.front();
      const bool expired = final || (newest_ - it.stamp).toSec() > config_.wait_s;
      std::string why;
      const bool have = tf_->canTransform(config_.target_frame, it.frame, it.stamp, &why);
      const bool want_end = !it.end.isZero();
      const bool have_end = want_end && have &&
                            tf_->canTransform(config_.target_frame, it.frame, it.end, nullptr);
      if (have && (!want_end || have_end || expired)) {
        ++(want_end && !have_end ? stats_.released_partial : stats_.released);
        Item item = std::move(it);
        items_.pop_front();
        release(item.payload, item.frame, item.stamp, !want_end || have_end);
        ++n;
        continue;
      }
      if (!expired) break;  // tf may still come; later messages wait behind (order)
      if (why.find("past") != std::string::npos)
        ++stats_.dropped_too_old;
      else
        ++stats_.dropped_timeout;
      last_error_ = "no tf " + config_.target_frame + " <- " + it.frame + " at " +
                    std::to_string(it.stamp.toSec()) + " s: " + why;
      items_.pop_front();
    }
    return n;
  }

  void clear() { items_.clear(); }
  /// Forgets the newest stamp too (e.g. after the owner reset its tf buffer on purpose).
  void reset() {
    items_.clear();
    newest_ = ros::Time();
  }
  std::size_t size() const { return items_.size(); }
  const TfWaitQueueStats& stats() const { return stats_; }
  const TfWaitQueueConfig& config() const { return config_; }
  /// Why the last message was dropped (for a throttled warning).
  const std::string& lastError() const { return last_error_; }

 private:
  struct Item {
    T payload;
    std::string frame;
    ros::Time stamp, end;
  };
  const tf2::BufferCore* tf_;
  TfWaitQueueConfig config_;
  std::deque<Item> items_;
  ros::Time newest_;
  TfWaitQueueStats stats_;
  std::string last_error_;
};

}  // namespace vegetation_nav
