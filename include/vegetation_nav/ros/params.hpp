#pragma once
/// @file The one way nodelets read their private parameters: a core Config's own field list
/// (Config::visit, core/io/config_fields.hpp) read from the parameter server with one policy.
///   - absent: the field keeps the core's default;
///   - wrong type (a string for a number, 1.5 for an integer, 1 for a bool), out of range, not
///     among the choices, or a negative count: an error naming the parameter and the value,
///     and that field keeps its default — the others keep the values they were given;
///   - then Config::validate() checks the combination.
/// On any error the caller gets false and every problem; nodelets then refuse to run (ERROR on
/// rosout and in /diagnostics) rather than silently run with defaults.
#include <ros/node_handle.h>
#include <xmlrpcpp/XmlRpcValue.h>

#include <functional>
#include <string>
#include <vector>

#include "vegetation_nav/core/io/config_fields.hpp"

namespace vegetation_nav {

class RosParamReader : public ConfigVisitor {
 public:
  /// `get(name, &value)`: true if the parameter exists (NodeHandle::getParam, or a map in tests).
  using Getter = std::function<bool(const std::string&, XmlRpc::XmlRpcValue*)>;
  RosParamReader(Getter get, std::string ns);
  explicit RosParamReader(const ros::NodeHandle& nh);

  void field(const std::string& name, double* value, double min, double max,
             const char* doc) override;
  void field(const std::string& name, int* value, int min, int max, const char* doc) override;
  void field(const std::string& name, std::size_t* value, std::size_t min, std::size_t max,
             const char* doc) override;
  void field(const std::string& name, bool* value, const char* doc) override;
  void field(const std::string& name, std::string* value, const std::vector<std::string>& choices,
             const char* doc) override;
  const std::vector<std::string>& errors() const { return errors_; }

 private:
  bool get(const std::string& full, XmlRpc::XmlRpcValue* v) const { return get_(full, v); }
  bool integer(const std::string& full, const XmlRpc::XmlRpcValue& v, long long* out);
  void error(const std::string& full, const std::string& what);
  Getter get_;
  std::string ns_;
  std::vector<std::string> errors_;
};

/// Reads and validates *config from `reader`. False + *err (one problem per line) on error.
template <class Config>
bool readParams(RosParamReader& reader, Config* config, std::string* err) {
  config->visit(reader);
  std::vector<std::string> errors = reader.errors();
  std::string why;
  if (errors.empty() && !config->validate(&why)) errors.push_back("invalid combination: " + why);
  if (errors.empty()) return true;
  if (err) {
    err->clear();
    for (const auto& e : errors) *err += (err->empty() ? "" : "; ") + e;
  }
  return false;
}

/// Reads *config from the private parameters of `pnh` (see the policy above).
template <class Config>
bool readParams(const ros::NodeHandle& pnh, Config* config, std::string* err) {
  RosParamReader reader(pnh);
  return readParams(reader, config, err);
}

}  // namespace vegetation_nav
