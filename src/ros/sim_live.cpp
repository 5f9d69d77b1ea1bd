#include "vegetation_nav/ros/sim_live.hpp"

#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>

#include <algorithm>
#include <boost/make_shared.hpp>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <limits>
#include <thread>

#include "vegetation_nav/core/sim/scenarios.hpp"
#include "vegetation_nav/ros/conversions.hpp"
#include "vegetation_nav/ros/sim_messages.hpp"

namespace vegetation_nav {

void SimLiveConfig::visit(ConfigVisitor& v) {
  v.field("scenario", &scenario, sim::scenarioNames(), "simulated world (docs/simulator.md)");
  v.field("seed", &seed, 0, std::numeric_limits<std::size_t>::max(), "world layout and noise");
  v.field("platform", &platform, {}, "pioneer2at | powerbot | pioneer_at; empty = the scenario's");
  v.field("sensor_file", &sensor_file, {}, "sensor model file; empty = built-in LMS291");
  v.field("mount_height", &mount_height, 0.0, 10.0, "[m] laser tilt unit height; 0 = the platform's");
  v.field("imu_rate", &imu_rate, 1.0, 10000.0, "[Hz] XSens rate");
  v.field("laser", &laser, "false: no scans (odometry and IMU only, fast)");
  v.field("realtime_factor", &realtime_factor, 0.0, 1e6,
          "sim seconds per wall second (0 = as fast as the CPU allows; --rate)");
  v.field("clock_step_s", &clock_step_s, 1e-3, 1.0, "[s] /clock period in sim time");
  v.field("cmd_timeout_s", &cmd_timeout_s, 0.0, 3600.0,
          "[s] sim time without cmd_vel after which the robot stops (0 = never)");
  v.field("start_time_s", &start_time_s, 1.0, 4e9, "[s] ROS time of sim time 0");
  v.field("duration_s", &duration_s, 0.0, 1e9, "[s] stop after this much sim time (0 = never)");
  v.field("truth_scans", &truth_scans, "publish /truth/material and /truth/incidence");
  v.field("truth_file", &truth_file, {}, "write the world's truth grid here at start (empty = no)");
  v.field("custom_start", &custom_start, "start at start_x, start_y, start_yaw instead of the scenario's start");
  v.field("start_x", &start_x, -1e6, 1e6, "[m] map frame (custom_start)");
  v.field("start_y", &start_y, -1e6, 1e6, "[m] map frame (custom_start)");
  v.field("start_yaw", &start_yaw, -10.0, 10.0, "[rad] (custom_start)");
}

bool SimLiveConfig::validate(std::string* why) const {
  if (!(clock_step_s > 0 && realtime_factor >= 0 && cmd_timeout_s >= 0)) {
    if (why) *why = "clock_step_s > 0, realtime_factor >= 0 and cmd_timeout_s >= 0 required";
    return false;
  }
  return simConfig().validate(why);
}

sim::SimConfig SimLiveConfig::simConfig() const {
  sim::SimConfig c;
  c.scenario = scenario;
  c.seed = seed;
  c.platform = platform;
  c.sensor_file = sensor_file;
  c.mount_height = mount_height;
  c.imu_rate = imu_rate;
  c.laser = laser;
  return c;
}

/// Publishes every simulator event (runs on the LiveSimulator's thread; publish is thread-safe).
struct SimLiveNode::Sink : sim::SimSink {
  Sink(ros::NodeHandle& nh, double t0, bool truth_scans) : t0_(t0), truth_scans_(truth_scans) {
    scan_ = nh.advertise<sensor_msgs::LaserScan>("scan", 100);
    joint_ = nh.advertise<sensor_msgs::JointState>("joint_states", 100);
    imu_ = nh.advertise<sensor_msgs::Imu>("imu/data", 200);
    odom_ = nh.advertise<nav_msgs::Odometry>("odom", 100);
    tf_ = nh.advertise<tf2_msgs::TFMessage>("/tf", 200);
    tf_static_ = nh.advertise<tf2_msgs::TFMessage>("/tf_static", 1, true);
    if (truth_scans_) {
      material_ = nh.advertise<sensor_msgs::LaserScan>("truth/material", 100);
      incidence_ = nh.advertise<sensor_msgs::LaserScan>("truth/incidence", 100);
    }
    pose_ = nh.advertise<geometry_msgs::PoseStamped>("truth/pose", 20);
    terrain_ = nh.advertise<std_msgs::UInt8>("truth/terrain", 200);
  }
  ros::Time at(double t) const { return toRosTime(t0_ + t); }
  template <class M>
  static void send(ros::Publisher& p, const M& m) {
    p.publish(boost::make_shared<const M>(m));
  }
  void tf(const geometry_msgs::TransformStamped& t) {
    auto m = boost::make_shared<tf2_msgs::TFMessage>();
    m->transforms.push_back(t);
    tf_.publish(tf2_msgs::TFMessageConstPtr(std::move(m)));
  }
  void onPlatform(const sim::SimPlatformInfo& p) override { send(tf_static_, sim_msgs::platformTf(p, at(0))); }
  void onScan(const sim::SimScan& s) override {
    auto m = boost::make_shared<sensor_msgs::LaserScan>();
    if (!truth_scans_) {
      sim_msgs::scanMsgs(s, t0_, m.get(), nullptr, nullptr);
    } else {
      auto mat = boost::make_shared<sensor_msgs::LaserScan>();
      auto inc = boost::make_shared<sensor_msgs::LaserScan>();
      sim_msgs::scanMsgs(s, t0_, m.get(), mat.get(), inc.get());
      material_.publish(sensor_msgs::LaserScanConstPtr(std::move(mat)));
      incidence_.publish(sensor_msgs::LaserScanConstPtr(std::move(inc)));
    }
    scan_.publish(sensor_msgs::LaserScanConstPtr(std::move(m)));
    ++scans;
  }
  void onImu(const sim::SimImu& s) override { send(imu_, sim_msgs::imuMsg(s, at(s.stamp))); }
  void onOdom(const sim::SimOdom& s) override {
    send(odom_, sim_msgs::odomMsg(s, at(s.stamp)));
    tf(sim_msgs::odomTf(s, at(s.stamp)));
  }
  void onJoint(const sim::SimJoint& s) override {
    send(joint_, sim_msgs::jointMsg(s, at(s.stamp)));
    tf(sim_msgs::laserTf(s, at(s.stamp)));
  }
  void onLocalization(const sim::SimLocalization& s) override {
    tf(sim_msgs::mapOdomTf(s, at(s.stamp)));
    send(pose_, sim_msgs::truthPoseMsg(s, at(s.stamp)));
  }
  void onTruthTerrain(double stamp, Material m) override {
    (void)stamp;
    send(terrain_, sim_msgs::terrainMsg(m));
  }

