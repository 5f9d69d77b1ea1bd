// VibrationLabeller nodelet: imu/data + odom -> vibration windows -> SVM -> labels for the sweep
// points the wheels rolled over (core: LabellingPipeline). Publishes `labels` and keeps the
// training-set CSV up to date (whole file rewritten atomically, at most every flush_period).
#include <nav_msgs/Odometry.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/PointCloud2.h>

#include <boost/make_shared.hpp>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "vegetation_nav/ros/nodelet_diagnostics.hpp"
#include "vegetation_nav/core/vibration/labeller.hpp"
#include "vegetation_nav/core/io/training_set.hpp"
#include "vegetation_nav/core/vibration/vibration_classifier.hpp"
#include "vegetation_nav/ros/conversions.hpp"
#include "vegetation_nav/ros/label_conversions.hpp"
#include "vegetation_nav/ros/labeller_diagnostics.hpp"
#include "vegetation_nav/ros/nodelet_configs.hpp"
#include "vegetation_nav/ros/params.hpp"
#include "vegetation_nav/ros/seq_gap_counter.hpp"
#include "vegetation_nav/ros/tf_wait_queue.hpp"
#include "vegetation_nav/ros/sweep_conversions.hpp"

namespace vegetation_nav {

class VibrationLabellerNodelet : public nodelet::Nodelet {
 public:
  ~VibrationLabellerNodelet() override {
    std::lock_guard<std::mutex> lock(mutex_);
    writeCsv();
  }

 private:
  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    VibrationLabellerNodeletConfig c;
    std::string why;
    const bool params_ok = readParams(pnh, &c, &why);
    model_path_ = c.model;
    csv_path_ = c.training_set;
    flush_period_ = c.flush_period_s;
    max_samples_ = c.max_samples;
    const bool append = c.append;

    if (!params_ok) {
      error_ = "invalid parameters: " + why;
    } else if (model_path_.empty()) {
      error_ = "parameter ~model (vibration model prefix from train_vibration) is not set";
    } else {
      std::shared_ptr<VibrationClassifier> model = VibrationClassifier::load(model_path_, &why);
      if (!model) error_ = "cannot load vibration model: " + why;
      else pipeline_ = std::make_unique<LabellingPipeline>(model, c.labeller);
    }
    if (!error_.empty()) {
      NODELET_ERROR("%s", error_.c_str());
    }
    if (params_ok && !csv_path_.empty() && append) {
      std::vector<TrainingSample> old;
      if (readTrainingSetCsv(csv_path_, &old, &why)) {
        samples_ = std::move(old);
        NODELET_INFO("appending to %s (%zu samples)", csv_path_.c_str(), samples_.size());
      }
    }
    pub_ = nh.advertise<sensor_msgs::PointCloud2>("labels", 5);
    imu_sub_ = nh.subscribe("imu/data", 500, &VibrationLabellerNodelet::onImu, this,
                            ros::TransportHints().tcpNoDelay());
    odom_sub_ = nh.subscribe("odom", 200, &VibrationLabellerNodelet::onOdom, this);
    sweep_sub_ = nh.subscribe("sweep", 5, &VibrationLabellerNodelet::onSweep, this);
    // Last: diagnose() reads the pipeline built above. Wall clock: it reports with /clock stopped.
    diag_.start(nh, pnh, getName(), "labeller",
                [this](diagnostic_updater::DiagnosticStatusWrapper& s) { diagnose(s); },
                "vibration_labeller", true);
    if (flush_period_ > 0.0 && !csv_path_.empty())
      timer_ = nh.createWallTimer(ros::WallDuration(flush_period_),
                                  [this](const ros::WallTimerEvent&) {
                                    std::lock_guard<std::mutex> lock(mutex_);
                                    writeCsv();
                                  });
  }

  VibrationLabeller::Output sink() {
    return [this](const LabelledSample& s) { batch_.push_back(s.sample); };
  }

