#pragma once
/// @file Reading recorded bags offline, shared by process_bag, label_bag and bench_sweep: plays
/// a bag in time order, puts /tf and /tf_static into a tf2::BufferCore (also from connections
/// recorded without a message type), and hands every other message to the handler registered
/// for its topic (leading '/' ignored). No master, as fast as the CPU allows.
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <tf2/buffer_core.h>

#include <functional>
#include <map>
#include <memory>
#include <string>

namespace vegetation_nav {

class BagReader {
 public:
  using Handler = std::function<void(const rosbag::MessageInstance&)>;
  /// `progress(bag_time_done, bag_duration)` about every 0.25 s of wall time.
  using Progress = std::function<void(double done_s, double total_s)>;

  BagReader() = default;
  /// Opens `path`; false + *err if it cannot be read. The tf buffer holds `tf_cache_s`.
  bool open(const std::string& path, double tf_cache_s, std::string* err);

  /// Registers a handler for `topic` (with or without leading '/').
  void on(const std::string& topic, Handler handler);
  /// Called after every message (tf included), e.g. to drain a tf wait queue.
  void afterEach(std::function<void()> f) { after_each_ = std::move(f); }

  /// Plays the whole bag. Returns false + *err on a read error (what was played stays played).
  bool play(const Progress& progress, std::string* err);
  /// Only /tf and /tf_static, all of them (for tools that pose every scan up front).
  bool loadTf(std::string* err);

  tf2::BufferCore& tf() { return *tf_; }
  double beginTime() const { return begin_; }
  double endTime() const { return end_; }
  uint64_t tfRejected() const { return tf_rejected_; }
  uint64_t tfTransforms() const { return tf_transforms_; }
  /// Topics recorded without a message type (their messages cannot be instantiated).
  const std::vector<std::string>& untypedTopics() const { return untyped_; }
  rosbag::Bag& bag() { return bag_; }

 private:
  void addTf(const rosbag::MessageInstance& m);
  static std::string strip(const std::string& t) {
    return !t.empty() && t[0] == '/' ? t.substr(1) : t;
  }

  rosbag::Bag bag_;
  std::unique_ptr<tf2::BufferCore> tf_;
  std::map<std::string, Handler> handlers_;
  std::function<void()> after_each_;
  double begin_ = 0.0, end_ = 0.0;
  uint64_t tf_rejected_ = 0, tf_transforms_ = 0;
  std::vector<std::string> untyped_;
};

}  // namespace vegetation_nav