  double t0_;
  bool truth_scans_;
  std::atomic<uint64_t> scans{0};  ///< read by scansPublished() from other threads
  ros::Publisher scan_, joint_, imu_, odom_, tf_, tf_static_, material_, incidence_, pose_, terrain_;
};

SimLiveNode::SimLiveNode(const SimLiveConfig& config, const ros::NodeHandle& nh)
    : config_(config), nh_(nh) {}

SimLiveNode::~SimLiveNode() = default;

uint64_t SimLiveNode::scansPublished() const { return sink_ ? sink_->scans.load() : 0; }

bool SimLiveNode::init(std::string* err) {
  if (!config_.validate(err)) return false;
  sink_ = std::make_unique<Sink>(nh_, config_.start_time_s, config_.truth_scans);
  clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);
  goal_pub_ = nh_.advertise<geometry_msgs::PoseStamped>("truth/goal", 1, true);
  live_ = std::make_unique<sim::LiveSimulator>(config_.simConfig(), *sink_);
  if (config_.custom_start) live_->setStartPose(config_.start_x, config_.start_y, config_.start_yaw);
  if (!live_->init(err)) return false;
  if (!config_.truth_file.empty() && !live_->world().writeTruth(config_.truth_file, err)) return false;
  const sim::ScenarioInfo& info = live_->scenario();
  if (info.has_goal) {
    // the experiment's goal (e.g. navigation: 80 m ahead), heading along the scripted path's end
    const auto& p = live_->path();
    const double yaw = p.size() >= 2 ? std::atan2(p.back().y - p[p.size() - 2].y,
                                                  p.back().x - p[p.size() - 2].x) : 0.0;
    auto g = boost::make_shared<geometry_msgs::PoseStamped>();
    g->header.frame_id = "map";
    g->header.stamp = toRosTime(config_.start_time_s);
    g->pose.position.x = info.goal_x;
    g->pose.position.y = info.goal_y;
    g->pose.orientation.z = std::sin(0.5 * yaw);
    g->pose.orientation.w = std::cos(0.5 * yaw);
    goal_pub_.publish(geometry_msgs::PoseStampedConstPtr(std::move(g)));
  }
  cmd_sub_ = nh_.subscribe("cmd_vel", 10, &SimLiveNode::cmdCallback, this);
  const sim::LiveState s = live_->truth();
  char speed[64] = "as fast as possible";
  if (config_.realtime_factor > 0)
    std::snprintf(speed, sizeof(speed), "%.2gx real time", config_.realtime_factor);
  ROS_INFO("sim_live: %s seed %zu, %s, start (%.2f, %.2f, %.2f rad), %s, clock from %.1f s",
           config_.scenario.c_str(), config_.seed, live_->platform().name.c_str(), s.x, s.y, s.yaw,
           speed, config_.start_time_s);
  return true;
}

