#include "vegetation_nav/core/map/map_saver.hpp"

#include <chrono>
#include <cstdio>
#include <ctime>

#include "vegetation_nav/core/io/atomic_file.hpp"

namespace vegetation_nav {

namespace {
double wallNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}
}  // namespace

ResumeResult resumeMap(VegetationMap* map, const std::string& path, std::string* message) {
  std::string content, why;
  if (!readFile(path, &content, &why)) {
    if (message) *message = "no map at '" + path + "' yet (" + why + "), starting empty";
    return ResumeResult::NoFile;
  }
  if (map->deserialize(content, path, &why)) {
    if (message)
      *message = "resumed '" + path + "' (" + std::to_string(map->tree().size()) + " nodes)";
    return ResumeResult::Resumed;
  }
  const std::string aside = path + ".rejected." + std::to_string(std::time(nullptr));
  const bool moved = std::rename(path.c_str(), aside.c_str()) == 0;
  if (message)
    *message = why + "; starting empty, the file " +
               (moved ? "was moved to " + aside : std::string("could not be moved aside"));
  return moved ? ResumeResult::RejectedMovedAside : ResumeResult::RejectedKept;
}

MapSaver::MapSaver(const VegetationMap* map, std::mutex* map_mutex, std::string path,
                   std::string creator)
    : map_(map), map_mutex_(map_mutex), path_(std::move(path)), creator_(std::move(creator)) {
  worker_ = std::thread([this] { run(); });
}

MapSaver::~MapSaver() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  if (worker_.joinable()) worker_.join();
}

void MapSaver::markChanged() {
  std::lock_guard<std::mutex> lock(mutex_);
  changed_ = true;
}

void MapSaver::requestAutosave() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stop_) return;
    if (!changed_) {
      ++status_.skipped_unchanged;
      return;
    }
    autosave_queued_ = true;
  }
  cv_.notify_all();
}

bool MapSaver::saveAndWait(std::string* message) {
  std::future<std::pair<bool, std::string>> result;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stop_) {
      if (message) *message = "the map saver is shut down";
      return false;
    }
    waiting_.emplace_back();
    result = waiting_.back().get_future();
  }
  cv_.notify_all();
  const auto r = result.get();
  if (message) *message = r.second;
  return r.first;
}

bool MapSaver::shutdown(std::string* message) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stop_) {
      if (message) *message = "already shut down";
      return true;
    }
    stop_ = true;
  }
  cv_.notify_all();
  if (worker_.joinable()) worker_.join();
  bool changed;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    changed = changed_;
  }
  if (!changed) {
    if (message) *message = "nothing changed since the last save";
    return true;
  }
  return saveOnce(message);
}

MapSaver::Status MapSaver::status() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return status_;
}

void MapSaver::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    cv_.wait(lock, [this] { return stop_ || autosave_queued_ || !waiting_.empty(); });
    if (!autosave_queued_ && waiting_.empty()) break;  // stop_, nothing left to do
    std::vector<std::promise<std::pair<bool, std::string>>> waiting;
    waiting.swap(waiting_);
    autosave_queued_ = false;
    lock.unlock();
    std::string message;
    const bool ok = saveOnce(&message);
    for (auto& p : waiting) p.set_value({ok, message});
    lock.lock();
  }
}

bool MapSaver::saveOnce(std::string* message) {
  if (path_.empty()) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++status_.failures;
    status_.last_error = "no map file configured";
    if (message) *message = status_.last_error;
    return false;
  }
  const double t0 = wallNow();
  std::string content;
  {
    std::lock_guard<std::mutex> map_lock(*map_mutex_);
    content = map_->serialize(creator_);
    std::lock_guard<std::mutex> lock(mutex_);
    changed_ = false;  // changes after this point belong to the next save
  }
  std::string err;
  const bool ok = writeFileAtomic(path_, content, &err);
  std::lock_guard<std::mutex> lock(mutex_);
  status_.last_save_duration_s = wallNow() - t0;
  if (ok) {
    ++status_.saves;
    status_.last_error.clear();
    status_.last_save_wall = wallNow();
    if (message) *message = "saved " + std::to_string(content.size()) + " bytes to " + path_;
  } else {
    ++status_.failures;
    changed_ = true;  // still unsaved
    status_.last_error = err;
    if (message) *message = "save failed (previous file kept): " + err;
  }
  return ok;
}

}  // namespace vegetation_nav
