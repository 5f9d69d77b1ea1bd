#include "vegetation_nav/ros/params.hpp"

#include <cmath>

namespace vegetation_nav {
namespace {

const char* typeName(const XmlRpc::XmlRpcValue& v) {
  switch (v.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean: return "a bool";
    case XmlRpc::XmlRpcValue::TypeInt: return "an int";
    case XmlRpc::XmlRpcValue::TypeDouble: return "a double";
    case XmlRpc::XmlRpcValue::TypeString: return "a string";
    case XmlRpc::XmlRpcValue::TypeArray: return "a list";
    case XmlRpc::XmlRpcValue::TypeStruct: return "a dictionary";
    default: return "an unsupported value";
  }
}

std::string show(XmlRpc::XmlRpcValue v) {
  if (v.getType() == XmlRpc::XmlRpcValue::TypeString) return "'" + static_cast<std::string>(v) + "'";
  if (v.getType() == XmlRpc::XmlRpcValue::TypeDouble) return formatConfigDouble(double(v));
  if (v.getType() == XmlRpc::XmlRpcValue::TypeInt) return std::to_string(int(v));
  if (v.getType() == XmlRpc::XmlRpcValue::TypeBoolean) return bool(v) ? "true" : "false";
  return typeName(v);
}

}  // namespace

RosParamReader::RosParamReader(Getter get, std::string ns) : get_(std::move(get)), ns_(std::move(ns)) {}

RosParamReader::RosParamReader(const ros::NodeHandle& nh)
    : get_([nh](const std::string& name, XmlRpc::XmlRpcValue* v) { return nh.getParam(name, *v); }),
      ns_(nh.getNamespace()) {}

void RosParamReader::error(const std::string& full, const std::string& what) {
  errors_.push_back("parameter " + ns_ + "/" + full + ": " + what);
}

bool RosParamReader::integer(const std::string& full, const XmlRpc::XmlRpcValue& cv,
                             long long* out) {
  XmlRpc::XmlRpcValue v = cv;
  if (v.getType() == XmlRpc::XmlRpcValue::TypeInt) {
    *out = int(v);
    return true;
  }
  if (v.getType() == XmlRpc::XmlRpcValue::TypeDouble) {
    const double d = v;
    // 75.0 is an integer written as a double; 75.5 is not rounded silently.
    if (std::isfinite(d) && d == std::floor(d) && std::fabs(d) < 9e15) {
      *out = static_cast<long long>(d);
      return true;
    }
  }
  error(full, show(v) + " is not an integer");
  return false;
}

void RosParamReader::field(const std::string& name, double* value, double min, double max,
                           const char*) {
  const std::string full = fullName(name);
  XmlRpc::XmlRpcValue v;
  if (!get(full, &v)) return;
  double d = 0.0;
  if (v.getType() == XmlRpc::XmlRpcValue::TypeDouble)
    d = v;
  else if (v.getType() == XmlRpc::XmlRpcValue::TypeInt)
    d = int(v);
  else
    return error(full, std::string("expected a number, got ") + typeName(v) + " " + show(v));
  if (!std::isfinite(d)) return error(full, show(v) + " is not finite");
  if (d < min || d > max)
    return error(full, show(v) + " is outside [" + formatConfigDouble(min) + ", " +
                           formatConfigDouble(max) + "]");
  *value = d;
}

void RosParamReader::field(const std::string& name, int* value, int min, int max, const char*) {
  const std::string full = fullName(name);
  XmlRpc::XmlRpcValue v;
  if (!get(full, &v)) return;
  long long n = 0;
  if (!integer(full, v, &n)) return;
  if (n < min || n > max)
    return error(full, show(v) + " is outside [" + std::to_string(min) + ", " +
                           std::to_string(max) + "]");
  *value = static_cast<int>(n);
}

void RosParamReader::field(const std::string& name, std::size_t* value, std::size_t min,
                           std::size_t max, const char*) {
  const std::string full = fullName(name);
  XmlRpc::XmlRpcValue v;
  if (!get(full, &v)) return;
  long long n = 0;
  if (!integer(full, v, &n)) return;
  if (n < 0 || static_cast<unsigned long long>(n) < min || static_cast<unsigned long long>(n) > max)
    return error(full, show(v) + " is outside [" + std::to_string(min) + ", " +
                           std::to_string(max) + "]");
  *value = static_cast<std::size_t>(n);
}

void RosParamReader::field(const std::string& name, bool* value, const char*) {
  const std::string full = fullName(name);
  XmlRpc::XmlRpcValue v;
  if (!get(full, &v)) return;
  if (v.getType() != XmlRpc::XmlRpcValue::TypeBoolean)
    return error(full, std::string("expected true or false, got ") + typeName(v) + " " + show(v));
  *value = v;
}

void RosParamReader::field(const std::string& name, std::string* value,
                           const std::vector<std::string>& choices, const char*) {
  const std::string full = fullName(name);
  XmlRpc::XmlRpcValue v;
  if (!get(full, &v)) return;
  if (v.getType() != XmlRpc::XmlRpcValue::TypeString)
    return error(full, std::string("expected a string, got ") + typeName(v) + " " + show(v));
  const std::string s = v;
  bool ok = choices.empty();
  for (const auto& c : choices) ok = ok || s == c;
  if (!ok) {
    std::string list;
    for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
    return error(full, "'" + s + "' is not one of " +
                           (list.empty() ? std::string("(a non-empty string)") : list));
  }
  *value = s;
}

}  // namespace vegetation_nav
