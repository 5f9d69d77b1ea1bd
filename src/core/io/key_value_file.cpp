#include "vegetation_nav/core/io/key_value_file.hpp"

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
#include <vector>

namespace vegetation_nav {
namespace {

std::string trim(const std::string& s) {
  const char* ws = " \t\r\n";
  const auto b = s.find_first_not_of(ws);
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(ws);
  return s.substr(b, e - b + 1);
}

std::string unquote(const std::string& s) {
  if (s.size() >= 2 && (s.front() == '"' || s.front() == '\'') && s.back() == s.front()) {
    return s.substr(1, s.size() - 2);
  }
  return s;
}

}  // namespace

bool parseFiniteDouble(const std::string& s, double* out) {
  const std::string t = trim(s);
  if (t.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(t.c_str(), &end);
  if (end != t.c_str() + t.size() || errno == ERANGE || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

bool KeyValueFile::parse(const std::string& text, std::string* err) {
  values_.clear();
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  // Open mappings (YAML block style): indentation and full name of each "key:" without value.
  struct Open {
    std::size_t indent;
    std::string name;
    bool has_children;
  };
  std::vector<Open> open;
  auto close = [&](std::size_t indent) {
    while (!open.empty() && open.back().indent >= indent) {
      // A key without value and without children is an empty value, as before.
      if (!open.back().has_children) values_[open.back().name] = "";
      open.pop_back();
    }
  };
  while (std::getline(in, line)) {
    ++lineno;
    // A '#' starts a comment unless it is inside quotes.
    bool quoted = false;
    char q = 0;
    for (std::size_t i = 0; i < line.size(); ++i) {
      const char c = line[i];
      if (quoted) {
        if (c == q) quoted = false;
      } else if (c == '"' || c == '\'') {
        quoted = true;
        q = c;
      } else if (c == '#') {
        line.resize(i);
        break;
      }
    }
    const std::string t = trim(line);
    if (t.empty() || t == "---") continue;
    const std::size_t indent = line.find_first_not_of(" \t");
    const auto colon = t.find(':');
    if (colon == std::string::npos || colon == 0) {
      if (err) *err = "line " + std::to_string(lineno) + ": expected 'key: value', got '" + t + "'";
      return false;
    }
    const std::string key = trim(t.substr(0, colon));
    if (key.find_first_of(" \t") != std::string::npos) {
      if (err) *err = "line " + std::to_string(lineno) + ": key with spaces '" + key + "'";
      return false;
    }
    close(indent);
    if (!open.empty()) open.back().has_children = true;
    const std::string full = open.empty() ? key : open.back().name + "/" + key;
    const std::string value = unquote(trim(t.substr(colon + 1)));
    if (values_.count(full)) {
      if (err) *err = "line " + std::to_string(lineno) + ": duplicate key '" + full + "'";
      return false;
    }
    if (value.empty()) {
      open.push_back(Open{indent, full, false});  // a nested mapping, or an empty value
    } else {
      values_[full] = value;
    }
  }
  close(0);
  return true;
}

bool KeyValueFile::load(const std::string& path, std::string* err) {
  std::string text;
  if (!readFile(path, &text, err)) return false;
  std::string perr;
  if (!parse(text, &perr)) {
    if (err) *err = path + ": " + perr;
    return false;
  }
  return true;
}

std::string KeyValueFile::toString() const {
  std::ostringstream ss;
  for (const auto& kv : values_) ss << kv.first << ": " << kv.second << "\n";
  return ss.str();
}

bool KeyValueFile::save(const std::string& path, std::string* err) const {
  return writeFileAtomic(path, toString(), err);
}

void KeyValueFile::set(const std::string& key, const std::string& value) { values_[key] = value; }

void KeyValueFile::set(const std::string& key, double value) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.17g", value);
  values_[key] = buf;
}

bool KeyValueFile::getString(const std::string& key, std::string* out, std::string* err) const {
  const auto it = values_.find(key);
  if (it == values_.end()) {
    if (err) *err = "missing key '" + key + "'";
    return false;
  }
  *out = it->second;
  return true;
}

bool KeyValueFile::getDouble(const std::string& key, double* out, std::string* err) const {
  std::string s;
  if (!getString(key, &s, err)) return false;
  if (!parseFiniteDouble(s, out)) {
    if (err) *err = "key '" + key + "': '" + s + "' is not a finite number";
    return false;
  }
  return true;
}

bool KeyValueFile::getDoubleOr(const std::string& key, double* out, std::string* err) const {
  if (!has(key)) return true;
  return getDouble(key, out, err);
}

bool KeyValueFile::getInt(const std::string& key, long* out, std::string* err) const {
  std::string s;
  if (!getString(key, &s, err)) return false;
  const std::string t = trim(s);
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(t.c_str(), &end, 10);
  if (t.empty() || end != t.c_str() + t.size() || errno == ERANGE) {
    if (err) *err = "key '" + key + "': '" + s + "' is not an integer";
    return false;
  }
  *out = v;
  return true;
}

bool KeyValueFile::getDoubleList(const std::string& key, std::vector<double>* out,
                                 std::string* err) const {
  std::string s;
  if (!getString(key, &s, err)) return false;
  std::string t = trim(s);
  if (t.size() < 2 || t.front() != '[' || t.back() != ']') {
    if (err) *err = "key '" + key + "': expected a list [a, b, ...], got '" + s + "'";
    return false;
  }
  t = t.substr(1, t.size() - 2);
  out->clear();
  if (trim(t).empty()) return true;
  std::istringstream in(t);
  std::string item;
  while (std::getline(in, item, ',')) {
    double v;
    if (!parseFiniteDouble(item, &v)) {
      if (err) *err = "key '" + key + "': list item '" + trim(item) + "' is not a finite number";
      return false;
    }
    out->push_back(v);
  }
  return true;
}


}  // namespace vegetation_nav
