// vegetation_nav/VegetationMap: classified sweeps (PointCloud2 with p_vegetation) + tf -> the
// ROS-free VegetationMap (docs/map.md): grids vegetation / elevation / cost (OccupancyGrid,
// latched, throttled), surfaces (PointCloud2 of the patches near the last sweep), markers
// (cubes blue -> green). Services ~save, ~reset; ~map_file is loaded at start and autosaved
// every ~autosave_period s and at shutdown. Saving runs on a worker thread. The vegetation
// clamps are reconfigurable (cfg/VegetationMapReconfigure.cfg); the map is kept.
#include <nodelet/nodelet.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <atomic>
#include <memory>
#include <mutex>
#include <pluginlib/class_list_macros.hpp>

#include "vegetation_nav/ros/nodelet_diagnostics.hpp"
#include "vegetation_nav/VegetationMapReconfigureConfig.h"
#include "vegetation_nav/core/map/map_saver.hpp"
#include "vegetation_nav/ros/map_diagnostics.hpp"
#include "vegetation_nav/ros/map_publishers.hpp"
#include "vegetation_nav/ros/nodelet_configs.hpp"
#include "vegetation_nav/ros/params.hpp"
#include "vegetation_nav/ros/reconfigure.hpp"
#include "vegetation_nav/ros/seq_gap_counter.hpp"
#include "vegetation_nav/ros/sweep_conversions.hpp"
#include "vegetation_nav/ros/tf_wait_queue.hpp"

namespace vegetation_nav {

class VegetationMapNodelet : public nodelet::Nodelet {
 public:
  ~VegetationMapNodelet() override {
    sub_.shutdown();  // no lock: unsubscribing waits for a running callback
    autosave_timer_.stop();
    publish_timer_.stop();
    drain_timer_.stop();
    std::string message;
    if (saver_ && !config_.map_file.empty() && !saver_->shutdown(&message))
      NODELET_ERROR("VegetationMap: final save: %s", message.c_str());
  }

