#include "vegetation_nav/core/io/training_set.hpp"

#include "vegetation_nav/core/io/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

namespace vegetation_nav {
namespace {

void setErr(std::string* err, const std::string& msg) {
  if (err) *err = msg;
}

std::string trim(const std::string& s) {
  std::size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t' || s[b] == '\r')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r')) --e;
  return s.substr(b, e - b);
}

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    std::size_t comma = line.find(',', start);
    out.push_back(
        trim(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

bool parseNumber(const std::string& s, double* v) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  double d = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || errno == ERANGE) return false;
  if (!std::isfinite(d)) return false;
  *v = d;
  return true;
}

std::string joinNames(const std::vector<CsvColumn>& columns, bool required_only) {
  std::string s;
  for (const CsvColumn& c : columns)
    if (c.required || !required_only) s += (s.empty() ? "" : ",") + c.name;
  return s;
}

}  // namespace

bool readCsvByName(const std::string& path, const std::vector<CsvColumn>& columns,
                   const CsvRowCallback& row, std::string* err, std::vector<bool>* present) {
  std::ifstream in(path);
  if (!in) {
    setErr(err, "cannot open " + path);
    return false;
  }
  const std::string need = joinNames(columns, true);
  std::vector<int> col_of(columns.size(), -1);  // header position of each wanted column
  std::vector<double> values(columns.size());
  std::size_t n_cells = 0, line_no = 0;
  bool have_header = false;
  std::string line;
  while (std::getline(in, line)) {
    ++line_no;
    if (line_no == 1 && line.compare(0, 3, "\xEF\xBB\xBF") == 0) line.erase(0, 3);  // UTF-8 BOM
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    std::vector<std::string> cells = splitCsv(t);
    const std::string where = path + ":" + std::to_string(line_no) + ": ";
    if (!have_header) {
      for (std::size_t i = 0; i < cells.size(); ++i) {
        std::string name = cells[i];
        if (name.size() >= 2 && name.front() == '"' && name.back() == '"')
          name = trim(name.substr(1, name.size() - 2));
        for (std::size_t c = 0; c < columns.size(); ++c) {
          if (name != columns[c].name) continue;
          if (col_of[c] >= 0) {
            setErr(err, where + "column '" + name + "' appears twice in the header");
            return false;
          }
          col_of[c] = static_cast<int>(i);
        }
      }
      for (std::size_t c = 0; c < columns.size(); ++c)
        if (columns[c].required && col_of[c] < 0) {
          setErr(err, where + "missing required column '" + columns[c].name + "' (need " + need +
                          "; the header is '" + t + "')");
          return false;
        }
      n_cells = cells.size();
      have_header = true;
      if (present) {
        present->assign(columns.size(), false);
        for (std::size_t c = 0; c < columns.size(); ++c) (*present)[c] = col_of[c] >= 0;
      }
      continue;
    }
    if (cells.size() != n_cells) {
      setErr(err, where + "expected " + std::to_string(n_cells) + " columns, got " +
                      std::to_string(cells.size()));
      return false;
    }
    for (std::size_t c = 0; c < columns.size(); ++c) {
      if (col_of[c] < 0) {
        values[c] = columns[c].fallback;
        continue;
      }
      const std::string& cell = cells[static_cast<std::size_t>(col_of[c])];
      if (!parseNumber(cell, &values[c])) {
        setErr(err, where + "column '" + columns[c].name + "': not a finite number: '" + cell +
                        "'");
        return false;
      }
    }
    std::string why;
    if (!row(values.data(), line_no, &why)) {
      setErr(err, where + why);
      return false;
    }
  }
  if (in.bad()) {
    setErr(err, "read error on " + path);
    return false;
  }
  if (!have_header) {
    setErr(err, path + ": no header line naming the columns (need " + need + ")");
    return false;
  }
  return true;
}

bool readTrainingSetCsv(const std::string& path, std::vector<TrainingSample>* samples,
                        std::string* err) {
  enum { kRange, kIncidence, kRemission, kLabel, kProbability, kX, kY, kZ, kStamp };
  static const std::vector<CsvColumn> columns = {
      {"range", true, 0.0},        {"incidence", true, 0.0}, {"remission", true, 0.0},
      {"label", true, 0.0},        {"probability", false, 1.0}, {"x", false, 0.0},
      {"y", false, 0.0},           {"z", false, 0.0},        {"stamp", false, 0.0}};
  std::vector<TrainingSample> out;
  const auto row = [&out](const double* v, std::size_t, std::string* why) {
    if (v[kLabel] != 0.0 && v[kLabel] != 1.0) {
      *why = "label must be 0 (street) or 1 (vegetation)";
      return false;
    }
    TrainingSample s;
    s.range = static_cast<float>(v[kRange]);
    s.incidence = static_cast<float>(v[kIncidence]);
    s.remission = static_cast<float>(v[kRemission]);
    s.label = static_cast<int>(v[kLabel]);
    s.probability = static_cast<float>(v[kProbability]);
    s.x = static_cast<float>(v[kX]);
    s.y = static_cast<float>(v[kY]);
    s.z = static_cast<float>(v[kZ]);
    s.stamp = v[kStamp];
    out.push_back(s);
    return true;
  };
  if (!readCsvByName(path, columns, row, err)) return false;
  samples->insert(samples->end(), out.begin(), out.end());
  return true;
}

bool writeTrainingSetCsv(const std::string& path, const std::vector<TrainingSample>& samples,
                         std::string* err) {
  std::string text = "range,incidence,remission,label,probability,x,y,z,stamp\n";
  text.reserve(samples.size() * 96 + text.size());
  char buf[256];
  for (const TrainingSample& s : samples) {
    if (!std::isfinite(s.range) || !std::isfinite(s.incidence) || !std::isfinite(s.remission) ||
        !std::isfinite(s.probability) || !std::isfinite(s.x) || !std::isfinite(s.y) ||
        !std::isfinite(s.z) || !std::isfinite(s.stamp) || (s.label != 0 && s.label != 1)) {
      setErr(err, "refusing to write a non-finite value or a label other than 0/1 to " + path);
      return false;
    }
    // %.9g round-trips float, %.17g round-trips double.
    int n =
        std::snprintf(buf, sizeof(buf), "%.9g,%.9g,%.9g,%d,%.9g,%.9g,%.9g,%.9g,%.17g\n", s.range,
                      s.incidence, s.remission, s.label, s.probability, s.x, s.y, s.z, s.stamp);
    if (n <= 0 || n >= static_cast<int>(sizeof(buf))) {
      setErr(err, "cannot format training sample");
      return false;
    }
    text.append(buf, static_cast<std::size_t>(n));
  }
  return writeFileAtomic(path, text, err);
}

}  // namespace vegetation_nav
