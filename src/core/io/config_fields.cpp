#include "vegetation_nav/core/io/config_fields.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "vegetation_nav/core/io/key_value_file.hpp"

namespace vegetation_nav {

std::string formatConfigDouble(double v) {
  char buf[64];
  for (int precision = 6; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof(buf), "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

bool parseConfigInt(const std::string& s, long long* out) {
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (s.empty() || *end != '\0' || errno == ERANGE) return false;
  *out = v;
  return true;
}

KeyValueConfigReader::KeyValueConfigReader(std::vector<std::pair<std::string, std::string>> values,
                                           std::string source)
    : values_(std::move(values)), used_(values_.size(), false), source_(std::move(source)) {}

const std::string* KeyValueConfigReader::find(const std::string& full) {
  // The last occurrence wins (a later --set overrides a config file).
  for (std::size_t k = values_.size(); k-- > 0;) {
    if (values_[k].first != full) continue;
    for (std::size_t j = 0; j < values_.size(); ++j)
      if (values_[j].first == full) used_[j] = true;
    return &values_[k].second;
  }
  return nullptr;
}

void KeyValueConfigReader::field(const std::string& name, double* value, double min, double max,
                                 const char*) {
  const std::string full = fullName(name);
  const std::string* s = find(full);
  if (!s) return;
  double v = 0.0;
  if (!parseFiniteDouble(*s, &v)) {
    errors_.push_back(source_ + ": " + full + ": '" + *s + "' is not a finite number");
  } else if (v < min || v > max) {
    errors_.push_back(source_ + ": " + full + ": " + *s + " is outside [" +
                      formatConfigDouble(min) + ", " + formatConfigDouble(max) + "]");
  } else {
    *value = v;
  }
}

void KeyValueConfigReader::field(const std::string& name, int* value, int min, int max,
                                 const char*) {
  const std::string full = fullName(name);
  const std::string* s = find(full);
  if (!s) return;
  long long v = 0;
  if (!parseConfigInt(*s, &v)) {
    errors_.push_back(source_ + ": " + full + ": '" + *s + "' is not an integer");
  } else if (v < min || v > max) {
    errors_.push_back(source_ + ": " + full + ": " + *s + " is outside [" +
                      std::to_string(min) + ", " + std::to_string(max) + "]");
  } else {
    *value = static_cast<int>(v);
  }
}

void KeyValueConfigReader::field(const std::string& name, std::size_t* value, std::size_t min,
                                 std::size_t max, const char*) {
  const std::string full = fullName(name);
  const std::string* s = find(full);
  if (!s) return;
  long long v = 0;
  if (!parseConfigInt(*s, &v)) {
    errors_.push_back(source_ + ": " + full + ": '" + *s + "' is not an integer");
  } else if (v < 0 || static_cast<unsigned long long>(v) < min ||
             static_cast<unsigned long long>(v) > max) {
    errors_.push_back(source_ + ": " + full + ": " + *s + " is outside [" +
                      std::to_string(min) + ", " + std::to_string(max) + "]");
  } else {
    *value = static_cast<std::size_t>(v);
  }
}

void KeyValueConfigReader::field(const std::string& name, bool* value, const char*) {
  const std::string full = fullName(name);
  const std::string* s = find(full);
  if (!s) return;
  if (*s == "true" || *s == "True" || *s == "1")
    *value = true;
  else if (*s == "false" || *s == "False" || *s == "0")
    *value = false;
  else
    errors_.push_back(source_ + ": " + full + ": '" + *s + "' is not true or false");
}

void KeyValueConfigReader::field(const std::string& name, std::string* value,
                                 const std::vector<std::string>& choices, const char*) {
  const std::string full = fullName(name);
  const std::string* s = find(full);
  if (!s) return;
  bool ok = choices.empty();
  for (const auto& c : choices) ok = ok || *s == c;
  if (ok) {
    *value = *s;
    return;
  }
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
  errors_.push_back(source_ + ": " + full + ": '" + *s + "' is not one of " +
                    (list.empty() ? std::string("(a non-empty string)") : list));
}

const std::vector<std::string>& KeyValueConfigReader::finish() {
  for (std::size_t k = 0; k < values_.size(); ++k)
    if (!used_[k]) {
      errors_.push_back(source_ + ": unknown parameter '" + values_[k].first + "'");
      used_[k] = true;
    }
  return errors_;
}

void ConfigDescriber::field(const std::string& name, double* value, double min, double max,
                            const char* doc) {
  rows_.push_back({fullName(name), "double", formatConfigDouble(*value),
                   "[" + formatConfigDouble(min) + ", " + formatConfigDouble(max) + "]", doc});
}

void ConfigDescriber::field(const std::string& name, int* value, int min, int max,
                            const char* doc) {
  rows_.push_back({fullName(name), "int", std::to_string(*value),
                   "[" + std::to_string(min) + ", " + std::to_string(max) + "]", doc});
}

void ConfigDescriber::field(const std::string& name, std::size_t* value, std::size_t min,
                            std::size_t max, const char* doc) {
  rows_.push_back({fullName(name), "int", std::to_string(*value),
                   "[" + std::to_string(min) + ", " + std::to_string(max) + "]", doc});
}

void ConfigDescriber::field(const std::string& name, bool* value, const char* doc) {
  rows_.push_back({fullName(name), "bool", *value ? "true" : "false", "", doc});
}

void ConfigDescriber::field(const std::string& name, std::string* value,
                            const std::vector<std::string>& choices, const char* doc) {
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : "|") + c;
  rows_.push_back({fullName(name), "string", *value, list, doc});
}

std::string ConfigDescriber::yaml() const {
  // Nested names become YAML mappings ("normals/min_gate" -> normals: {min_gate: ...}), the
  // form roslaunch's <rosparam> and `rosparam load` turn into private parameters.
  std::string s;
  std::vector<std::string> open;  // mapping keys currently open
  for (const auto& r : rows_) {
    std::vector<std::string> parts;
    std::size_t b = 0, e;
    while ((e = r.name.find('/', b)) != std::string::npos) {
      parts.push_back(r.name.substr(b, e - b));
      b = e + 1;
    }
    const std::string leaf = r.name.substr(b);
    std::size_t common = 0;
    while (common < open.size() && common < parts.size() && open[common] == parts[common])
      ++common;
    open.resize(common);
    for (std::size_t k = common; k < parts.size(); ++k) {
      s += std::string(2 * k, ' ') + parts[k] + ":\n";
      open.push_back(parts[k]);
    }
    const std::string v = r.type == "string" ? "\"" + r.value + "\"" : r.value;
    s += std::string(2 * parts.size(), ' ') + leaf + ": " + v + "  # " + r.doc +
         (r.range.empty() ? "" : " " + r.range) + "\n";
  }
  return s;
}

}  // namespace vegetation_nav
