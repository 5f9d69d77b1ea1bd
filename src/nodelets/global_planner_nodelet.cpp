// vegetation_nav/GlobalPlanner: cost (nav_msgs/OccupancyGrid) + goal (PoseStamped) + tf ->
// path (nav_msgs/Path) and planner_status (std_msgs/String), docs/planning.md. The policy
// (when to replan, which path to keep) is the ROS-free planning::Replanner, the solve the
// GlobalPlanner (OMPL). Callbacks only hand messages to a worker thread under a short lock
// (the newest grid replaces an unprocessed one); the worker converts the grid, prepares the
// cost field and solves, so map updates are never blocked by a solve. vegetation_weight is
// reconfigurable (cfg/GlobalPlannerReconfigure.cfg): the worker re-prepares the last grid with
// it, and the Replanner replans at once if the current path got much worse.
#include <geometry_msgs/PoseStamped.h>
#include <nodelet/nodelet.h>
#include <ros/ros.h>
#include <std_msgs/String.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <algorithm>
#include <boost/make_shared.hpp>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <pluginlib/class_list_macros.hpp>
#include <thread>

#include "vegetation_nav/ros/nodelet_diagnostics.hpp"
#include "vegetation_nav/GlobalPlannerReconfigureConfig.h"
#include "vegetation_nav/ros/nodelet_configs.hpp"
#include "vegetation_nav/ros/params.hpp"
#include "vegetation_nav/ros/planner_diagnostics.hpp"
#include "vegetation_nav/ros/planning_conversions.hpp"
#include "vegetation_nav/ros/reconfigure.hpp"
#include "vegetation_nav/ros/tf_wait_queue.hpp"

namespace vegetation_nav {

class GlobalPlannerNodelet : public nodelet::Nodelet {
 public:
  ~GlobalPlannerNodelet() override {
    cost_sub_.shutdown(), goal_sub_.shutdown(), tick_timer_.stop();
    {
      std::lock_guard<std::mutex> lock(inbox_mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    if (worker_.joinable()) worker_.join();  // at most one solve (time_budget_s)
  }

 private:
  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    diag_.start(nh, pnh, getName(), "global_planner",
                [this](diagnostic_updater::DiagnosticStatusWrapper& s) { diagnose(s); });
    status_pub_ = nh.advertise<std_msgs::String>("planner_status", 1, true);
    if (!readParams(pnh, &config_, &config_error_)) {
      NODELET_ERROR("GlobalPlanner: not started, invalid parameters: %s", config_error_.c_str());
      publishStatus("invalid_parameters", config_error_);
      return;
    }
    replanner_ = std::make_unique<planning::Replanner>(config_.replanner);
    tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh);
    path_pub_ = nh.advertise<nav_msgs::Path>("path", 1, true);
    publishStatus("idle", "waiting for a goal");
    worker_ = std::thread(&GlobalPlannerNodelet::work, this);
    cost_sub_ = nh.subscribe("cost", 1, &GlobalPlannerNodelet::costCallback, this);
    goal_sub_ = nh.subscribe("goal", 1, &GlobalPlannerNodelet::goalCallback, this);
    std::string why;
    auto apply = [this](const GlobalPlannerNodeletConfig& next, std::string*) {
      std::lock_guard<std::mutex> lock(inbox_mutex_);  // the worker owns config_: hand it over
      cost_in_ = std::make_unique<planning::CostModelConfig>(next.replanner.planner.cost);
      wake_.notify_one();
      return true;
    };
    if (!reconfigure_.start(getMTPrivateNodeHandle(), getName(), config_, apply, &why))
      NODELET_ERROR("GlobalPlanner: no dynamic_reconfigure: %s", why.c_str());
    // Sim-time ticks: the worker checks whether a periodic replan (or a retry) is due.
    const double period = config_.replanner.replan_period_s > 0 ? config_.replanner.replan_period_s : 1.0;
    tick_timer_ = nh.createTimer(ros::Duration(std::max(0.05, period / 4)), [this](const ros::TimerEvent&) {
      std::lock_guard<std::mutex> lock(inbox_mutex_);
      tick_ = true;
      wake_.notify_one();
    });
    NODELET_INFO("GlobalPlanner: %s over '%s' (w %.1f, unknown %.2f, radius %.2f m), goals on '%s', "
                 "robot '%s', replan every %.1f s", config_.replanner.planner.planner.c_str(),
                 nh.resolveName("cost").c_str(), config_.replanner.planner.cost.vegetation_weight,
                 config_.replanner.planner.cost.unknown_cost, config_.replanner.planner.cost.robot_radius_m,
                 nh.resolveName("goal").c_str(), config_.robot_frame.c_str(), config_.replanner.replan_period_s);
  }

