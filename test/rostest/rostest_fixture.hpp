#pragma once
// What the rostest nodes share to build their fixtures: the package's tools (next to the test
// node's executable), commands run with their output kept for the failure message, a small
// remission model from a simulated drive, and the master's view of who subscribes to what.
// Header only: test/rostest/node_*.cpp are separate executables (CMake globs them).
#include <gtest/gtest.h>
#include <limits.h>
#include <ros/master.h>
#include <ros/this_node.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>

namespace vegetation_nav {
namespace rostest_fixture {

/// The folder of this executable: the package's tools (simulate, train_*) are built there too.
inline std::string toolDir() {
  char exe[PATH_MAX] = {0};
  const ssize_t n = ::readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n <= 0) return ".";
  const std::string path(exe, size_t(n));
  return path.substr(0, path.rfind('/'));
}

/// A fresh folder /tmp/<prefix>XXXXXX; empty on failure.
inline std::string makeTempDir(const std::string& prefix) {
  std::string tmpl = "/tmp/" + prefix + "XXXXXX";
  return ::mkdtemp(&tmpl[0]) ? tmpl : std::string();
}

/// Runs `cmd` (a shell command line) with its output in <dir>/log.txt; a failure is a test
/// failure that quotes the log. Returns the exit status.
inline int run(const std::string& cmd, const std::string& dir) {
  const std::string full = cmd + " > " + dir + "/log.txt 2>&1";
  const int rc = std::system(full.c_str());
  if (rc != 0) {
    std::string log;
    if (FILE* f = std::fopen((dir + "/log.txt").c_str(), "r")) {
      char buf[4096];
      size_t n;
      while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) log.append(buf, n);
      std::fclose(f);
    }
    ADD_FAILURE() << "command failed (" << rc << "): " << cmd << "\n" << log;
  }
  return rc;
}

/// A small remission model <dir>/<model> from a simulated drive: `simulate` (scenario, seed,
/// duration_s) into <dir>/<name>, `process_bag` (+ process_args) writes the truth-labelled
/// training set, `train_remission` one grid point. The model is a fixture, not what is tested.
inline bool trainRemissionModel(const std::string& bin, const std::string& dir,
                                const std::string& name, const std::string& scenario, int seed,
                                int duration_s, const std::string& process_args,
                                const std::string& model) {
  const std::string sim = dir + "/" + name, csv = dir + "/" + name + ".csv";
  return run(bin + "/simulate --scenario " + scenario + " --seed " + std::to_string(seed) +
                 " --duration " + std::to_string(duration_s) + " --quiet --output " + sim,
             dir) == 0 &&
         run(bin + "/process_bag --quiet " + process_args + " --bag " + sim + "/" + scenario +
                 ".bag --truth-training-set " + csv,
             dir) == 0 &&
         run(bin + "/train_remission --input " + csv + " --output " + dir + "/" + model +
                 " --search-samples 500 --train-samples 3000 --log2-l -5:-5 --log2-c 1:1",
             dir) == 0;
}

/// Whether `node` subscribes to `topic`, by the master's system state.
inline bool subscribes(const std::string& topic, const std::string& node) {
  XmlRpc::XmlRpcValue args, result, payload;
  args[0] = ros::this_node::getName();
  if (!ros::master::execute("getSystemState", args, result, payload, true)) return false;
  XmlRpc::XmlRpcValue& subs = payload[1];
  for (int i = 0; i < subs.size(); ++i) {
    if (std::string(subs[i][0]) != topic) continue;
    for (int j = 0; j < subs[i][1].size(); ++j)
      if (std::string(subs[i][1][j]) == node) return true;
  }
  return false;
}

}  // namespace rostest_fixture
}  // namespace vegetation_nav
