#pragma once
/// @file Messages a subscriber never saw, from the gaps in header.seq. roscpp drops the oldest
/// message of a full subscriber queue without a word; a stage that counts the gaps can say in
/// /diagnostics how many it lost (queue, network or sender) instead of dropping them silently.
///
/// Why header.seq: roscpp writes a consecutive number per publisher into every message it
/// serializes (another process), and the stages number their own outputs (sweeps, classified
/// clouds), which a manager hands on by pointer. seq 0 (left unset by a publisher in the same
/// process) is ignored, and a sequence that does not increase (a restarted publisher) starts
/// over: the counter can miss losses but never invents them.
#include <atomic>
#include <cstdint>

namespace vegetation_nav {

class SeqGapCounter {
 public:
  /// `seq`: header.seq of the message just received. One caller at a time (the callback's lock).
  void add(uint32_t seq) {
    if (seq == 0) return;
    if (have_ && seq > last_) missed_ += seq - last_ - 1;
    have_ = true;
    last_ = seq;
  }
  /// Forgets the last seq, keeps the count: what is not subscribed to is not missed.
  void restart() { have_ = false; }
  /// Messages missed so far; safe to read from another thread (diagnostics).
  uint64_t missed() const { return missed_.load(); }

 private:
  bool have_ = false;
  uint32_t last_ = 0;
  std::atomic<uint64_t> missed_{0};
};

}  // namespace vegetation_nav