  void costCallback(const nav_msgs::OccupancyGridConstPtr& msg) {
    std::lock_guard<std::mutex> lock(inbox_mutex_);
    if (grid_in_) ++board_.grids_skipped;  // a newer map arrived before the worker took the last one
    grid_in_ = msg;
    wake_.notify_one();
  }

  void goalCallback(const geometry_msgs::PoseStampedConstPtr& msg) {
    std::lock_guard<std::mutex> lock(inbox_mutex_);
    goal_in_ = msg;
    wake_.notify_one();
  }

  void work() {
    while (true) {
      nav_msgs::OccupancyGridConstPtr grid;
      geometry_msgs::PoseStampedConstPtr goal;
      std::unique_ptr<planning::CostModelConfig> cost;
      {
        std::unique_lock<std::mutex> lock(inbox_mutex_);
        wake_.wait(lock, [this] { return stop_ || grid_in_ || goal_in_ || tick_ || cost_in_; });
        if (stop_) return;
        grid.swap(grid_in_);
        goal.swap(goal_in_);
        cost.swap(cost_in_);
        tick_ = false;
      }
      if (cost) config_.replanner.planner.cost = *cost;
      if (cost && !grid) grid = last_grid_;  // the same map under the new cost model
      if (grid) takeGrid(grid);
      if (goal) pending_goal_ = goal;
      if (pending_goal_ && frame_.empty()) warn("no_map", "goal waiting for the first cost map");
      if (pending_goal_ && !frame_.empty()) takeGoal();
      board_.snapshot(*replanner_);
      const double now = ros::Time::now().toSec();
      if (replanner_->due(now) == planning::ReplanReason::None) continue;
      planning::Pose2 robot;
      std::string why;
      if (!latestPose2(*tf_buffer_, frame_, config_.robot_frame, ros::Time::now(), config_.tf_max_age_s, &robot, &why)) {
        ++board_.tf_failures;
        warn("no_tf", "robot pose: " + why);
        continue;  // still due: retried on the next tick
      }
      const planning::ReplanOutcome o = replanner_->plan(robot, now);
      board_.snapshot(*replanner_);
      if (o.publish) {
        auto path = boost::make_shared<nav_msgs::Path>();
        toMsg(o.path, frame_, ros::Time::now(), path.get());
        path_pub_.publish(nav_msgs::PathConstPtr(std::move(path)));
      }
      if (o.ok() || o.status == "goal_reached" || o.status == "idle") {
        if (o.path_changed || o.status != board_.status())
          NODELET_INFO("GlobalPlanner: %s (%s): %s", o.status.c_str(), reasonName(o.reason), o.message.c_str());
        publishStatus(o.status, o.message, true);
      } else {
        warn(o.status, o.message, true);
      }
    }
  }

  /// Worker thread: the grid -> a prepared field (the slow part), checked against the path.
  /// With window_margin_m the grid is first extended by unknown cells to hold robot and goal.
  void takeGrid(const nav_msgs::OccupancyGridConstPtr& msg) {
    std::string why;
    const std::string frame = tfFrameId(msg->header.frame_id);
    planning::Pose2 robot;
    const bool have_robot = !frame.empty() &&
        latestPose2(*tf_buffer_, frame, config_.robot_frame, ros::Time::now(), 0.0, &robot, nullptr);
    std::vector<std::pair<double, double>> hold;
    if (have_robot) hold.emplace_back(robot.x, robot.y);
    if (replanner_->hasGoal() && frame == frame_) hold.emplace_back(replanner_->goal().x, replanner_->goal().y);
    std::shared_ptr<const planning::CostField> field;
    if (!frame.empty())
      field = costFieldFromMsg(*msg, config_.replanner.planner.cost, config_.cost_full_value,
                               config_.cost_lethal_value, &why, config_.window_margin_m, hold);
    if (!field || frame.empty()) {
      ++board_.grids_rejected;
      NODELET_ERROR_THROTTLE(5.0, "GlobalPlanner: cost grid rejected (%lu so far): %s", static_cast<unsigned long>(board_.grids_rejected.load()),
                             frame.empty() ? "no frame_id" : why.c_str());
      return;
    }
    last_grid_ = msg;
    if (frame != frame_ && !frame_.empty() && replanner_->hasGoal()) {
      NODELET_WARN("GlobalPlanner: cost grid frame changed from '%s' to '%s': goal dropped", frame_.c_str(), frame.c_str());
      replanner_->cancelGoal();
    }
    frame_ = frame;
    board_.setFrame(frame);
    const planning::ReplanReason r = replanner_->setField(field, have_robot ? &robot : nullptr);
    if (r != planning::ReplanReason::None) NODELET_INFO("GlobalPlanner: map update, replanning (%s)", reasonName(r));
  }

