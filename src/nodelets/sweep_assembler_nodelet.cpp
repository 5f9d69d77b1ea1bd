// vegetation_nav/SweepAssembler: sensor_msgs/LaserScan + tf -> one organized PointCloud2 per
// sweep in the fixed frame (docs/sweep_assembler.md). The work is in the ROS-free ScanFrontEnd
// / SweepAssembler, reached through TfScanFrontEnd (the ordered tf wait queue) exactly as
// process_bag and label_bag reach it; this file only moves messages, tf and parameters.
#include <nodelet/nodelet.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/UInt64.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <atomic>
#include <boost/make_shared.hpp>
#include <memory>
#include <mutex>
#include <pluginlib/class_list_macros.hpp>

#include "vegetation_nav/ros/nodelet_diagnostics.hpp"
#include "vegetation_nav/ros/nodelet_configs.hpp"
#include "vegetation_nav/ros/params.hpp"
#include "vegetation_nav/ros/scan_diagnostics.hpp"
#include "vegetation_nav/ros/sweep_conversions.hpp"
#include "vegetation_nav/ros/tf_scan_front_end.hpp"

namespace vegetation_nav {

class SweepAssemblerNodelet : public nodelet::Nodelet {
 public:
  // No lock here: unsubscribing waits for a running callback, which may wait for mutex_.
  ~SweepAssemblerNodelet() override {
    scan_sub_.shutdown();
    joint_sub_.shutdown();
  }

