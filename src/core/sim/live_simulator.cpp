#include "vegetation_nav/core/sim/live_simulator.hpp"

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>

#include "drive.hpp"

namespace vegetation_nav {
namespace sim {

namespace {
constexpr double kPi = 3.14159265358979323846;
double wrap(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a < -kPi) a += 2 * kPi;
  return a;
}
}  // namespace

// Simulator::runDriven() runs on a thread of its own; each tick asks this drive to move the
// platform. A tick later than the caller's horizon parks the thread until runUntil() moves the
// horizon on, so the simulation advances exactly as far as asked, in lockstep with the caller.
struct LiveSimulator::Drive : public sim::Drive {
  PlatformConfig P;
  mutable std::mutex m;
  std::condition_variable cv;
  std::thread thread;
  double horizon = 0.0;  // ticks with t < horizon may run
  bool parked = false;    // the thread waits for the caller
  bool stop = false;      // the owner is going away
  bool finished = false;  // the thread has returned
  std::string error;
  double cmd_v = 0.0, cmd_w = 0.0;
  LiveState snapshot;  // the state when the thread parked (what truth() returns)

  bool step(double t, double dt) override {
    double vc, wc;
    {
      std::unique_lock<std::mutex> lock(m);
      if (t >= horizon - 1e-9) {
        snapshot.t = t;
        snapshot.x = x;
        snapshot.y = y;
        snapshot.yaw = yaw;
        snapshot.v = v;
        snapshot.w = w;
        parked = true;
        cv.notify_all();
        cv.wait(lock, [&] { return stop || t < horizon - 1e-9; });
        parked = false;
        if (stop) return false;
      }
      vc = cmd_v;
      wc = cmd_w;
    }
    // the scripted controller's kinematics (simulator.cpp), fed by the command
    const double dv = P.max_accel * dt, dw = 3.0 * dt;
    v += std::min(std::max(vc - v, -dv), dv);
    w += std::min(std::max(wc - w, -dw), dw);
    yaw = wrap(yaw + w * dt);
    x += v * std::cos(yaw) * dt;
    y += v * std::sin(yaw) * dt;
    return true;
  }
};

LiveSimulator::LiveSimulator(const SimConfig& config, SimSink& sink)
    : sim_(config), sink_(sink), drive_(std::make_unique<Drive>()) {}

LiveSimulator::~LiveSimulator() {
  {
    std::lock_guard<std::mutex> lock(drive_->m);
    drive_->stop = true;
  }
  drive_->cv.notify_all();
  if (drive_->thread.joinable()) drive_->thread.join();
}

void LiveSimulator::setStartPose(double x, double y, double yaw) {
  has_start_ = true;
  start_x_ = x;
  start_y_ = y;
  start_yaw_ = yaw;
}

bool LiveSimulator::init(std::string* err) {
  if (drive_->thread.joinable()) return true;
  if (!sim_.init(err)) return false;
  Drive& d = *drive_;
  d.P = sim_.platform();
  const std::vector<Waypoint>& path = sim_.path();
  if (has_start_) {
    d.x = start_x_;
    d.y = start_y_;
    d.yaw = start_yaw_;
  } else if (!path.empty()) {
    d.x = path[0].x;
    d.y = path[0].y;
    d.yaw = path.size() >= 2 ? std::atan2(path[1].y - path[0].y, path[1].x - path[0].x) : 0.0;
  }
  if (!std::isfinite(d.x) || !std::isfinite(d.y) || !std::isfinite(d.yaw)) {
    if (err) *err = "live simulator: start pose must be finite";
    return false;
  }
  d.thread = std::thread([this] {
    std::string e;
    bool ok = false;
    try {
      ok = sim_.runDriven(sink_, drive_.get(), {}, &e);
    } catch (const std::exception& ex) {
      e = std::string("exception in the simulation thread: ") + ex.what();
    }
    std::lock_guard<std::mutex> lock(drive_->m);
    if (!ok && !drive_->stop) drive_->error = e.empty() ? "simulation stopped" : e;
    drive_->finished = true;
    drive_->cv.notify_all();
  });
  std::unique_lock<std::mutex> lock(d.m);
  d.cv.wait(lock, [&] { return d.parked || d.finished; });
  if (d.finished) {
    if (err) *err = d.error;
    return false;
  }
  return true;
}

void LiveSimulator::setCommand(double v, double w) {
  Drive& d = *drive_;
  std::lock_guard<std::mutex> lock(d.m);
  const double vmax = d.P.max_speed > 0 ? d.P.max_speed : 0.0;
  const double wmax = d.P.max_yaw_rate > 0 ? d.P.max_yaw_rate : 0.0;
  d.cmd_v = std::isfinite(v) ? std::min(std::max(v, -vmax), vmax) : 0.0;
  d.cmd_w = std::isfinite(w) ? std::min(std::max(w, -wmax), wmax) : 0.0;
}

bool LiveSimulator::runUntil(double t) {
  Drive& d = *drive_;
  std::unique_lock<std::mutex> lock(d.m);
  if (!d.thread.joinable() || d.finished) return false;
  if (!std::isfinite(t) || t <= d.snapshot.t + 1e-9) return true;
  d.horizon = t;
  d.cv.notify_all();
  // wait until the thread has run every tick before t and parked again
  d.cv.wait(lock, [&] { return d.finished || (d.parked && d.snapshot.t >= t - 1e-9); });
  return !d.finished;
}

double LiveSimulator::time() const {
  std::lock_guard<std::mutex> lock(drive_->m);
  return drive_->snapshot.t;
}

LiveState LiveSimulator::truth() const {
  std::lock_guard<std::mutex> lock(drive_->m);
  return drive_->snapshot;
}

std::string LiveSimulator::error() const {
  std::lock_guard<std::mutex> lock(drive_->m);
  return drive_->error;
}

}  // namespace sim
}  // namespace vegetation_nav