  /// Worker thread: the pending goal in the grid's frame (tf at the latest time, non-blocking).
  void takeGoal() {
    planning::Pose2 goal;
    std::string why;
    if (!poseInFrame(*tf_buffer_, frame_, *pending_goal_, &goal, &why)) {
      const bool bad = why == "pose is not finite";
      ++(bad ? board_.goals_rejected : board_.tf_failures);
      if (bad) pending_goal_.reset();  // else kept pending, retried on the next tick
      return warn(bad ? "invalid_goal" : "no_tf", "goal: " + why);
    }
    pending_goal_.reset();
    replanner_->setGoal(goal);
    // a goal beyond the current window: the last grid again, extended to hold it
    int ix, iy;
    const auto field = replanner_->field();
    if (config_.window_margin_m > 0 && last_grid_ && field && !field->cellOf(goal.x, goal.y, &ix, &iy))
      takeGrid(last_grid_);
    NODELET_INFO("GlobalPlanner: new goal (%.2f, %.2f) in '%s'", goal.x, goal.y, frame_.c_str());
  }

  void warn(const std::string& status, const std::string& message, bool always = false) {
    if (status != board_.status())  // a new problem is said at once, a persisting one throttled
      NODELET_WARN("GlobalPlanner: %s: %s", status.c_str(), message.c_str());
    else
      NODELET_WARN_THROTTLE(5.0, "GlobalPlanner: %s: %s", status.c_str(), message.c_str());
    publishStatus(status, message, always);
  }

  /// Publishes the status when it changed, or `always` (after every plan).
  void publishStatus(const std::string& status, const std::string& message, bool always = false) {
    if (!board_.set(status, message, always)) return;
    auto m = boost::make_shared<std_msgs::String>();
    m->data = status;
    status_pub_.publish(std_msgs::StringConstPtr(std::move(m)));
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    if (config_error_.empty()) return board_.diagnose(&stat);
    stat.summaryf(diagnostic_msgs::DiagnosticStatus::ERROR, "invalid parameters: %s", config_error_.c_str());
  }

  GlobalPlannerNodeletConfig config_;
  std::string config_error_;
  std::unique_ptr<planning::Replanner> replanner_;  ///< worker thread only
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  ros::Subscriber cost_sub_, goal_sub_;
  ros::Publisher path_pub_, status_pub_;
  ros::Timer tick_timer_;
  NodeletDiagnostics diag_;
  std::thread worker_;
  std::mutex inbox_mutex_;  ///< the inbox below (held for a pointer swap, never for work)
  std::condition_variable wake_;
  nav_msgs::OccupancyGridConstPtr grid_in_;
  geometry_msgs::PoseStampedConstPtr goal_in_;
  std::unique_ptr<planning::CostModelConfig> cost_in_;  ///< a reconfigured cost model
  bool tick_ = false, stop_ = false;
  geometry_msgs::PoseStampedConstPtr pending_goal_;  ///< worker: waiting for a map or tf
  nav_msgs::OccupancyGridConstPtr last_grid_;        ///< worker: the grid of the current field
  std::string frame_;                                ///< worker: the cost grid's frame
  PlannerStatusBoard board_;  ///< status and counters for /diagnostics
  ReconfigureServer<GlobalPlannerReconfigureConfig, GlobalPlannerNodeletConfig> reconfigure_;
};

}  // namespace vegetation_nav

PLUGINLIB_EXPORT_CLASS(vegetation_nav::GlobalPlannerNodelet, nodelet::Nodelet)
