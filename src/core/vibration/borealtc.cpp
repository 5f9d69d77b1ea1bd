#include "vegetation_nav/core/vibration/borealtc.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <dirent.h>
#include <cstdlib>
#include <map>
#include <utility>

#include "vegetation_nav/core/io/training_set.hpp"

namespace vegetation_nav {

std::string BorealRun::name() const {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "%02d", index);
  return terrain + "/" + buf;
}

int borealTerrainLabel(const std::string& t) {
  if (t == "ASPHALT" || t == "FLOORING") return 0;
  if (t == "SANDY_LOAM" || t == "SNOW") return 1;
  return -1;
}

namespace {

/// Number N of a run file named <kind>_<N>.csv (N: 1-9 decimal digits, any zero padding);
/// -1 for any other name.
int runNumber(const std::string& name, const std::string& kind) {
  const std::string prefix = kind + "_", suffix = ".csv";
  if (name.size() <= prefix.size() + suffix.size() || name.compare(0, prefix.size(), prefix) != 0 ||
      name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
    return -1;
  const std::string digits =
      name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
  if (digits.empty() || digits.size() > 9 ||
      digits.find_first_not_of("0123456789") != std::string::npos)
    return -1;
  return std::atoi(digits.c_str());
}

}  // namespace

bool loadBorealRun(const std::string& imu_csv, const std::string& pro_csv, double wheel_track,
                   BorealRun* run, std::string* err) {
  if (!(wheel_track > 0.0)) {
    if (err) *err = "wheel_track must be > 0";
    return false;
  }
  static const std::vector<CsvColumn> imu_columns = {{"time"}, {"wx"}, {"wy"}, {"wz"},
                                                     {"ax"},   {"ay"}, {"az"}};
  std::vector<VibrationImuSample> imu;
  const bool imu_ok = readCsvByName(
      imu_csv, imu_columns,
      [&imu](const double* r, std::size_t, std::string*) {
        VibrationImuSample s;
        s.stamp = r[0];
        s.gyro[0] = r[1];
        s.gyro[1] = r[2];
        s.gyro[2] = r[3];
        s.acc[0] = r[4];
        s.acc[1] = r[5];
        s.acc[2] = r[6];
        imu.push_back(s);
        return true;
      },
      err);
  if (!imu_ok) return false;
  // Wheel speeds by name: another recording of the same robot writes time,velL,velR,curL,curR.
  static const std::vector<CsvColumn> pro_columns = {{"time"}, {"velL"}, {"velR"}};
  std::vector<VibrationOdomSample> odom;
  const bool pro_ok = readCsvByName(
      pro_csv, pro_columns,
      [&odom, wheel_track](const double* r, std::size_t, std::string*) {
        VibrationOdomSample o;
        o.stamp = r[0];
        o.v = 0.5 * (r[1] + r[2]);
        o.w = (r[2] - r[1]) / wheel_track;
        odom.push_back(o);
        return true;
      },
      err);
  if (!pro_ok) return false;
  run->imu.swap(imu);
  run->odom.swap(odom);
  return true;
}

bool loadBorealTc(const std::string& root, const std::vector<std::string>& terrains,
                  double wheel_track, std::vector<BorealRun>* runs, std::string* err,
                  std::vector<std::string>* warnings) {
  runs->clear();
  // Without a list to report into, what would be a warning is an error.
  auto report = [&](const std::string& msg) {
    if (warnings) {
      warnings->push_back(msg);
      return true;
    }
    if (err) *err = msg;
    return false;
  };
  for (const std::string& t : terrains) {
    const std::string dir = root + "/" + t;
    DIR* d = opendir(dir.c_str());
    if (!d) {
      if (err) *err = "cannot open directory " + dir;
      return false;
    }
    std::vector<std::string> names;
    while (dirent* e = readdir(d)) names.push_back(e->d_name);
    closedir(d);
    std::sort(names.begin(), names.end());
    std::map<int, std::pair<std::string, std::string>> files;  // run -> (imu, pro) file names
    for (const std::string& name : names) {
      for (const char* kind : {"imu", "pro"}) {
        if (name.compare(0, 4, std::string(kind) + "_") != 0) continue;
        const int n = runNumber(name, kind);
        if (n < 0) {
          if (!report(dir + "/" + name + ": not named " + kind + "_<number>.csv, ignored"))
            return false;
          continue;
        }
        std::string& slot = kind[0] == 'i' ? files[n].first : files[n].second;
        if (!slot.empty()) {
          if (err)
            *err = dir + ": two " + kind + " files for run " + std::to_string(n) + ": " + slot +
                   " and " + name;
          return false;
        }
        slot = name;
      }
    }
    std::size_t paired = 0;
    for (const auto& f : files) {
      const std::string& imu = f.second.first;
      const std::string& pro = f.second.second;
      if (imu.empty() || pro.empty()) {
        const std::string& have = imu.empty() ? pro : imu;
        if (!report(dir + "/" + have + " has no " + (imu.empty() ? "imu" : "pro") + "_" +
                    std::to_string(f.first) + ".csv partner (any zero padding): run skipped"))
          return false;
        continue;
      }
      BorealRun r;
      r.terrain = t;
      r.index = f.first;
      r.label = borealTerrainLabel(t);
      if (!loadBorealRun(dir + "/" + imu, dir + "/" + pro, wheel_track, &r, err)) return false;
      runs->push_back(std::move(r));
      ++paired;
    }
    if (paired == 0 && !report(dir + ": no paired imu_N.csv / pro_N.csv runs")) return false;
  }
  if (runs->empty()) {
    if (err) *err = "no runs found under " + root;
    return false;
  }
  return true;
}

std::vector<bool> borealTrainMask(const std::vector<BorealRun>& runs) {
  std::map<std::string, std::vector<std::pair<int, std::size_t>>> by_terrain;
  for (std::size_t i = 0; i < runs.size(); ++i)
    by_terrain[runs[i].terrain].push_back({runs[i].index, i});
  std::vector<bool> mask(runs.size(), false);
  for (auto& kv : by_terrain) {
    std::sort(kv.second.begin(), kv.second.end());
    for (std::size_t k = 0; k < kv.second.size(); ++k) mask[kv.second[k].second] = (k % 2 == 0);
  }
  return mask;
}

VibrationStreamStats borealFeatures(const BorealRun& run, const VibrationFeatureConfig& config,
                                    std::vector<std::vector<double>>* X) {
  VibrationFeatureStream stream(config);
  const VibrationFeatureStream::Callback out = [X](const VibrationWindow&,
                                                   const std::vector<double>& f) {
    X->push_back(f);
  };
  std::size_t i = 0, j = 0;
  while (i < run.imu.size() || j < run.odom.size()) {
    if (j < run.odom.size() && (i >= run.imu.size() || run.odom[j].stamp <= run.imu[i].stamp))
      stream.addOdom(run.odom[j++], out);
    else
      stream.addImu(run.imu[i++], out);
  }
  stream.flush(out);
  return stream.stats();
}

}  // namespace vegetation_nav
