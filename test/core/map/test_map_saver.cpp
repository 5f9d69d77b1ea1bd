// MapSaver (worker-thread saves, autosave, shutdown save) and resumeMap (the restart after a
// clean shutdown or a kill -9).
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <random>
#include <thread>

#include "vegetation_nav/core/io/atomic_file.hpp"
#include "vegetation_nav/core/map/map_saver.hpp"

using namespace vegetation_nav;

namespace {

std::string tmpDir() {
  char tmpl[] = "/tmp/test_map_saver_XXXXXX";
  const char* d = mkdtemp(tmpl);
  return d ? d : "/tmp";
}

void insertSome(VegetationMap* m, std::mt19937* rng, int n = 200) {
  std::uniform_real_distribution<float> u(-5.f, 5.f);
  Sweep s;
  s.scans = 1;
  s.beams = static_cast<uint32_t>(n);
  std::vector<float> p;
  for (int i = 0; i < n; ++i) {
    SweepPoint pt;
    pt.x = u(*rng);
    pt.y = u(*rng);
    pt.z = 0.02f;
    pt.range = 3.0f;
    s.points.push_back(pt);
    p.push_back(pt.x > 0 ? 0.9f : 0.1f);
  }
  m->insertSweep(s, p, Eigen::Isometry3d::Identity());
}

bool loadsIdentical(const std::string& path, const VegetationMap& want) {
  VegetationMap m{VegetationMapConfig()};
  std::string err;
  return m.load(path, &err) && m.tree().identical(want.tree());
}

template <class Pred>
bool waitFor(Pred pred, double seconds = 10.0) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return pred();
}

}  // namespace

TEST(MapSaver, SaveAndWaitWritesTheMap) {
  const std::string path = tmpDir() + "/map.vmap";
  std::mutex mutex;
  VegetationMap map{VegetationMapConfig()};
  std::mt19937 rng(1);
  insertSome(&map, &rng);
  MapSaver saver(&map, &mutex, path, "test");
  std::string msg;
  ASSERT_TRUE(saver.saveAndWait(&msg)) << msg;
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_TRUE(loadsIdentical(path, map));
  EXPECT_EQ(saver.status().saves, 1u);
  EXPECT_GT(saver.status().last_save_wall, 0.0);
}

TEST(MapSaver, AutosaveOnlyWhenChangedAndShutdownSavesTheRest) {
  const std::string path = tmpDir() + "/map.vmap";
  std::mutex mutex;
  VegetationMap map{VegetationMapConfig()};
  std::mt19937 rng(2);
  MapSaver saver(&map, &mutex, path, "test");
  saver.requestAutosave();  // nothing changed yet
  EXPECT_EQ(saver.status().skipped_unchanged, 1u);
  EXPECT_NE(access(path.c_str(), F_OK), 0);
  {
    std::lock_guard<std::mutex> l(mutex);
    insertSome(&map, &rng);
    saver.markChanged();
  }
  saver.requestAutosave();
  ASSERT_TRUE(waitFor([&] { return saver.status().saves == 1; }));
  {
    std::lock_guard<std::mutex> l(mutex);
    EXPECT_TRUE(loadsIdentical(path, map));
  }
  saver.requestAutosave();  // unchanged again
  EXPECT_EQ(saver.status().skipped_unchanged, 2u);
  {
    std::lock_guard<std::mutex> l(mutex);
    insertSome(&map, &rng);
    saver.markChanged();
  }
  std::string msg;
  ASSERT_TRUE(saver.shutdown(&msg)) << msg;
  EXPECT_EQ(saver.status().saves, 2u);
  EXPECT_TRUE(loadsIdentical(path, map));
  EXPECT_FALSE(saver.saveAndWait(&msg));  // shut down
}

TEST(MapSaver, SavesWhileTheMapGrowsAreAlwaysComplete) {
  const std::string path = tmpDir() + "/map.vmap";
  std::mutex mutex;
  VegetationMap map{VegetationMapConfig()};
  MapSaver saver(&map, &mutex, path, "test");
  std::atomic<bool> stop{false};
  std::thread writer([&] {
    std::mt19937 rng(3);
    while (!stop) {
      std::lock_guard<std::mutex> l(mutex);
      insertSome(&map, &rng, 50);
      saver.markChanged();
    }
  });
  int checked = 0;
  for (int i = 0; i < 20; ++i) {
    saver.requestAutosave();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    VegetationMap m{VegetationMapConfig()};
    std::string err;
    if (access(path.c_str(), F_OK) == 0) {
      EXPECT_TRUE(m.load(path, &err)) << err;  // never a half-written file
      ++checked;
    }
  }
  stop = true;
  writer.join();
  EXPECT_GT(checked, 5);
  std::string msg;
  ASSERT_TRUE(saver.shutdown(&msg)) << msg;
  EXPECT_TRUE(loadsIdentical(path, map));
}

TEST(MapSaver, AFailedSaveIsReportedAndRetried) {
  const std::string dir = tmpDir();
  std::mutex mutex;
  VegetationMap map{VegetationMapConfig()};
  std::mt19937 rng(4);
  insertSome(&map, &rng);
  MapSaver saver(&map, &mutex, dir + "/missing_dir/map.vmap", "test");
  saver.markChanged();
  std::string msg;
  EXPECT_FALSE(saver.saveAndWait(&msg));
  EXPECT_NE(msg.find("previous file kept"), std::string::npos) << msg;
  EXPECT_EQ(saver.status().failures, 1u);
  EXPECT_FALSE(saver.status().last_error.empty());
  // still unsaved, so the next autosave tries again
  saver.requestAutosave();
  EXPECT_TRUE(waitFor([&] { return saver.status().failures == 2; }));
  MapSaver none(&map, &mutex, "", "test");
  EXPECT_FALSE(none.saveAndWait(&msg));
  EXPECT_NE(msg.find("no map file"), std::string::npos);
}

TEST(ResumeMap, ResumesMovesRefusedFilesAsideAndStartsEmptyWithoutAFile) {
  const std::string dir = tmpDir();
  const std::string path = dir + "/map.vmap";
  VegetationMap map{VegetationMapConfig()};
  std::string msg;
  EXPECT_EQ(resumeMap(&map, path, &msg), ResumeResult::NoFile) << msg;
  VegetationMap saved{VegetationMapConfig()};
  std::mt19937 rng(5);
  insertSome(&saved, &rng);
  std::string err;
  ASSERT_TRUE(saved.save(path, &err)) << err;
  EXPECT_EQ(resumeMap(&map, path, &msg), ResumeResult::Resumed) << msg;
  EXPECT_TRUE(map.tree().identical(saved.tree()));
  // A truncated file (what a crash of a non-atomic writer would leave) is refused and kept.
  std::string bytes;
  ASSERT_TRUE(readFile(path, &bytes, &err));
  {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f << bytes.substr(0, bytes.size() / 2);
  }
  VegetationMap fresh{VegetationMapConfig()};
  EXPECT_EQ(resumeMap(&fresh, path, &msg), ResumeResult::RejectedMovedAside) << msg;
  EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
  EXPECT_NE(access(path.c_str(), F_OK), 0);  // moved, so an autosave cannot overwrite it
  EXPECT_EQ(fresh.tree().size(), 0u);
  const std::string aside = msg.substr(msg.find(path + ".rejected."));
  EXPECT_EQ(access(aside.c_str(), F_OK), 0) << aside;
}