  void onImu(const sensor_msgs::Imu::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!pipeline_) return;
    imu_missed_.add(m->header.seq);
    pipeline_->addImu(fromMsg(*m), sink());
    publishBatch(m->header.stamp);
  }

  void onOdom(const nav_msgs::Odometry::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!pipeline_) return;
    odom_missed_.add(m->header.seq);
    odom_frame_ = m->header.frame_id;
    pipeline_->addOdom(m->header.stamp.toSec(), fromMsg(m->pose.pose), m->twist.twist.linear.x,
                       m->twist.twist.angular.z, sink());
    publishBatch(m->header.stamp);
  }

  void onSweep(const sensor_msgs::PointCloud2::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!pipeline_) return;
    sweeps_missed_.add(m->header.seq);
    Sweep sweep;
    std::string why;
    if (!fromMsg(*m, &sweep, &why)) {
      ++bad_sweeps_;
      NODELET_WARN_THROTTLE(10.0, "dropping malformed sweep: %s", why.c_str());
      return;
    }
    if (!odom_frame_.empty() && tfFrameId(sweep.frame_id) != tfFrameId(odom_frame_)) {
      ++frame_mismatch_;
      NODELET_WARN_THROTTLE(10.0, "sweep frame '%s' != odom frame '%s': sweep ignored",
                            sweep.frame_id.c_str(), odom_frame_.c_str());
      return;
    }
    sweep_frame_ = sweep.frame_id;
    pipeline_->addSweep(sweep);
  }

  void publishBatch(const ros::Time& stamp) {
    if (batch_.empty()) return;
    for (const auto& s : batch_) {
      if (samples_.size() < max_samples_) {
        samples_.push_back(s);
        dirty_ = true;
      } else {
        ++samples_over_limit_;
      }
    }
    if (pub_.getNumSubscribers() > 0) {
      auto msg = boost::make_shared<sensor_msgs::PointCloud2>();
      msg->header.stamp = stamp;
      msg->header.frame_id = sweep_frame_.empty() ? odom_frame_ : sweep_frame_;
      toMsg(batch_, msg.get());
      pub_.publish(sensor_msgs::PointCloud2ConstPtr(std::move(msg)));
    }
    batch_.clear();
  }

  void writeCsv() {
    if (csv_path_.empty() || !dirty_) return;
    std::string why;
    if (writeTrainingSetCsv(csv_path_, samples_, &why)) {
      dirty_ = false;
      ++csv_writes_;
    } else {
      ++csv_failures_;
      csv_error_ = why;
      NODELET_ERROR_THROTTLE(10.0, "cannot write training set: %s", why.c_str());
    }
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!error_.empty()) {
      stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, error_);
      return;
    }
    const VibrationStreamStats& w = pipeline_->windowStats();
    if (csv_failures_ > 0 && !csv_error_.empty())
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "training set: " + csv_error_);
    else if (w.imu_samples == 0)
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no IMU data");
    else
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "ok");
    addLabellerDiagnostics(*pipeline_, &stat);
    stat.add("imu_missed", imu_missed_.missed());  // lost before the callbacks (full queues)
    stat.add("odom_missed", odom_missed_.missed());
    stat.add("sweeps_missed", sweeps_missed_.missed());
    stat.add("bad_sweeps", bad_sweeps_);
    stat.add("sweep_frame_mismatch", frame_mismatch_);
    stat.add("training_set_samples", samples_.size());
    stat.add("samples_over_limit", samples_over_limit_);
    stat.add("csv_writes", csv_writes_);
    stat.add("csv_failures", csv_failures_);
  }

  std::mutex mutex_;
  std::unique_ptr<LabellingPipeline> pipeline_;
  NodeletDiagnostics diag_;
  ros::Publisher pub_;
  ros::Subscriber imu_sub_, odom_sub_, sweep_sub_;
  ros::WallTimer timer_;
  std::string model_path_, csv_path_, error_, csv_error_, odom_frame_, sweep_frame_;
  double flush_period_ = 5.0;
  std::size_t max_samples_ = 2000000;
  std::vector<TrainingSample> batch_, samples_;
  bool dirty_ = false;
  SeqGapCounter imu_missed_, odom_missed_, sweeps_missed_;
  std::uint64_t bad_sweeps_ = 0, frame_mismatch_ = 0, samples_over_limit_ = 0, csv_writes_ = 0,
                csv_failures_ = 0;
};

}  // namespace vegetation_nav

PLUGINLIB_EXPORT_CLASS(vegetation_nav::VibrationLabellerNodelet, nodelet::Nodelet)
