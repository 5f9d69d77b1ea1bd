#pragma once
/// @file One description of a Config struct's fields (name, type, range, unit, meaning), so
/// the nodelets' private parameters, the tools' `--set name=value` / `--config FILE`, the
/// config/*.yaml defaults test and the README tables are read from one place and never drift.
///
/// A Config lists its fields once:
///   void SweepAssemblerConfig::visit(ConfigVisitor& v) {
///     v.field("mode", &mode, {"nodding", "fixed"}, "sweep segmentation");
///     v.field("min_range", &min_range, 0.0, 1e3, "[m] drop closer returns");
///     v.nested("normals", &normals);   // names "normals/<field>"
///   }
/// and every reader (ROS params, key-value files) enforces one policy: an absent name keeps
/// the default; a present name with a wrong type, a non-integral value for an integer, a value
/// outside its range or not among its choices is an error naming the parameter, and the field
/// keeps its default. Nothing wraps (a negative count never becomes a huge unsigned).
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace vegetation_nav {

class ConfigVisitor {
 public:
  virtual ~ConfigVisitor() = default;
  /// [min, max] inclusive.
  virtual void field(const std::string& name, double* value, double min, double max,
                     const char* doc) = 0;
  virtual void field(const std::string& name, int* value, int min, int max, const char* doc) = 0;
  /// Counts and sizes: a negative value is an error, never a wrap to a huge number.
  virtual void field(const std::string& name, std::size_t* value, std::size_t min,
                     std::size_t max, const char* doc) = 0;
  virtual void field(const std::string& name, bool* value, const char* doc) = 0;
  /// `choices` empty = any string (emptiness, where it matters, is for validate()).
  virtual void field(const std::string& name, std::string* value,
                     const std::vector<std::string>& choices, const char* doc) = 0;

  /// A nested Config: its fields appear as "<prefix>/<name>".
  template <class Config>
  void nested(const std::string& prefix, Config* c) {
    const std::string saved = prefix_;
    prefix_ = saved + prefix + "/";
    c->visit(*this);
    prefix_ = saved;
  }

 protected:
  /// Full name of a field (with the nested prefixes).
  std::string fullName(const std::string& name) const { return prefix_ + name; }

 private:
  std::string prefix_;
};

/// Reads fields from flat `name: value` / `name=value` pairs (a KeyValueFile's values or
/// command-line `--set` arguments). Unknown names are errors too (a typo must not pass).
class KeyValueConfigReader : public ConfigVisitor {
 public:
  /// `values`: name -> text. `source` names where they came from (for messages).
  KeyValueConfigReader(std::vector<std::pair<std::string, std::string>> values,
                       std::string source);
  void field(const std::string& name, double* value, double min, double max,
             const char* doc) override;
  void field(const std::string& name, int* value, int min, int max, const char* doc) override;
  void field(const std::string& name, std::size_t* value, std::size_t min, std::size_t max,
             const char* doc) override;
  void field(const std::string& name, bool* value, const char* doc) override;
  void field(const std::string& name, std::string* value, const std::vector<std::string>& choices,
             const char* doc) override;
  /// After visiting: names given that no field consumed become errors.
  const std::vector<std::string>& finish();
  const std::vector<std::string>& errors() const { return errors_; }

 private:
  const std::string* find(const std::string& full);
  std::vector<std::pair<std::string, std::string>> values_;
  std::vector<bool> used_;
  std::string source_;
  std::vector<std::string> errors_;
};

/// One row per field: name, type, default (the visited value), range/choices, doc.
struct ConfigFieldInfo {
  std::string name, type, value, range, doc;
};

/// Collects ConfigFieldInfo rows (docs tables, `--print-config`, the YAML defaults test).
class ConfigDescriber : public ConfigVisitor {
 public:
  void field(const std::string& name, double* value, double min, double max,
             const char* doc) override;
  void field(const std::string& name, int* value, int min, int max, const char* doc) override;
  void field(const std::string& name, std::size_t* value, std::size_t min, std::size_t max,
             const char* doc) override;
  void field(const std::string& name, bool* value, const char* doc) override;
  void field(const std::string& name, std::string* value, const std::vector<std::string>& choices,
             const char* doc) override;
  const std::vector<ConfigFieldInfo>& rows() const { return rows_; }
  /// `name: value  # doc` lines; nested names as YAML mappings (what rosparam loads).
  std::string yaml() const;

 private:
  std::vector<ConfigFieldInfo> rows_;
};

/// Applies `--set` pairs / a config file to a Config and validates it. False + *err (every
/// problem, one per line) when a value is bad, a name unknown or validate() fails.
template <class Config>
bool applyConfigValues(const std::vector<std::pair<std::string, std::string>>& values,
                       const std::string& source, Config* c, std::string* err) {
  KeyValueConfigReader reader(values, source);
  c->visit(reader);
  std::vector<std::string> errors = reader.finish();
  std::string why;
  if (errors.empty() && !c->validate(&why)) errors.push_back(source + ": " + why);
  if (errors.empty()) return true;
  if (err) {
    err->clear();
    for (const auto& e : errors) *err += (err->empty() ? "" : "\n") + e;
  }
  return false;
}

/// Formats a double so that parsing it back gives the same value (shortest round trip).
std::string formatConfigDouble(double v);

/// Strict integer parsing shared by the readers: all of `s`, no wrap; false on junk.
bool parseConfigInt(const std::string& s, long long* out);

}  // namespace vegetation_nav
