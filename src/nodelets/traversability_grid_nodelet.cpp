// vegetation_nav/TraversabilityGrid: sweep (PointCloud2, fixed frame) + tf (fixed -> base_link)
// -> the Hata-Wolf traversability grid: traversability (method 1) and traversability_relative
// (method 2) as nav_msgs/OccupancyGrid (100 * (1 - index)), terrain_classes (the MLP's classes,
// if ~model is set) and terrain_image (rgb8 in the paper's legend). The work is in the ROS-free
// TraversabilityGrid / TerrainMlp (docs/traversability.md); tf goes through the ordered wait queue.
// phi_m is reconfigurable (cfg/TraversabilityGridReconfigure.cfg); the cells are kept.
#include <nav_msgs/OccupancyGrid.h>
#include <nodelet/nodelet.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <atomic>
#include <boost/make_shared.hpp>
#include <memory>
#include <mutex>
#include <pluginlib/class_list_macros.hpp>

#include "vegetation_nav/ros/nodelet_diagnostics.hpp"
#include "vegetation_nav/TraversabilityGridReconfigureConfig.h"
#include "vegetation_nav/core/traversability/grid_layer.hpp"
#include "vegetation_nav/ros/conversions.hpp"
#include "vegetation_nav/ros/grid_conversions.hpp"
#include "vegetation_nav/ros/nodelet_configs.hpp"
#include "vegetation_nav/ros/params.hpp"
#include "vegetation_nav/ros/reconfigure.hpp"
#include "vegetation_nav/ros/sweep_conversions.hpp"
#include "vegetation_nav/ros/tf_wait_queue.hpp"

namespace vegetation_nav {

class TraversabilityGridNodelet : public nodelet::Nodelet {
 public:
  ~TraversabilityGridNodelet() override { sub_.shutdown(); }

