#pragma once
/// @file dynamic_reconfigure for the few values a user tunes at run time
/// (cfg/<Nodelet>Reconfigure.cfg, docs/ros.md), under the project's parameter policy
/// (ros/params.hpp) rather than dynamic_reconfigure's own server, which clamps an
/// out-of-bounds request silently. A request is applied to a copy of the nodelet's Config
/// through the Config's own field list (bounds, types) and validate(); a value out of bounds,
/// an unknown name or an invalid combination is refused with an error naming it, and the old
/// values stay (the reply and ~parameter_updates carry them). The nodelet's `apply` may refuse
/// too (e.g. a table that cannot be rebuilt).
///
///   ReconfigureServer<RemissionClassifierReconfigureConfig, RemissionClassifierNodeletConfig> rc_;
///   rc_.start(pnh, "RemissionClassifier", config,
///             [this](const RemissionClassifierNodeletConfig& c, std::string* why) { ...; return true; });
///
/// Service and topics are dynamic_reconfigure's (~set_parameters, ~parameter_descriptions,
/// ~parameter_updates), so rqt_reconfigure and `dynparam` work unchanged. Requests are
/// handled one at a time (a mutex of the server's own; `apply` takes the nodelet's locks).
#include <dynamic_reconfigure/Config.h>
#include <dynamic_reconfigure/ConfigDescription.h>
#include <dynamic_reconfigure/Reconfigure.h>
#include <ros/node_handle.h>
#include <ros/console.h>

#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "vegetation_nav/core/io/config_fields.hpp"

namespace vegetation_nav {

/// name -> value text of every entry of a dynamic_reconfigure message (doubles in the
/// shortest round-trip form, bools true/false), in the form KeyValueConfigReader reads.
std::vector<std::pair<std::string, std::string>> reconfigureValues(
    const dynamic_reconfigure::Config& msg);

/// Sets every entry of *msg to the same-named field's value in `fields` (ConfigDescriber rows).
/// False + *err naming the entry when no field has its name or its type does not match.
bool fillReconfigure(const std::vector<ConfigFieldInfo>& fields, dynamic_reconfigure::Config* msg,
                     std::string* err);

/// `request` applied over `current`: the Config's bounds and types, unknown names, then
/// validate(). *out = the new Config on success; false + *err (every problem, "; "-separated)
/// otherwise, *out untouched.
template <class Config>
bool applyReconfigure(const dynamic_reconfigure::Config& request, const Config& current,
                      Config* out, std::string* err) {
  Config c = current;
  std::string why;
  if (!applyConfigValues(reconfigureValues(request), "dynamic_reconfigure", &c, &why)) {
    for (char& ch : why)
      if (ch == '\n') ch = ';';
    if (err) *err = why;
    return false;
  }
  *out = c;
  return true;
}

/// The dynamic_reconfigure message of `DrConfig` with the values of `config`.
template <class DrConfig, class Config>
bool reconfigureMessage(const Config& config, dynamic_reconfigure::Config* msg, std::string* err) {
  Config copy = config;  // visit() takes a non-const Config
  ConfigDescriber d;
  copy.visit(d);
  DrConfig::__getDefault__().__toMessage__(*msg);
  return fillReconfigure(d.rows(), msg, err);
}

template <class DrConfig, class Config>
class ReconfigureServer {
 public:
  /// Commits an accepted Config (all of it; only the reconfigurable fields differ from the
  /// previous one). False + *why refuses it: the previous values stay.
  using Apply = std::function<bool(const Config&, std::string* why)>;

  /// Serves on `pnh` (the nodelet's private handle), starting from `current` (already read
  /// and validated). `name` prefixes the log lines. False + *err if `current` does not fit
  /// the .cfg (a programming error the tests catch).
  bool start(ros::NodeHandle pnh, const std::string& name, const Config& current, Apply apply,
             std::string* err) {
    std::lock_guard<std::mutex> lock(mutex_);
    name_ = name;
    config_ = current;
    apply_ = std::move(apply);
    if (!reconfigureMessage<DrConfig>(config_, &msg_, err)) return false;
    descr_pub_ = pnh.advertise<dynamic_reconfigure::ConfigDescription>("parameter_descriptions", 1, true);
    descr_pub_.publish(DrConfig::__getDescriptionMessage__());
    update_pub_ = pnh.advertise<dynamic_reconfigure::Config>("parameter_updates", 1, true);
    pnh_ = pnh;
    publishLocked();
    service_ = pnh.advertiseService("set_parameters", &ReconfigureServer::onSet, this);
    return true;
  }

  uint64_t accepted() const { return accepted_; }
  uint64_t refused() const { return refused_; }

 private:
  bool onSet(dynamic_reconfigure::Reconfigure::Request& req,
             dynamic_reconfigure::Reconfigure::Response& rsp) {
    std::lock_guard<std::mutex> lock(mutex_);
    // The current values first, the request's after them: the request's win, and a request
    // naming only some parameters keeps the others.
    dynamic_reconfigure::Config merged = msg_;
    merged.bools.insert(merged.bools.end(), req.config.bools.begin(), req.config.bools.end());
    merged.ints.insert(merged.ints.end(), req.config.ints.begin(), req.config.ints.end());
    merged.strs.insert(merged.strs.end(), req.config.strs.begin(), req.config.strs.end());
    merged.doubles.insert(merged.doubles.end(), req.config.doubles.begin(), req.config.doubles.end());
    Config next;
    std::string why;
    dynamic_reconfigure::Config next_msg;
    const bool ok = applyReconfigure(merged, config_, &next, &why) &&
                    reconfigureMessage<DrConfig>(next, &next_msg, &why) && apply_(next, &why);
    if (ok) {
      ++accepted_;
      config_ = next;
      msg_ = next_msg;
      ROS_INFO("%s: dynamic_reconfigure: applied %s", name_.c_str(), describe(msg_).c_str());
    } else {
      ++refused_;
      ROS_ERROR("%s: dynamic_reconfigure request refused, keeping %s: %s", name_.c_str(),
                describe(msg_).c_str(), why.c_str());
    }
    publishLocked();
    rsp.config = msg_;
    return true;  // a refusal is a reply with the old values, not a failed service call
  }

  void publishLocked() {
    DrConfig dr = DrConfig::__getDefault__();
    dr.__fromMessage__(msg_);
    dr.__toServer__(pnh_);  // `dynparam get` and rosparam agree with the running values
    update_pub_.publish(msg_);
  }

  static std::string describe(const dynamic_reconfigure::Config& msg) {
    std::string s;
    for (const auto& kv : reconfigureValues(msg)) s += (s.empty() ? "" : ", ") + kv.first + " " + kv.second;
    return s;
  }

  std::mutex mutex_;
  std::string name_;
  Config config_;
  Apply apply_;
  dynamic_reconfigure::Config msg_;  ///< config_'s reconfigurable values
  ros::NodeHandle pnh_;
  ros::Publisher descr_pub_, update_pub_;
  ros::ServiceServer service_;
  std::atomic<uint64_t> accepted_{0}, refused_{0};
};

}  // namespace vegetation_nav