void SimLiveNode::cmdCallback(const geometry_msgs::TwistConstPtr& msg) {
  std::lock_guard<std::mutex> lock(cmd_mutex_);
  cmd_v_ = msg->linear.x;  // non-finite values stop the robot (LiveSimulator::setCommand)
  cmd_w_ = msg->angular.z;
  cmd_t_ = sim_t_.load();
  ++commands_;
}

bool SimLiveNode::run(std::string* err) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point wall0 = Clock::now();
  const double t_begin = live_->time();
  double t = t_begin, next_report = t_begin + 30.0;
  bool moving = false;
  while (ros::ok()) {
    const double next = t + config_.clock_step_s;
    if (config_.duration_s > 0 && next > config_.duration_s + 1e-9) break;
    {
      std::lock_guard<std::mutex> lock(cmd_mutex_);
      const bool fresh = config_.cmd_timeout_s <= 0 ? commands_ > 0 : t - cmd_t_ <= config_.cmd_timeout_s;
      if (!fresh && moving) ++timeouts_;
      moving = fresh && (cmd_v_ != 0.0 || cmd_w_ != 0.0);
      live_->setCommand(fresh ? cmd_v_ : 0.0, fresh ? cmd_w_ : 0.0);
    }
    auto clock = boost::make_shared<rosgraph_msgs::Clock>();
    clock->clock = toRosTime(config_.start_time_s + next);
    clock_pub_.publish(rosgraph_msgs::ClockConstPtr(std::move(clock)));
    if (!live_->runUntil(next)) {
      if (err) *err = live_->error();
      return false;
    }
    t = next;
    sim_t_.store(t);
    if (config_.realtime_factor > 0)
      std::this_thread::sleep_until(wall0 + std::chrono::duration_cast<Clock::duration>(
                                                std::chrono::duration<double>((t - t_begin) / config_.realtime_factor)));
    if (t >= next_report) {
      next_report = t + 30.0;
      const double wall = std::chrono::duration<double>(Clock::now() - wall0).count();
      const sim::LiveState s = live_->truth();
      ROS_INFO("sim_live: sim %.0f s (%.1fx real time), robot at (%.2f, %.2f), %lu commands, %lu scans, "
               "%lu command timeouts", t, wall > 0 ? (t - t_begin) / wall : 0.0, s.x, s.y,
               static_cast<unsigned long>(commands_), static_cast<unsigned long>(sink_->scans.load()),
               static_cast<unsigned long>(timeouts_));
    }
  }
  return true;
}

}  // namespace vegetation_nav
