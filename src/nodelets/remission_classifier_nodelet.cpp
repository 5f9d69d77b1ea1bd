// vegetation_nav/RemissionClassifier: sweep (PointCloud2) -> classified (the same cloud plus a
// FLOAT32 `p_vegetation` field). The model (<~model>.model / .meta, written by
// train_remission) is loaded once at init; a bad model is reported and the nodelet stays up
// without publishing. max_range is reconfigurable (cfg/RemissionClassifierReconfigure.cfg):
// the model is reloaded and its table rebuilt off the sweep callback, then swapped in. The
// work is in the ROS-free RemissionClassifier.
#include <nodelet/nodelet.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>

#include <boost/make_shared.hpp>
#include <cstdio>
#include <memory>
#include <mutex>
#include <pluginlib/class_list_macros.hpp>
#include <string>
#include <vector>

#include "vegetation_nav/ros/nodelet_diagnostics.hpp"
#include "vegetation_nav/RemissionClassifierReconfigureConfig.h"
#include "vegetation_nav/core/remission/remission_classifier.hpp"
#include "vegetation_nav/ros/nodelet_configs.hpp"
#include "vegetation_nav/ros/params.hpp"
#include "vegetation_nav/ros/reconfigure.hpp"
#include "vegetation_nav/ros/seq_gap_counter.hpp"
#include "vegetation_nav/ros/sweep_conversions.hpp"

namespace vegetation_nav {

class RemissionClassifierNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    RemissionClassifierNodeletConfig config;
    std::string why;
    const bool params_ok = readParams(pnh, &config, &why);
    if (!params_ok) {
      // No silent defaults: a misconfigured classifier publishes nothing and says why.
      model_error_ = "invalid parameters: " + why;
      config = RemissionClassifierNodeletConfig();
    }
    const RemissionClassifierConfig& c = config.classifier;
    lazy_ = config.lazy;
    model_ = config.model;
    classifier_ = std::make_unique<RemissionClassifier>(c);
    if (model_error_.empty() && model_.empty())
      model_error_ = "parameter ~model (path prefix of <prefix>.model/.meta) is not set";
    else if (model_error_.empty() && !classifier_->load(model_, &why))
      model_error_ = why;
    loaded_ = model_error_.empty();
    if (!model_error_.empty()) {
      NODELET_ERROR("RemissionClassifier: no model, nothing will be published: %s",
                    model_error_.c_str());
    } else {
      const auto& md = classifier_->metadata();
      auto get = [&](const char* k) {
        auto it = md.find(k);
        return it == md.end() ? std::string("?") : it->second;
      };
      const RemissionCoverage& cov = classifier_->coverage();
      char coverage[96];
      if (cov.empty())
        std::snprintf(coverage, sizeof(coverage), "no training-coverage mask%s",
                      c.use_coverage ? "" : " (use_coverage: false)");
      else
        std::snprintf(coverage, sizeof(coverage), "training coverage %dx%dx%d (%.1f %% of bins)",
                      cov.bins[0], cov.bins[1], cov.bins[2], 100.0 * cov.occupiedShare());
      NODELET_INFO(
          "RemissionClassifier: model %s (sensor %s, mounting %s, %zu support vectors, "
          "CV accuracy %.4f), %s, max_range %.2f m, %s",
          model_.c_str(), get("sensor").c_str(), get("mounting").c_str(),
          classifier_->svm()->supportVectors(), classifier_->svm()->cvAccuracy(),
          c.use_lut ? "lookup table" : "exact libsvm", c.max_range, coverage);
    }

