#include "vegetation_nav/ros/reconfigure.hpp"

#include "vegetation_nav/core/io/key_value_file.hpp"

namespace vegetation_nav {

std::vector<std::pair<std::string, std::string>> reconfigureValues(
    const dynamic_reconfigure::Config& msg) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& b : msg.bools) out.emplace_back(b.name, b.value ? "true" : "false");
  for (const auto& i : msg.ints) out.emplace_back(i.name, std::to_string(i.value));
  for (const auto& s : msg.strs) out.emplace_back(s.name, s.value);
  for (const auto& d : msg.doubles) out.emplace_back(d.name, formatConfigDouble(d.value));
  return out;
}

bool fillReconfigure(const std::vector<ConfigFieldInfo>& fields, dynamic_reconfigure::Config* msg,
                     std::string* err) {
  auto find = [&](const std::string& name, const char* type) -> const ConfigFieldInfo* {
    for (const auto& f : fields)
      if (f.name == name) {
        if (f.type == type) return &f;
        if (err) *err = "'" + name + "' is a " + f.type + " in the Config, a " + type + " in the .cfg";
        return nullptr;
      }
    if (err) *err = "the .cfg's '" + name + "' is not a field of the Config";
    return nullptr;
  };
  for (auto& b : msg->bools) {
    const ConfigFieldInfo* f = find(b.name, "bool");
    if (!f) return false;
    b.value = f->value == "true";
  }
  for (auto& i : msg->ints) {
    const ConfigFieldInfo* f = find(i.name, "int");
    long long v = 0;
    if (!f || !parseConfigInt(f->value, &v) || v < INT32_MIN || v > INT32_MAX) {
      if (f && err) *err = "'" + i.name + "': " + f->value + " does not fit a .cfg int";
      return false;
    }
    i.value = static_cast<int32_t>(v);
  }
  for (auto& s : msg->strs) {
    const ConfigFieldInfo* f = find(s.name, "string");
    if (!f) return false;
    s.value = f->value;
  }
  for (auto& d : msg->doubles) {
    const ConfigFieldInfo* f = find(d.name, "double");
    if (!f || !parseFiniteDouble(f->value, &d.value)) {
      if (f && err) *err = "'" + d.name + "': '" + f->value + "' is not a number";
      return false;
    }
  }
  return true;
}

}  // namespace vegetation_nav