 private:
  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    // Diagnostics start once every member their task reads exists: the sim clock's first
    // jump fires a ROS timer at once, on another callback thread, while onInit still runs.
    auto start_diagnostics = [&] {
      diag_.start(nh, pnh, getName(), "traversability_grid",
                  [this](diagnostic_updater::DiagnosticStatusWrapper& s) { diagnose(s); });
    };
    if (!readParams(pnh, &config_, &error_)) {
      NODELET_ERROR("TraversabilityGrid: not started, invalid parameters: %s", error_.c_str());
      start_diagnostics();
      return;
    }
    if (!config_.model.empty() && !mlp_.load(config_.model, &model_error_))
      NODELET_ERROR("TraversabilityGrid: %s; terrain_classes will not be published",
                    model_error_.c_str());
    grid_ = std::make_unique<TraversabilityGrid>(config_.grid);
    tf_buffer_ = std::make_unique<tf2_ros::Buffer>(ros::Duration(config_.tf_cache_s));
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh);
    TfWaitQueueConfig qc;
    qc.target_frame = config_.base_frame;
    qc.max_size = 10;
    qc.wait_s = config_.tf_wait_s;
    queue_ = std::make_unique<TfWaitQueue<sensor_msgs::PointCloud2ConstPtr>>(tf_buffer_.get(), qc);
    auto connect = [this](const ros::SingleSubscriberPublisher&) { updateSubscription(); };
    abs_pub_ = nh.advertise<nav_msgs::OccupancyGrid>("traversability", 1, connect, connect);
    rel_pub_ = nh.advertise<nav_msgs::OccupancyGrid>("traversability_relative", 1, connect, connect);
    class_pub_ = nh.advertise<nav_msgs::OccupancyGrid>("terrain_classes", 1, connect, connect);
    image_pub_ = nh.advertise<sensor_msgs::Image>("terrain_image", 1, connect, connect);
    drain_timer_ = nh.createWallTimer(ros::WallDuration(0.05), [this](const ros::WallTimerEvent&) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (queue_->size() > 0) drain();
    });
    updateSubscription();
    std::string why;
    auto apply = [this](const TraversabilityGridNodeletConfig& next, std::string* w) {
      std::lock_guard<std::mutex> lock(mutex_);
      return grid_->setPhi(next.grid.phi_m, w);
    };
    if (!reconfigure_.start(getMTPrivateNodeHandle(), getName(), config_, apply, &why))
      NODELET_ERROR("TraversabilityGrid: no dynamic_reconfigure: %s", why.c_str());
    const std::string classes = mlp_.trained() ? "classes by MLP " + config_.model : "no MLP";
    start_diagnostics();
    NODELET_INFO("TraversabilityGrid: %d x %d cells of %.3f m, phi %.3f m, robot frame '%s', %s",
                 config_.grid.size_cells, config_.grid.size_cells, config_.grid.resolution_m,
                 config_.grid.phi_m, config_.base_frame.c_str(), classes.c_str());
  }

  bool wanted() const {
    return !config_.lazy || abs_pub_.getNumSubscribers() + rel_pub_.getNumSubscribers() +
                                    class_pub_.getNumSubscribers() +
                                    image_pub_.getNumSubscribers() >
                                0;
  }

  void updateSubscription() {
    std::lock_guard<std::mutex> lock(sub_mutex_);
    if (wanted() && !sub_) {
      sub_ = getNodeHandle().subscribe("sweep", 2, &TraversabilityGridNodelet::callback, this);
      subscribed_ = true;
    } else if (!wanted() && sub_) {
      sub_.shutdown();
      subscribed_ = false;
      std::lock_guard<std::mutex> l(mutex_);
      queue_->reset();
      grid_->reset();  // a later subscriber gets a fresh grid, not a stale one
    }
  }

  void callback(const sensor_msgs::PointCloud2ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    using Push = TfWaitQueue<sensor_msgs::PointCloud2ConstPtr>::Push;
    if (queue_->push(msg, msg->header.frame_id, msg->header.stamp) == Push::TimeJump) {
      NODELET_WARN("TraversabilityGrid: time went backwards (bag loop?): tf buffer and grid cleared");
      tf_buffer_->clear();
      grid_->reset();
      ++time_jumps_;
    }
    drain();
  }

  /// mutex_ held.
  void drain() {
    const uint64_t dropped = queue_->stats().dropped();
    queue_->drain([this](const sensor_msgs::PointCloud2ConstPtr& msg, const std::string& frame,
                         const ros::Time& stamp, bool) { process(*msg, frame, stamp); });
    if (queue_->stats().dropped() > dropped)
      NODELET_WARN_THROTTLE(5.0, "TraversabilityGrid: sweep dropped for tf (%lu so far): %s",
                            static_cast<unsigned long>(queue_->stats().dropped()),
                            queue_->lastError().c_str());
  }

  void process(const sensor_msgs::PointCloud2& msg, const std::string& frame, const ros::Time& stamp) {
    std::string why;
    Eigen::Isometry3d pose;
    try {
      pose = fromMsg(tf_buffer_->lookupTransform(frame, config_.base_frame, stamp).transform);
    } catch (const std::exception& e) {
      ++rejected_;
      NODELET_WARN_THROTTLE(5.0, "TraversabilityGrid: no robot pose: %s", e.what());
      return;
    }
    if (!fromMsg(msg, &sweep_, &why) || !grid_->update(sweep_, pose)) {
      ++rejected_;
      NODELET_WARN_THROTTLE(5.0, "TraversabilityGrid: sweep rejected (%lu so far): %s",
                            static_cast<unsigned long>(rejected_),
                            why.empty() ? "non-finite robot pose" : why.c_str());
      return;
    }
    ++processed_;
    const double t = stamp.toSec();
    auto publishLayer = [&](ros::Publisher& pub, const GridLayer& layer) {
      auto out = boost::make_shared<nav_msgs::OccupancyGrid>();
      if (toMsg(layer, out.get(), &why)) pub.publish(nav_msgs::OccupancyGridConstPtr(std::move(out)));
    };
    if (abs_pub_.getNumSubscribers() > 0) {
      indexLayer(*grid_, TraversabilityLayer::IndexAbs, frame, t, &layer_);
      publishLayer(abs_pub_, layer_);
    }
    if (rel_pub_.getNumSubscribers() > 0) {
      indexLayer(*grid_, TraversabilityLayer::IndexRel, frame, t, &layer_);
      publishLayer(rel_pub_, layer_);
    }
    const bool classes = mlp_.trained() &&
                         (class_pub_.getNumSubscribers() > 0 || image_pub_.getNumSubscribers() > 0);
    if (classes) classLayer(*grid_, mlp_, frame, t, &classes_, class_counts_);
    if (classes && class_pub_.getNumSubscribers() > 0) publishLayer(class_pub_, classes_);
    if (image_pub_.getNumSubscribers() > 0) {
      uint32_t w = 0, h = 0;
      legendImage(*grid_, classes ? &classes_ : nullptr, &rgb_, &w, &h);
      auto img = boost::make_shared<sensor_msgs::Image>();
      if (toImageMsg(rgb_, w, h, frame, t, img.get(), &why))
        image_pub_.publish(sensor_msgs::ImageConstPtr(std::move(img)));
    }
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    if (!error_.empty()) {
      stat.summaryf(diagnostic_msgs::DiagnosticStatus::ERROR, "invalid parameters: %s", error_.c_str());
      return;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    if (!model_error_.empty())
      stat.summaryf(diagnostic_msgs::DiagnosticStatus::WARN, "no terrain classes: %s",
                    model_error_.c_str());
    else if (queue_->stats().dropped() + rejected_ > last_problems_)
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "sweeps dropped since the last report");
    else
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, subscribed_ ? "ok" : "idle (no subscribers)");
    last_problems_ = queue_->stats().dropped() + rejected_;
    const TraversabilityGridStats& s = grid_->stats();
    stat.add("phi_m", grid_->config().phi_m);
    stat.add("reconfigure_refused", reconfigure_.refused());
    stat.add("sweeps_processed", processed_);
    stat.add("sweeps_rejected", rejected_);
    stat.add("sweeps_dropped_tf", queue_->stats().dropped());
    stat.add("time_jumps", time_jumps_);
    stat.add("points_inserted", s.points_inserted);
    stat.add("points_invalid", s.points_invalid);
    stat.add("points_too_high", s.points_too_high);
    stat.add("points_beyond_range", s.points_beyond_range);
    stat.add("points_veiled", s.points_veiled);
    stat.add("points_outside_window", s.points_outside);
    stat.add("lines_ground_referenced", s.lines_referenced);
    stat.add("lines_unreferenced", s.lines_unreferenced + s.lines_implausible);
    stat.add("scrolls", s.scrolls);
    stat.add("observed_cells", grid_->observedCells());
    stat.add("grid_bytes", grid_->memoryBytes());
    for (int k = 0; k <= kTerrainClasses; ++k)
      stat.add(std::string("cells_") + terrainClassName(static_cast<TerrainClass>(k)),
               class_counts_[k]);
  }

  TraversabilityGridNodeletConfig config_;
  std::string error_, model_error_;
  TerrainMlp mlp_;
  std::unique_ptr<TraversabilityGrid> grid_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  std::unique_ptr<TfWaitQueue<sensor_msgs::PointCloud2ConstPtr>> queue_;
  std::mutex mutex_, sub_mutex_;
  ros::Subscriber sub_;
  std::atomic<bool> subscribed_{false};
  ros::Publisher abs_pub_, rel_pub_, class_pub_, image_pub_;
  NodeletDiagnostics diag_;
  ros::WallTimer drain_timer_;
  Sweep sweep_;
  GridLayer layer_, classes_;
  std::vector<uint8_t> rgb_;
  uint64_t class_counts_[kTerrainClasses + 1] = {};
  uint64_t processed_ = 0, rejected_ = 0, time_jumps_ = 0, last_problems_ = 0;
  ReconfigureServer<TraversabilityGridReconfigureConfig, TraversabilityGridNodeletConfig> reconfigure_;
};

}  // namespace vegetation_nav

PLUGINLIB_EXPORT_CLASS(vegetation_nav::TraversabilityGridNodelet, nodelet::Nodelet)