    diag_.start(nh, pnh, getName(), "remission_classifier",
                [this](diagnostic_updater::DiagnosticStatusWrapper& s) { diagnose(s); });
    auto connect = [this](const ros::SingleSubscriberPublisher&) { updateSubscription(); };
    pub_ = nh.advertise<sensor_msgs::PointCloud2>("classified", 2, connect, connect);
    updateSubscription();
    if (!params_ok) return;  // nothing valid to tune
    auto apply = [this](const RemissionClassifierNodeletConfig& next, std::string* w) {
      return reconfigure(next, w);
    };
    // The multi-threaded queue: a table rebuild must not hold up this nodelet's sweeps.
    if (!reconfigure_.start(getMTPrivateNodeHandle(), getName(), config, apply, &why))
      NODELET_ERROR("RemissionClassifier: no dynamic_reconfigure: %s", why.c_str());
  }

  /// dynamic_reconfigure (service thread): the new classifier (model + table) is built
  /// outside the lock, so sweeps keep being classified with the old one meanwhile.
  bool reconfigure(const RemissionClassifierNodeletConfig& next, std::string* why) {
    auto classifier = std::make_unique<RemissionClassifier>(next.classifier);
    if (loaded_ && !classifier->load(model_, why)) return false;
    std::lock_guard<std::mutex> lock(mutex_);
    classifier_.swap(classifier);
    return true;
  }

  /// Lazy: listen to sweeps only while somebody listens to the output (and a model exists).
  void updateSubscription() {
    std::lock_guard<std::mutex> lock(mutex_);
    const bool want = model_error_.empty() && (!lazy_ || pub_.getNumSubscribers() > 0);
    if (want && !sub_) {
      sub_ = getNodeHandle().subscribe("sweep", 2, &RemissionClassifierNodelet::callback, this);
    } else if (!want && sub_) {
      sub_.shutdown();
      missed_.restart();
    }
  }

  void callback(const sensor_msgs::PointCloud2ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++received_;
    missed_.add(msg->header.seq);
    std::string why;
    if (!fromMsg(*msg, &sweep_, &why)) {
      ++rejected_;
      NODELET_WARN_THROTTLE(5.0, "RemissionClassifier: sweep rejected (%lu so far): %s",
                            static_cast<unsigned long>(rejected_), why.c_str());
      return;
    }
    classifier_->classify(sweep_, &p_, &stats_);
    // One new message: the input's bytes and p_vegetation are written in one pass.
    auto out = boost::make_shared<sensor_msgs::PointCloud2>();
    if (!appendFloatFields(*msg, {ExtraFloatField{"p_vegetation", &p_}}, out.get(), &why)) {
      ++rejected_;
      NODELET_WARN_THROTTLE(5.0, "RemissionClassifier: cannot append p_vegetation: %s",
                            why.c_str());
      return;
    }
    out->header.seq = uint32_t(++published_);  // the map counts gaps in its own input
    pub_.publish(sensor_msgs::PointCloud2ConstPtr(std::move(out)));  // never touched again
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!model_error_.empty()) {
      stat.summaryf(diagnostic_msgs::DiagnosticStatus::ERROR, "not running: %s", model_error_.c_str());
    } else if (rejected_ > last_rejected_) {
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN,
                   "malformed sweeps since the last report");
    } else if (!sub_) {
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "idle (no subscriber to classified)");
    } else {
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "ok");
    }
    last_rejected_ = rejected_;
    stat.add("model", model_);
    stat.add("max_range", classifier_->config().max_range);
    stat.add("reconfigure_refused", reconfigure_.refused());
    stat.add("sweeps_received", received_);
    stat.add("sweeps_missed", missed_.missed());
    stat.add("sweeps_rejected", rejected_);
    stat.add("sweeps_published", published_);
    stat.add("points", stats_.points);
    stat.add("points_classified", stats_.classified);
    stat.add("points_vegetation", stats_.vegetation);
    stat.add("points_invalid", stats_.invalid);
    stat.add("points_beyond_range", stats_.beyond_range);
    stat.add("points_outside_feature_box", stats_.outside_box);
    stat.add("points_outside_training_coverage", stats_.uncovered);
  }

  std::mutex mutex_;
  std::unique_ptr<RemissionClassifier> classifier_;
  std::string model_, model_error_;
  bool lazy_ = true, loaded_ = false;
  ReconfigureServer<RemissionClassifierReconfigureConfig, RemissionClassifierNodeletConfig> reconfigure_;
  ros::Subscriber sub_;
  ros::Publisher pub_;
  NodeletDiagnostics diag_;
  Sweep sweep_;
  std::vector<float> p_;
  RemissionStats stats_;
  SeqGapCounter missed_;  ///< sweeps lost before the callback (a full queue)
  uint64_t received_ = 0, rejected_ = 0, published_ = 0, last_rejected_ = 0;
};

}  // namespace vegetation_nav

PLUGINLIB_EXPORT_CLASS(vegetation_nav::RemissionClassifierNodelet, nodelet::Nodelet)
