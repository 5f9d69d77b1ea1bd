#pragma once
// Strict number parsing for the tools' command lines: `--seed abc` or `--duration 1x` ends the
// tool with status 2 and a one-line reason instead of silently becoming 0 (std::atoi).
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <utility>
#include <vector>

#include "vegetation_nav/core/io/key_value_file.hpp"

namespace vegetation_nav {
namespace tools {

[[noreturn]] inline void badNumber(const std::string& value, const char* expected) {
  std::fprintf(stderr, "%s: '%s' is not %s\n", program_invocation_short_name, value.c_str(),
               expected);
  std::exit(2);
}

/// The value after flag argv[*i] (advancing *i); exits with status 2 when it is missing.
inline std::string argValue(int argc, char** argv, int* i, const std::string& flag) {
  if (*i + 1 >= argc) {
    std::fprintf(stderr, "%s: %s needs a value (see --help)\n", program_invocation_short_name,
                 flag.c_str());
    std::exit(2);
  }
  return argv[++*i];
}

/// A finite double (no NaN, no inf, no trailing junk).
inline double argDouble(const std::string& v) {
  double d = 0.0;
  if (!parseFiniteDouble(v, &d)) badNumber(v, "a finite number");
  return d;
}

/// A signed 64-bit integer, all of `v`.
inline long long argInt64(const std::string& v) {
  errno = 0;
  char* end = nullptr;
  const long long n = std::strtoll(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0' || errno == ERANGE) badNumber(v, "an integer");
  return n;
}

/// An int, all of `v`.
inline int argInt(const std::string& v) {
  const long long n = argInt64(v);
  if (n < INT_MIN || n > INT_MAX) badNumber(v, "an integer in range");
  return static_cast<int>(n);
}

/// A non-negative integer (seeds, counts), all of `v`.
inline unsigned long long argUint(const std::string& v) {
  if (v.empty() || v[0] == '-') badNumber(v, "a non-negative integer");
  errno = 0;
  char* end = nullptr;
  const unsigned long long n = std::strtoull(v.c_str(), &end, 10);
  if (*end != '\0' || errno == ERANGE) badNumber(v, "a non-negative integer");
  return n;
}

/// `--grid lmin,lmax,cmin,cmax`: the log2 l and log2 C ranges of an SVM grid search, four
/// integers separated by commas (anything else exits with status 2).
inline void argGrid(const std::string& v, int* l_min, int* l_max, int* c_min, int* c_max) {
  int* out[4] = {l_min, l_max, c_min, c_max};
  std::size_t pos = 0;
  for (int k = 0; k < 4; ++k) {
    const std::size_t comma = v.find(',', pos);
    if ((k < 3) != (comma != std::string::npos)) badNumber(v, "a grid lmin,lmax,cmin,cmax");
    *out[k] = argInt(v.substr(pos, k < 3 ? comma - pos : std::string::npos));
    pos = comma + 1;
  }
}

using ConfigValues = std::vector<std::pair<std::string, std::string>>;

/// `--set NAME=VALUE` (any Config field by its parameter name, nested names with '/') and
/// `--config FILE` (a flat or nested `key: value` YAML file, e.g. config/<nodelet>.yaml):
/// appends to *values and returns true when argv[*i] was one of them. A malformed file or
/// pair exits with status 2. Later values win, so `--set` after `--config` overrides it.
/// `prefix` (e.g. "sweep_assembler/") is put before names from a file that holds one
/// nodelet's parameters.
inline bool configArg(int argc, char** argv, int* i, ConfigValues* values,
                      const std::string& file_prefix = "") {
  const std::string a = argv[*i];
  if (a == "--set") {
    const std::string kv = argValue(argc, argv, i, a);
    const std::size_t eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) {
      std::fprintf(stderr, "%s: --set needs NAME=VALUE, got '%s'\n", program_invocation_short_name,
                   kv.c_str());
      std::exit(2);
    }
    values->emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
    return true;
  }
  if (a == "--config") {
    const std::string path = argValue(argc, argv, i, a);
    KeyValueFile f;
    std::string err;
    if (!f.load(path, &err)) {
      std::fprintf(stderr, "%s: --config: %s\n", program_invocation_short_name, err.c_str());
      std::exit(2);
    }
    for (const auto& kv : f.values()) values->emplace_back(file_prefix + kv.first, kv.second);
    return true;
  }
  return false;
}

/// The values whose names start with `prefix`, with the prefix removed (one stage's share).
inline ConfigValues configSection(const ConfigValues& values, const std::string& prefix) {
  ConfigValues out;
  for (const auto& kv : values)
    if (kv.first.compare(0, prefix.size(), prefix) == 0)
      out.emplace_back(kv.first.substr(prefix.size()), kv.second);
  return out;
}

}  // namespace tools
}  // namespace vegetation_nav