 private:
  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    // Diagnostics start once every member their task reads exists: the sim clock's first
    // jump fires a ROS timer at once, on another callback thread, while onInit still runs.
    auto start_diagnostics = [&] {
      diag_.start(nh, pnh, getName(), "sweep_assembler",
                  [this](diagnostic_updater::DiagnosticStatusWrapper& s) { diagnose(s); });
    };
    if (!readParams(pnh, &config_, &config_error_)) {
      NODELET_ERROR("SweepAssembler: not started, invalid parameters: %s", config_error_.c_str());
      start_diagnostics();
      return;
    }
    tf_buffer_ = std::make_unique<tf2_ros::Buffer>(ros::Duration(config_.front.tf_cache_s));
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh);
    front_ = std::make_unique<TfScanFrontEnd>(config_.front, tf_buffer_.get());
    if (config_.debug_publish_ptr) debug_pub_ = pnh.advertise<std_msgs::UInt64>("debug/published_ptr", 100);
    auto connect = [this](const ros::SingleSubscriberPublisher&) { updateSubscription(); };
    sweep_pub_ = nh.advertise<sensor_msgs::PointCloud2>("sweep", 2, connect, connect);
    // tf may arrive after the last scan of a burst: release waiting scans without new ones.
    drain_timer_ = nh.createWallTimer(ros::WallDuration(0.05), [this](const ros::WallTimerEvent&) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (front_->waiting() > 0) front_->drain(publisher());
    });
    updateSubscription();
    start_diagnostics();
    NODELET_INFO("SweepAssembler: %s mode, fixed frame '%s', tilt from %s, %s subscription to '%s'",
                 config_.front.assembler.mode.c_str(), config_.front.assembler.fixed_frame.c_str(),
                 config_.front.tilt_source.c_str(), config_.lazy ? "lazy" : "eager",
                 nh.resolveName("scan").c_str());
  }

  /// Lazy subscription: listen to scans only while somebody listens to sweeps.
  void updateSubscription() {
    // Own mutex: (un)subscribing waits for running scan callbacks, which take mutex_.
    std::lock_guard<std::mutex> lock(sub_mutex_);
    const bool want = !config_.lazy || sweep_pub_.getNumSubscribers() > 0;
    if (want && !subscribed_) {
      ros::NodeHandle& nh = getNodeHandle();
      scan_sub_ = nh.subscribe("scan", 50, &SweepAssemblerNodelet::scanCallback, this);
      if (config_.front.tilt_source == "joint")
        joint_sub_ = nh.subscribe("joint_states", 100, &SweepAssemblerNodelet::jointCallback, this);
      subscribed_ = true;
    } else if (!want && subscribed_) {
      scan_sub_.shutdown();
      joint_sub_.shutdown();
      subscribed_ = false;
      std::lock_guard<std::mutex> lock(mutex_);
      front_->reset();
    }
  }

  TfScanFrontEnd::SweepOut publisher() {
    return [this](const Sweep& sweep) { publish(sweep); };
  }

  void scanCallback(const sensor_msgs::LaserScanConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    const SweepAssemblerStats before = front_->assemblerStats();
    const uint64_t dropped_before = front_->queueStats().dropped() + front_->lookupFailures();
    if (front_->addScan(msg, publisher())) {
      NODELET_WARN("SweepAssembler: time went backwards (bag loop?): tf buffer and the sweep in "
                   "progress cleared");
      tf_buffer_->clear();
      front_->drain(publisher());
    }
    const std::string report = scanProblemReport(before, front_->assemblerStats());
    if (!report.empty()) NODELET_WARN_THROTTLE(5.0, "SweepAssembler: %s", report.c_str());
    if (front_->queueStats().dropped() + front_->lookupFailures() > dropped_before)
      NODELET_WARN_THROTTLE(5.0, "SweepAssembler: scan dropped for tf (%lu so far): %s",
                            static_cast<unsigned long>(front_->queueStats().dropped() +
                                                       front_->lookupFailures()),
                            front_->lastError().c_str());
  }

  void jointCallback(const sensor_msgs::JointStateConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    front_->addJointState(*msg);
  }

  /// mutex_ held.
  void publish(const Sweep& sweep) {
    auto cloud = boost::make_shared<sensor_msgs::PointCloud2>();
    std::string why;
    if (!toMsg(sweep, cloud.get(), {}, &why)) {
      NODELET_ERROR_THROTTLE(5.0, "SweepAssembler: cannot convert sweep: %s", why.c_str());
      return;
    }
    const uint64_t address = reinterpret_cast<uintptr_t>(cloud.get());
    last_sweep_points_ = sweep.points.size();
    cloud->header.seq = ++sweep_seq_;  // consumers in this manager count gaps (SeqGapCounter)
    // Handed over: from here on the message belongs to the subscribers (zero copy).
    sweep_pub_.publish(sensor_msgs::PointCloud2ConstPtr(std::move(cloud)));
    if (config_.debug_publish_ptr) {
      auto m = boost::make_shared<std_msgs::UInt64>();
      m->data = address;
      debug_pub_.publish(m);
    }
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    if (!config_error_.empty()) {
      stat.summaryf(diagnostic_msgs::DiagnosticStatus::ERROR, "invalid parameters: %s",
                    config_error_.c_str());
      return;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    const uint64_t problems = scanProblems(*front_);
    if (problems > last_problems_)
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN,
                   "scans dropped since the last report (bad input or missing tf)");
    else if (!subscribed_)
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "idle (no subscriber to sweep)");
    else
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "ok");
    last_problems_ = problems;
    stat.add("mode", config_.front.assembler.mode);
    stat.add("fixed_frame", config_.front.assembler.fixed_frame);
    stat.add("tilt_source", config_.front.tilt_source);
    stat.add("subscribed", subscribed_.load());
    addScanDiagnostics(*front_, &stat);
    stat.add("last_sweep_points", last_sweep_points_);
  }

  SweepAssemblerNodeletConfig config_;
  std::string config_error_;
  std::mutex mutex_;      ///< front end, tf buffer resets
  std::mutex sub_mutex_;  ///< subscription state
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  std::unique_ptr<TfScanFrontEnd> front_;
  ros::Subscriber scan_sub_, joint_sub_;
  std::atomic<bool> subscribed_{false};
  ros::Publisher sweep_pub_, debug_pub_;
  NodeletDiagnostics diag_;
  ros::WallTimer drain_timer_;
  uint64_t last_problems_ = 0, last_sweep_points_ = 0;
  uint32_t sweep_seq_ = 0;
};

}  // namespace vegetation_nav

PLUGINLIB_EXPORT_CLASS(vegetation_nav::SweepAssemblerNodelet, nodelet::Nodelet)