 private:
  using CloudPtr = sensor_msgs::PointCloud2ConstPtr;

  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    // Diagnostics start once every member their task reads exists: the sim clock's first
    // jump fires a ROS timer at once, on another callback thread, while onInit still runs.
    auto start_diagnostics = [&] {
      diag_.start(nh, pnh, getName(), "vegetation_map",
                  [this](diagnostic_updater::DiagnosticStatusWrapper& s) { diagnose(s); });
    };
    if (!readParams(pnh, &config_, &error_)) {
      NODELET_ERROR("VegetationMap: not started, invalid parameters: %s", error_.c_str());
      start_diagnostics();
      return;
    }
    map_ = std::make_unique<VegetationMap>(config_.map);
    if (!config_.map_file.empty()) {
      std::string message;
      const ResumeResult r = resumeMap(map_.get(), config_.map_file, &message);
      if (r == ResumeResult::Resumed || r == ResumeResult::NoFile)
        NODELET_INFO("VegetationMap: %s", message.c_str());
      else
        NODELET_ERROR("VegetationMap: %s", message.c_str());
    }
    // Nothing to publish before the first sweep: a 0 x 0 grid would only confuse the planner
    // and rviz. A resumed map is published at once.
    changed_ = map_->tree().size() > 0;
    saver_ = std::make_unique<MapSaver>(map_.get(), &map_mutex_, config_.map_file, getName());
    tf_ = std::make_unique<tf2_ros::Buffer>(ros::Duration(30.0));
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_, nh);
    TfWaitQueueConfig qc;
    qc.target_frame = config_.map.frame_id;
    qc.wait_s = config_.tf_wait_s;
    queue_ = std::make_unique<TfWaitQueue<CloudPtr>>(tf_.get(), qc);
    pubs_ = std::make_unique<MapPublishers>(nh, config_);
    save_srv_ = pnh.advertiseService("save", &VegetationMapNodelet::onSave, this);
    reset_srv_ = pnh.advertiseService("reset", &VegetationMapNodelet::onReset, this);
    sub_ = nh.subscribe("classified", 5, &VegetationMapNodelet::callback, this);
    drain_timer_ = nh.createWallTimer(ros::WallDuration(0.1), [this](const ros::WallTimerEvent&) { drain(); });
    publish_timer_ = nh.createWallTimer(ros::WallDuration(config_.publish_period_s),
                                        [this](const ros::WallTimerEvent&) { publish(); });
    if (config_.autosave_period_s > 0 && !config_.map_file.empty())
      autosave_timer_ = nh.createWallTimer(ros::WallDuration(config_.autosave_period_s),
                                           [this](const ros::WallTimerEvent&) { saver_->requestAutosave(); });
    VegetationMapNodeletConfig tunable = config_;
    tunable.map = map_->config();  // a resumed file's clamps, not the parameters'
    std::string why;
    auto apply = [this](const VegetationMapNodeletConfig& next, std::string* w) {
      std::lock_guard<std::mutex> lock(map_mutex_);
      return map_->setVegetationClamp(next.map.vegetation_clamp_min, next.map.vegetation_clamp_max, w);
    };
    if (!reconfigure_.start(getMTPrivateNodeHandle(), getName(), tunable, apply, &why))
      NODELET_ERROR("VegetationMap: no dynamic_reconfigure: %s", why.c_str());
    start_diagnostics();
    NODELET_INFO("VegetationMap: frame '%s', %.2f m voxels, prior %.2f, ray casting %s, map file '%s'%s",
                 config_.map.frame_id.c_str(), config_.map.resolution_m, config_.map.prior,
                 config_.map.ray_casting ? "on" : "off", config_.map_file.c_str(),
                 config_.autosave_period_s > 0 && !config_.map_file.empty() ? " (autosaved)" : "");
  }

  void callback(const CloudPtr& msg) {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    missed_.add(msg->header.seq);
    if (queue_->push(msg, msg->header.frame_id, msg->header.stamp) ==
        TfWaitQueue<CloudPtr>::Push::TimeJump) {
      NODELET_WARN("VegetationMap: time went backwards (bag loop?): tf buffer cleared, map kept");
      tf_->clear();
    }
    drainLocked();
  }

  void drain() {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    drainLocked();
  }

  void drainLocked() {
    const uint64_t dropped = queue_->stats().dropped();
    queue_->drain([this](const CloudPtr& msg, const std::string& frame, const ros::Time& stamp, bool) {
      insert(*msg, frame, stamp);
    });
    if (queue_->stats().dropped() > dropped)
      NODELET_WARN_THROTTLE(5.0, "VegetationMap: sweep dropped for tf (%lu so far): %s",
                            static_cast<unsigned long>(queue_->stats().dropped()),
                            queue_->lastError().c_str());
  }

  void insert(const sensor_msgs::PointCloud2& msg, const std::string& frame, const ros::Time& stamp) {
    std::string why;
    Eigen::Isometry3d map_T_sweep;
    if (!fromMsg(msg, &sweep_, &why) || !readFloatField(msg, "p_vegetation", &p_, &why) ||
        !lookupIsometry(*tf_, config_.map.frame_id, frame, stamp, &map_T_sweep, &why)) {
      ++clouds_rejected_;
      NODELET_WARN_THROTTLE(5.0, "VegetationMap: classified cloud rejected (%lu so far): %s",
                            static_cast<unsigned long>(clouds_rejected_.load()), why.c_str());
      return;
    }
    std::lock_guard<std::mutex> lock(map_mutex_);
    const VegetationMapStats before = map_->stats();
    if (!map_->insertSweep(sweep_, p_, map_T_sweep, &why))
      NODELET_WARN_THROTTLE(5.0, "VegetationMap: sweep refused: %s", why.c_str());
    map_->updateLayers();
    const VegetationMapStats& after = map_->stats();
    if (after.points_bad_probability > before.points_bad_probability)
      NODELET_WARN_THROTTLE(5.0, "VegetationMap: %lu points with p_vegetation NaN or outside [0, 1] skipped",
                            static_cast<unsigned long>(after.points_bad_probability));
    last_position_ = map_T_sweep.translation();
    changed_ = true;
    saver_->markChanged();
  }

  /// Snapshots under the lock (so a grid is never half updated), builds messages outside.
  void publish() {
    MapLayers layers;
    std::vector<SurfacePatch> patches;
    const ros::WallTime now = ros::WallTime::now();
    const bool markers = pubs_->wantsMarkers(now);
    {
      std::lock_guard<std::mutex> lock(map_mutex_);
      if (!changed_) return;
      changed_ = false;
      layers = map_->layers();
      if (pubs_->wantsSurfaces()) {
        const double r = config_.surfaces_radius_m;
        map_->extractSurfaces(last_position_.x() - r, last_position_.y() - r, last_position_.x() + r,
                              last_position_.y() + r, &patches);
      }
    }
    pubs_->publish(layers, patches, markers, ros::Time::now(), now);
  }

  bool onSave(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    if (config_.map_file.empty()) {
      res.success = false;
      res.message = "parameter ~map_file is not set";
      return true;
    }
    res.success = saver_->saveAndWait(&res.message);  // written by the saver's worker thread
    return true;
  }

  bool onReset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    std::lock_guard<std::mutex> lock(map_mutex_);
    map_->reset();
    changed_ = true;
    saver_->markChanged();
    res.success = true;
    res.message = "map cleared";
    NODELET_INFO("VegetationMap: reset");
    return true;
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat);

  VegetationMapNodeletConfig config_;
  std::string error_;
  std::mutex queue_mutex_, map_mutex_;
  std::unique_ptr<VegetationMap> map_;
  std::unique_ptr<MapSaver> saver_;
  std::unique_ptr<tf2_ros::Buffer> tf_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  std::unique_ptr<TfWaitQueue<CloudPtr>> queue_;
  ros::Subscriber sub_;
  std::unique_ptr<MapPublishers> pubs_;
  ros::ServiceServer save_srv_, reset_srv_;
  ros::WallTimer drain_timer_, publish_timer_, autosave_timer_;
  NodeletDiagnostics diag_;
  Sweep sweep_;
  std::vector<float> p_;
  Eigen::Vector3d last_position_ = Eigen::Vector3d::Zero();
  bool changed_ = false;
  std::atomic<uint64_t> clouds_rejected_{0};
  SeqGapCounter missed_;  ///< classified clouds lost before the callback (a full queue)
  ReconfigureServer<VegetationMapReconfigureConfig, VegetationMapNodeletConfig> reconfigure_;
};

void VegetationMapNodelet::diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
  if (!error_.empty()) {
    stat.summaryf(diagnostic_msgs::DiagnosticStatus::ERROR, "not running: %s", error_.c_str());
    return;
  }
  VegetationMapStats s;
  std::size_t nodes;
  {
    std::lock_guard<std::mutex> lock(map_mutex_);
    s = map_->stats();
    nodes = map_->tree().size();
  }
  TfWaitQueueStats q;
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    q = queue_->stats();
  }
  addMapDiagnostics(s, nodes, q, clouds_rejected_.load(), saver_->status(), config_.map_file,
                    ros::WallTime::now().toSec(), &stat);
  stat.add("sweeps_missed", missed_.missed());
}

}  // namespace vegetation_nav

PLUGINLIB_EXPORT_CLASS(vegetation_nav::VegetationMapNodelet, nodelet::Nodelet)
