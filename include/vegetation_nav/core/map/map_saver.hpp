#pragma once
/// @file MapSaver: saves a VegetationMap on its own worker thread, so that neither the sweep
/// callback nor a timer or service thread serializes or writes files. The worker takes the
/// owner's map mutex only while serializing (the map stays consistent and the lock is held for
/// the serialization alone, not the disk write) and writes with writeFileAtomic: a failed save
/// (full disk, no such directory) keeps the previous file and is reported.
#include <condition_variable>
#include <cstdint>
#include <future>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "vegetation_nav/core/map/vegetation_map.hpp"

namespace vegetation_nav {

/// What resumeMap() did.
enum class ResumeResult { Resumed, NoFile, RejectedMovedAside, RejectedKept };

/// Resumes a map file left by an earlier run (a clean shutdown, or the last autosave before a
/// kill -9). A file that load() refuses is renamed to `<path>.rejected.<unix time>` so that
/// the next autosave cannot overwrite what may still be recoverable; *message says what
/// happened either way.
ResumeResult resumeMap(VegetationMap* map, const std::string& path, std::string* message);

class MapSaver {
 public:
  struct Status {
    uint64_t saves = 0;
    uint64_t failures = 0;
    uint64_t skipped_unchanged = 0;  ///< autosaves with nothing new to save
    std::string last_error;          ///< of the last failed save; cleared by a good one
    double last_save_wall = 0.0;     ///< [s] wall clock (epoch) of the last good save, 0 = none
    double last_save_duration_s = 0.0;  ///< serialize + write
  };

  /// `map` and `map_mutex` must outlive the saver; every access of the owner to the map must
  /// hold `map_mutex`. `path` empty: requests fail ("no map file").
  MapSaver(const VegetationMap* map, std::mutex* map_mutex, std::string path, std::string creator);
  /// Stops the worker (a queued save is still written); no final save (see shutdown()).
  ~MapSaver();
  MapSaver(const MapSaver&) = delete;
  MapSaver& operator=(const MapSaver&) = delete;

  /// Something changed since the last save (call with or without the map mutex held).
  void markChanged();
  /// Autosave: queues a save if something changed since the last one; returns at once.
  void requestAutosave();
  /// Saves now (whether or not anything changed) and waits until the file is written.
  /// True on success; *message says what was written or why it failed.
  bool saveAndWait(std::string* message);
  /// Final save at shutdown (if anything changed), then the worker stops. Idempotent.
  bool shutdown(std::string* message = nullptr);

  Status status() const;
  const std::string& path() const { return path_; }

 private:
  void run();
  /// One save on the worker thread.
  bool saveOnce(std::string* message);

  const VegetationMap* map_;
  std::mutex* map_mutex_;
  const std::string path_, creator_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  bool changed_ = false, stop_ = false, autosave_queued_ = false;
  /// Explicit saves waiting for the worker (each gets the result of a save begun after it).
  std::vector<std::promise<std::pair<bool, std::string>>> waiting_;
  Status status_;
  std::thread worker_;
};

}  // namespace vegetation_nav
