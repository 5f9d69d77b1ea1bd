#pragma once
/// @file Flat `key: value` text files (a YAML subset): sensor configs, feature configs and model
/// metadata. One parser for all of them so every file format error reads the same way.
#include <map>
#include <string>
#include <vector>

#include "vegetation_nav/core/io/atomic_file.hpp"

namespace vegetation_nav {

/// Ordered key -> value map read from / written to a flat `key: value` file.
class KeyValueFile {
 public:
  /// Parses `text`. Blank lines and `#` comments are ignored; values may be quoted; a list
  /// value is written `[a, b, c]`. A key without a value followed by more indented lines is
  /// a nested mapping (YAML block style, as rosparam writes it): its keys are read as
  /// "outer/inner". Returns false and sets *err (with line number) on error.
  bool parse(const std::string& text, std::string* err);
  /// Reads and parses a file; false + *err if unreadable or malformed.
  bool load(const std::string& path, std::string* err);
  /// Writes atomically (temporary file + rename), so a reader never sees half a file.
  bool save(const std::string& path, std::string* err) const;
  std::string toString() const;

  bool has(const std::string& key) const { return values_.count(key) != 0; }
  void set(const std::string& key, const std::string& value);
  void set(const std::string& key, double value);
  const std::map<std::string, std::string>& values() const { return values_; }

  /// Typed getters: return false + *err when the key is missing (and no default) or the value
  /// does not parse completely as the requested type (so "1.5x" or "nan" never slip through).
  bool getString(const std::string& key, std::string* out, std::string* err) const;
  bool getDouble(const std::string& key, double* out, std::string* err) const;
  bool getInt(const std::string& key, long* out, std::string* err) const;
  bool getDoubleList(const std::string& key, std::vector<double>* out, std::string* err) const;
  /// Like getDouble, but leaves *out untouched (its default) when the key is absent.
  bool getDoubleOr(const std::string& key, double* out, std::string* err) const;

 private:
  std::map<std::string, std::string> values_;
};

/// Parses a finite double, all of `s` (surrounding spaces allowed). False on junk, NaN or inf.
bool parseFiniteDouble(const std::string& s, double* out);

}  // namespace vegetation_nav
