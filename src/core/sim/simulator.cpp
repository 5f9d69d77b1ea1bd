#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <tuple>
#include <variant>

#include "vegetation_nav/core/sim/footprint.hpp"
#include "vegetation_nav/core/sim/simulator.hpp"

#include "drive.hpp"

namespace vegetation_nav {
namespace sim {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

double wrap(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a < -kPi) a += 2 * kPi;
  return a;
}

uint64_t streamSeed(uint64_t seed, uint64_t stream) {
  uint64_t x = seed * 0x9E3779B97F4A7C15ull + stream * 0xD1B54A32D192ED03ull + 0x1234567ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Tilt of the pan-tilt unit: a triangle wave starting at the upper end moving down.
struct TiltProfile {
  bool nodding = true;
  double fixed = 0.0, up = 0.0, down = 0.0, rate = 1.0;
  double halfPeriod() const { return (up - down) / rate; }
  double at(double t) const {
    if (!nodding) return fixed;
    const double h = halfPeriod();
    const double ph = std::fmod(std::max(t, 0.0), 2 * h);
    return ph < h ? up - rate * ph : down + rate * (ph - h);
  }
  double velocity(double t) const {
    if (!nodding) return 0.0;
    const double h = halfPeriod();
    return std::fmod(std::max(t, 0.0), 2 * h) < h ? -rate : rate;
  }
  /// First sweep start (direction reversal) at or after t.
  double nextReversal(double t) const {
    const double h = halfPeriod();
    return std::ceil(t / h - 1e-9) * h;
  }
};

// Deterministic waypoint follower for a skid-steer base (true motion, noise free).
class Controller : public Drive {
 public:
  Controller(const std::vector<Waypoint>& path, const PlatformConfig& p, const TiltProfile& tilt,
             double halt_time)
      : path_(path), p_(p), tilt_(tilt), halt_time_(halt_time) {
    if (path_.size() >= 2) {
      x = path_[0].x;
      y = path_[0].y;
      yaw = std::atan2(path_[1].y - y, path_[1].x - x);
      k_ = 1;
    } else {
      done = true;
    }
  }
  bool step(double t, double dt) override {
    double vc = 0.0, wc = 0.0;
    if (!done) {
      if (halted_) {
        if (std::abs(v) < 1e-3 && wait_until_ < 0) {
          wait_until_ =
              tilt_.nodding ? tilt_.nextReversal(t) + tilt_.halfPeriod() + 0.05 : t + halt_time_;
        }
        if (wait_until_ >= 0 && t >= wait_until_) {
          halted_ = false;
          advance();
        }
      }
      if (!halted_ && !done) command(&vc, &wc);
    }
    const double dv = p_.max_accel * dt, dw = 3.0 * dt;
    v += std::min(std::max(vc - v, -dv), dv);
    w += std::min(std::max(wc - w, -dw), dw);
    yaw = wrap(yaw + w * dt);
    x += v * std::cos(yaw) * dt;
    y += v * std::sin(yaw) * dt;
    return true;
  }
  bool finished() const { return done && std::abs(v) < 1e-3 && std::abs(w) < 1e-3; }

  bool done = false;

 private:
  void advance() {
    ++k_;
    if (k_ >= path_.size()) done = true;
  }
  void command(double* vc, double* wc) {
    const Waypoint& a = path_[k_ - 1];
    const Waypoint& b = path_[k_];
    const double sx = b.x - a.x, sy = b.y - a.y, len = std::max(std::hypot(sx, sy), 1e-6);
    const double ux = sx / len, uy = sy / len;
    const double along = (x - a.x) * ux + (y - a.y) * uy;
    const double dist = std::hypot(b.x - x, b.y - y);
    if (along >= len - 0.02 || dist < 0.03) {
      if (b.halt) {
        halted_ = true;
        wait_until_ = -1;
      } else {
        advance();
      }
      return;
    }
    const double la = std::min(len, std::max(along, 0.0) + 0.6);
    const double lx = a.x + ux * la, ly = a.y + uy * la;
    const double e = wrap(std::atan2(ly - y, lx - x) - yaw);
    const bool stop_here = b.halt || k_ + 1 >= path_.size();
    double vmax = b.speed;
    if (stop_here) vmax = std::min(vmax, std::sqrt(2 * p_.max_accel * 0.8 * (len - along)) + 0.02);
    if (!stop_here && k_ + 1 < path_.size()) {
      // slow down before sharp corners (the next segment turns a lot)
      const Waypoint& c = path_[k_ + 1];
      const double turn = std::abs(wrap(std::atan2(c.y - b.y, c.x - b.x) - std::atan2(sy, sx)));
      if (turn > 0.5)
        vmax = std::min(vmax, std::sqrt(2 * p_.max_accel * 0.8 * (len - along)) + 0.05);
    }
    if (std::abs(e) > 0.6) {
      *vc = 0.0;
      *wc = (e > 0 ? 1 : -1) * std::min(p_.max_yaw_rate, 1.5 * std::abs(e));
    } else {
      *vc = std::min(vmax, p_.max_speed) * std::cos(e);
      *wc = std::min(std::max(2.0 * e, -p_.max_yaw_rate), p_.max_yaw_rate);
    }
  }

  const std::vector<Waypoint>& path_;
  PlatformConfig p_;
  TiltProfile tilt_;
  double halt_time_;
  size_t k_ = 0;
  bool halted_ = false;
  double wait_until_ = -1;
};

struct TruthTerrainEv {
  double stamp;
  Material m;
};
using EvData = std::variant<SimScan, SimImu, SimOdom, SimJoint, SimLocalization, TruthTerrainEv>;
struct Ev {
  double stamp;
  int order;
  uint64_t seq;
  EvData data;
};
struct EvLater {
  bool operator()(const Ev& a, const Ev& b) const {
    return std::tie(a.stamp, a.order, a.seq) > std::tie(b.stamp, b.order, b.seq);
  }
};

struct Snapshot {
  double t = 0.0;
  Eigen::Isometry3d map_T_base = Eigen::Isometry3d::Identity();
};

Eigen::Isometry3d planar(double x, double y, double yaw) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(x, y, 0);
  return t;
}

Eigen::Isometry3d lerp(const Snapshot& a, const Snapshot& b, double t) {
  const double s = b.t > a.t ? std::min(std::max((t - a.t) / (b.t - a.t), 0.0), 1.0) : 0.0;
  Eigen::Isometry3d r = Eigen::Isometry3d::Identity();
  r.translation() = (1 - s) * a.map_T_base.translation() + s * b.map_T_base.translation();
  r.linear() = Eigen::Quaterniond(a.map_T_base.rotation())
                   .slerp(s, Eigen::Quaterniond(b.map_T_base.rotation()))
                   .toRotationMatrix();
  return r;
}
}  // namespace

// ------------------------------------------------------------------ platform presets
PlatformConfig PlatformConfig::pioneer2at() { return PlatformConfig(); }

PlatformConfig PlatformConfig::powerbot() {
  PlatformConfig p;
  p.name = "powerbot";
  p.mount_x = 0.25;
  p.mount_z = 0.75;
  p.imu_z = 0.35;
  p.wheel_track = 0.60;
  p.wheelbase = 0.45;
  p.max_speed = 1.5;
  p.tilt_mode = "fixed";
  p.tilt_fixed = -20.0 * kDeg;
  return p;
}

PlatformConfig PlatformConfig::pioneerAT(double mount_height) {
  PlatformConfig p;
  p.name = "pioneer_at";
  p.mount_x = 0.15;
  p.mount_z = mount_height;
  p.imu_z = 0.2;
  p.wheel_track = 0.38;
  p.wheelbase = 0.28;
  p.max_speed = 0.7;
  p.tilt_mode = "fixed";
  p.tilt_fixed = -10.0 * kDeg;
  return p;
}

bool PlatformConfig::byName(const std::string& name, PlatformConfig* out) {
  if (name == "pioneer2at")
    *out = pioneer2at();
  else if (name == "powerbot")
    *out = powerbot();
  else if (name == "pioneer_at")
    *out = pioneerAT();
  else
    return false;
  return true;
}

bool PlatformConfig::validate(std::string* why) const {
  auto bad = [&](const std::string& w) {
    if (why) *why = "platform '" + name + "': " + w;
    return false;
  };
  if (!(mount_z > 0.05 && mount_z < 3.0)) return bad("mount_z must be in (0.05, 3) m");
  if (!std::isfinite(mount_x) || !std::isfinite(imu_x) || !std::isfinite(imu_z))
    return bad("mount offsets must be finite");
  if (!(wheel_track > 0.1 && wheelbase > 0.05)) return bad("wheel_track / wheelbase too small");
  if (!(max_speed > 0 && max_yaw_rate > 0 && max_accel > 0)) return bad("limits must be > 0");
  if (tilt_mode != "nodding" && tilt_mode != "fixed") return bad("tilt_mode: nodding|fixed");
  if (!(std::abs(tilt_fixed) < kPi / 2)) return bad("tilt_fixed must be within +-90 deg");
  if (tilt_mode == "nodding" && !(tilt_up > tilt_down && tilt_rate > 0))
    return bad("nodding needs tilt_up > tilt_down and tilt_rate > 0");
  return true;
}

bool SimConfig::validate(std::string* why) const {
  auto bad = [&](const std::string& w) {
    if (why) *why = "sim config: " + w;
    return false;
  };
  if (std::find(scenarioNames().begin(), scenarioNames().end(), scenario) == scenarioNames().end())
    return bad("unknown scenario '" + scenario + "'");
  PlatformConfig p;
  if (!platform.empty() && !PlatformConfig::byName(platform, &p))
    return bad("unknown platform '" + platform + "' (pioneer2at, powerbot, pioneer_at)");
  if (!(mount_height == 0.0 || (mount_height > 0.05 && mount_height < 3.0)))
    return bad("mount_height must be 0 (default) or in (0.05, 3) m");
  if (!(duration >= 0 && duration < 1e6)) return bad("duration must be in [0, 1e6) s");
  if (!(speed >= 0 && speed <= 3)) return bad("speed must be in [0, 3] m/s");
  for (double r : {imu_rate, odom_rate, joint_rate, localization_rate})
    if (!(r > 0 && r <= 1000)) return bad("rates must be in (0, 1000] Hz");
  for (double e :
       {odom_scale_error, odom_yaw_scale_error, odom_yaw_bias, odom_noise, localization_noise})
    if (!(e >= 0 && e < 1)) return bad("odometry / localization errors must be in [0, 1)");
  if (!(world_resolution >= 0.01 && world_resolution <= 1))
    return bad("world_resolution in [0.01, 1]");
  std::string w;
  if (sensor_file.empty() && !sensor.validate(&w)) return bad(w);
  if (canopy_file.empty() && !canopy.validate(&w)) return bad(w);
  if (!vibration.validate(&w)) return bad(w);
  return true;
}

// ------------------------------------------------------------------ simulator
struct Simulator::Impl {
  Scenario sc;
  LaserSensorConfig sensor;
  PlatformConfig platform;
  TiltProfile tilt;
  double total = 0.0;
  double internal_dt = 0.001;
};

Simulator::Simulator(const SimConfig& cfg) : cfg_(cfg) {}
Simulator::~Simulator() = default;

const World& Simulator::world() const {
  static const World empty;
  return impl_ ? impl_->sc.world : empty;
}
const LaserSensorConfig& Simulator::sensor() const {
  static const LaserSensorConfig def;
  return impl_ ? impl_->sensor : def;
}
const PlatformConfig& Simulator::platform() const {
  static const PlatformConfig def;
  return impl_ ? impl_->platform : def;
}
const ScenarioInfo& Simulator::scenario() const {
  static const ScenarioInfo def;
  return impl_ ? impl_->sc.info : def;
}
const std::vector<Waypoint>& Simulator::path() const {
  static const std::vector<Waypoint> none;
  return impl_ ? impl_->sc.path : none;
}
double Simulator::totalDuration() const { return impl_ ? impl_->total : 0.0; }

bool Simulator::init(std::string* err) {
  if (impl_) return true;
  auto fail = [&](const std::string& w) {
    if (err) *err = w;
    return false;
  };
  std::string why;
  if (!cfg_.validate(&why)) return fail(why);
  auto im = std::make_unique<Impl>();
  im->sensor = cfg_.sensor;
  if (!cfg_.sensor_file.empty() && !im->sensor.load(cfg_.sensor_file, &why)) return fail(why);
  CanopyConfig canopy = cfg_.canopy;
  if (!cfg_.canopy_file.empty() && !canopy.load(cfg_.canopy_file, &why)) return fail(why);
  if (!buildScenario(cfg_.scenario, cfg_.seed, cfg_.world_resolution, cfg_.speed, &im->sc, &why))
    return fail(why);
  im->sc.world.setCanopy(canopy);
  if (im->sc.world.applyUnmownPatches(canopy) > 0) im->sc.world.finalize();
  PlatformConfig::byName(cfg_.platform.empty() ? im->sc.info.platform : cfg_.platform,
                         &im->platform);
  if (cfg_.mount_height > 0) im->platform.mount_z = cfg_.mount_height;
  if (!im->platform.validate(&why)) return fail(why);
  im->tilt.nodding = im->platform.tilt_mode == "nodding";
  im->tilt.fixed = im->platform.tilt_fixed;
  im->tilt.up = im->platform.tilt_up;
  im->tilt.down = im->platform.tilt_down;
  im->tilt.rate = im->platform.tilt_rate;
  im->internal_dt = 1.0 / cfg_.vibration.internal_rate;
  // Dry run of the (noise-free, deterministic) controller: the exact length of the run.
  Controller c(im->sc.path, im->platform, im->tilt, im->sc.info.halt_time);
  const double limit = 3.0 * im->sc.info.path_length / 0.1 + 600.0;
  double t = 0.0;
  const double dt = im->internal_dt;
  for (long k = 0; !c.finished() && t < limit; ++k) {
    t = k * dt;
    c.step(t, dt);
  }
  im->total = t + 1.0;
  if (cfg_.duration > 0) im->total = std::min(im->total, cfg_.duration);
  impl_ = std::move(im);
  return true;
}

bool Simulator::run(SimSink& sink, const std::function<void(double, double)>& progress,
                    std::string* err) {
  return runDriven(sink, nullptr, progress, err);
}

bool Simulator::runDriven(SimSink& sink, Drive* drive,
                          const std::function<void(double, double)>& progress, std::string* err) {
  if (!init(err)) return false;
  const Impl& im = *impl_;
  const World& world = im.sc.world;
  const LaserSensorConfig& S = im.sensor;
  const PlatformConfig& P = im.platform;
  const double dt = im.internal_dt;
  // A live drive runs until it says stop.
  const double total = drive ? std::numeric_limits<double>::infinity() : im.total;

  std::mt19937_64 rng_odom(streamSeed(cfg_.seed, 1)), rng_laser(streamSeed(cfg_.seed, 2)),
      rng_imu(streamSeed(cfg_.seed, 3)), rng_loc(streamSeed(cfg_.seed, 4));
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double odom_scale = 1.0 + cfg_.odom_scale_error * n01(rng_odom);
  const double odom_wscale = 1.0 + cfg_.odom_yaw_scale_error * n01(rng_odom);
  const double odom_wbias = cfg_.odom_yaw_bias * n01(rng_odom);
  const double range_bias = S.range_bias_sigma * n01(rng_laser);

  SimPlatformInfo info;
  info.name = P.name;
  info.base_T_tilt.translation() = Eigen::Vector3d(P.mount_x, 0, P.mount_z);
  info.base_T_imu.translation() = Eigen::Vector3d(P.imu_x, 0, P.imu_z);
  info.wheel_track = P.wheel_track;
  info.wheelbase = P.wheelbase;
  info.tilt_mode = P.tilt_mode;
  sink.onPlatform(info);

  Controller scripted(im.sc.path, P, im.tilt, im.sc.info.halt_time);
  Drive& ctl = drive ? *drive : scripted;
  VibrationModel vib(cfg_.vibration, P.wheelbase, streamSeed(cfg_.seed, 5));
  const double start_yaw = ctl.yaw;

  std::vector<Ev> heap;
  uint64_t seq = 0;
  auto push = [&](double stamp, int order, EvData&& d) {
    heap.push_back(Ev{stamp, order, seq++, std::move(d)});
    std::push_heap(heap.begin(), heap.end(), EvLater());
  };
  auto flush = [&](double upto) {
    while (!heap.empty() && heap.front().stamp <= upto) {
      std::pop_heap(heap.begin(), heap.end(), EvLater());
      Ev e = std::move(heap.back());
      heap.pop_back();
      switch (e.data.index()) {
        case 0:
          sink.onScan(std::get<0>(e.data));
          break;
        case 1:
          sink.onImu(std::get<1>(e.data));
          break;
        case 2:
          sink.onOdom(std::get<2>(e.data));
          break;
        case 3:
          sink.onJoint(std::get<3>(e.data));
          break;
        case 4:
          sink.onLocalization(std::get<4>(e.data));
          break;
        case 5: {
          const auto& te = std::get<5>(e.data);
          sink.onTruthTerrain(te.stamp, te.m);
          break;
        }
      }
    }
  };

  // state
  double ox = 0, oy = 0, oyaw = 0;  // odometry (odom frame)
  double vm = 0, wm = 0;
  Eigen::Vector3d loc_err = Eigen::Vector3d::Zero();  // SLAM error (x, y, yaw)
  long n_imu = 0, n_odom = 0, n_joint = 0, n_loc = 0, n_scan = 0;
  double acc_az = 0, acc_pr = 0, acc_rr = 0;
  int acc_n = 0;
  double prev_v = 0;
  Snapshot snap_a, snap_b;
  bool have_a = false;
  const int beams = S.beams;
  const double tinc = S.timeIncrement();
  const double scan_span = tinc * (beams - 1);
  double next_progress = 0.0;

  auto basePose = [&](double x, double y, double yaw) {
    const double c = std::cos(yaw), s = std::sin(yaw);
    const double hb = 0.5 * P.wheelbase, ht = 0.5 * P.wheel_track;
    auto sup = [&](double fx, double fy) {
      return world.supportAt(x + c * fx - s * fy, y + s * fx + c * fy);
    };
    const double fl = sup(hb, ht), fr = sup(hb, -ht), rl = sup(-hb, ht), rr = sup(-hb, -ht);
    const double z = 0.25 * (fl + fr + rl + rr);
    const double pitch = std::atan2(rl + rr - fl - fr, 2 * P.wheelbase) + vib.pitch();
    const double roll = std::atan2(fl + rl - fr - rr, 2 * P.wheel_track) + vib.roll();
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
    t.translation() = Eigen::Vector3d(x, y, z);
    return t;
  };

  auto makeScan = [&](double stamp) {
    SimScan s;
    LaserScan& L = s.scan;
    L.stamp = stamp;
    L.angle_min = S.angleMin();
    L.angle_increment = S.angleIncrement();
    L.time_increment = tinc;
    L.scan_time = S.scanTime();
    L.range_min = S.range_min;
    L.range_max = S.range_max;
    L.ranges.assign(beams, std::numeric_limits<float>::infinity());
    L.intensities.assign(beams, 0.f);
    s.tilt = im.tilt.at(stamp);
    s.truth_material.assign(beams, Material::None);
    s.truth_range.assign(beams, std::numeric_limits<float>::quiet_NaN());
    s.truth_incidence.assign(beams, std::numeric_limits<float>::quiet_NaN());
    s.truth_mixed_footprint.assign(beams, 0);
    std::vector<double> exp_rem(beams, 0.0), rng_true(beams, -1.0);
    for (int i = 0; i < beams; ++i) {
      const double tb = stamp + i * tinc;
      const Eigen::Isometry3d map_T_laser =
          lerp(snap_a, snap_b, tb) * info.base_T_tilt * tiltToLaser(im.tilt.at(tb));
      const double a = L.angle_min + i * L.angle_increment;
      const Eigen::Vector3d d = map_T_laser.linear() * Eigen::Vector3d(std::cos(a), std::sin(a), 0);
      RayHit h;
      if (!world.raycast(map_T_laser.translation(), d, S.range_max, &h)) continue;
      const double inc = std::acos(std::min(1.0, std::abs(h.normal.dot(d))));
      s.truth_material[i] = h.material;
      s.truth_range[i] = static_cast<float>(h.range);
      s.truth_incidence[i] = static_cast<float>(inc);
      const FootprintEcho echo = footprintEcho(world, S, map_T_laser.translation(), d, h, inc);
      if (echo.power < S.min_power) continue;  // too little light came back: no return
      s.truth_mixed_footprint[i] = echo.mixed ? 1 : 0;
      rng_true[i] = echo.range;
      exp_rem[i] = remissionFromPower(S, echo.power);
    }
    // mixed pixels: the footprint straddles a depth edge between neighbouring beams
    const double p_mix =
        std::min(0.5, S.beam_divergence_deg * kDeg / std::max(L.angle_increment, 1e-9));
    std::vector<double> r_out = rng_true, i_out = exp_rem;
    for (int i = 0; i + 1 < beams; ++i) {
      if (!(rng_true[i] > 0 && rng_true[i + 1] > 0)) continue;
      const double jump = std::abs(rng_true[i] - rng_true[i + 1]);
      if (jump <= S.mixed_pixel_min_jump) continue;
      // A slanted but continuous surface (ground at grazing incidence) has large range steps
      // between beams too; only a break in the range profile is a depth edge.
      if (i > 0 && rng_true[i - 1] > 0 &&
          std::abs(rng_true[i + 1] - (2 * rng_true[i] - rng_true[i - 1])) <=
              S.mixed_pixel_min_jump + 0.2 * jump)
        continue;
      if (u01(rng_laser) < p_mix) {
        const double wgt = u01(rng_laser);
        r_out[i] = wgt * rng_true[i] + (1 - wgt) * rng_true[i + 1];
        i_out[i] = wgt * exp_rem[i] + (1 - wgt) * exp_rem[i + 1];
      }
    }
    for (int i = 0; i < beams; ++i) {
      if (r_out[i] <= 0) continue;
      if (u01(rng_laser) < S.dropout_probability) {
        L.ranges[i] = std::numeric_limits<float>::quiet_NaN();
        continue;
      }
      double r = r_out[i] + range_bias + S.range_noise_sigma * n01(rng_laser);
      if (S.range_resolution > 0) r = std::round(r / S.range_resolution) * S.range_resolution;
      if (r < S.range_min) {
        L.ranges[i] = -std::numeric_limits<float>::infinity();
        continue;
      }
      if (r > S.range_max) continue;
      L.ranges[i] = static_cast<float>(r);
      L.intensities[i] = noisyRemission(S, i_out[i], rng_laser);
    }
    return s;
  };

  const double latency = 0.05;
  const long nticks = drive ? std::numeric_limits<long>::max() - 1
                            : static_cast<long>(std::ceil(total / dt));
  for (long k = 0; k <= nticks; ++k) {
    const double t = k * dt;
    if (!ctl.step(t, dt)) return true;
    const Material under = world.materialAt(ctl.x, ctl.y);
    vib.step(dt, ctl.v, ctl.w, under);
    acc_az += vib.verticalAccel();
    acc_pr += vib.pitchRate();
    acc_rr += vib.rollRate();
    ++acc_n;
    // odometry integration (measured speeds, drifting)
    vm = ctl.v * odom_scale + (std::abs(ctl.v) > 1e-4 ? cfg_.odom_noise * n01(rng_odom) : 0.0);
    wm = ctl.w * odom_wscale + (std::abs(ctl.v) + std::abs(ctl.w) > 1e-4 ? odom_wbias : 0.0);
    oyaw = wrap(oyaw + wm * dt);
    ox += vm * std::cos(oyaw) * dt;
    oy += vm * std::sin(oyaw) * dt;
    const Eigen::Isometry3d map_T_base = basePose(ctl.x, ctl.y, ctl.yaw);

    // scans: snapshot the pose at the scan start and after its last beam, interpolate beams
    if (cfg_.laser) {
      const double ts = n_scan * S.scanTime();
      if (!have_a && t + 1e-12 >= ts) {
        snap_a.t = t;
        snap_a.map_T_base = map_T_base;
        have_a = true;
      }
      if (have_a && t + 1e-12 >= ts + scan_span) {
        snap_b.t = t;
        snap_b.map_T_base = map_T_base;
        if (ts <= total) push(ts, 0, makeScan(ts));
        ++n_scan;
        have_a = false;
      }
    }
    if (t + 1e-9 >= n_imu / cfg_.imu_rate) {
      const double ts = n_imu / cfg_.imu_rate;
      SimImu m;
      m.stamp = ts;
      const double az = acc_n ? acc_az / acc_n : 0.0;
      const double ax = (ctl.v - prev_v) * cfg_.imu_rate;
      prev_v = ctl.v;
      const Eigen::Matrix3d R = map_T_base.rotation();
      const Eigen::Vector3d g_body = R.transpose() * Eigen::Vector3d(0, 0, 9.81);
      m.linear_acceleration = g_body + Eigen::Vector3d(ax, ctl.v * ctl.w, az);
      m.linear_acceleration +=
          cfg_.vibration.accel_noise * Eigen::Vector3d(n01(rng_imu), n01(rng_imu), n01(rng_imu));
      m.angular_velocity =
          Eigen::Vector3d(acc_n ? acc_rr / acc_n : 0, acc_n ? acc_pr / acc_n : 0, ctl.w) +
          cfg_.vibration.gyro_noise * Eigen::Vector3d(n01(rng_imu), n01(rng_imu), n01(rng_imu));
      Eigen::Matrix3d Ro =
          Eigen::AngleAxisd(-start_yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R;
      m.orientation = Eigen::Quaterniond(Ro).normalized();
      acc_az = acc_pr = acc_rr = 0;
      acc_n = 0;
      push(ts, 1, m);
      push(ts, 5, TruthTerrainEv{ts, under});
      ++n_imu;
    }
    if (t + 1e-9 >= n_odom / cfg_.odom_rate) {
      const double ts = n_odom / cfg_.odom_rate;
      SimOdom o;
      o.stamp = ts;
      o.odom_T_base = planar(ox, oy, oyaw);
      o.v = vm;
      o.w = wm;
      push(ts, 2, o);
      ++n_odom;
    }
    if (t + 1e-9 >= n_joint / cfg_.joint_rate) {
      const double ts = n_joint / cfg_.joint_rate;
      SimJoint j;
      j.stamp = ts;
      j.tilt = im.tilt.at(ts);
      j.velocity = im.tilt.velocity(ts);
      push(ts, 3, j);
      ++n_joint;
    }
    if (t + 1e-9 >= n_loc / cfg_.localization_rate) {
      const double ts = n_loc / cfg_.localization_rate;
      // SLAM error: slowly varying (first-order Gauss-Markov, ~5 s correlation)
      const double a = std::exp(-1.0 / (5.0 * cfg_.localization_rate));
      const double q = std::sqrt(1 - a * a);
      loc_err.x() = a * loc_err.x() + q * cfg_.localization_noise * n01(rng_loc);
      loc_err.y() = a * loc_err.y() + q * cfg_.localization_noise * n01(rng_loc);
      loc_err.z() =
          a * loc_err.z() + q * 0.3 * kDeg * (cfg_.localization_noise / 0.02) * n01(rng_loc);
      Eigen::Isometry3d est = map_T_base;
      est.translation() += Eigen::Vector3d(loc_err.x(), loc_err.y(), 0);
      est.linear() = Eigen::AngleAxisd(loc_err.z(), Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                     est.linear();
      SimLocalization l;
      l.stamp = ts;
      l.map_T_odom = est * planar(ox, oy, oyaw).inverse();
      l.map_T_base_true = map_T_base;
      push(ts, 4, l);
      ++n_loc;
    }
    flush(t - latency);
    if (progress && t >= next_progress) {
      progress(t, total);
      next_progress += 1.0;
    }
  }
  flush(std::numeric_limits<double>::infinity());
  if (progress) progress(total, total);
  return true;
}

}  // namespace sim
}  // namespace vegetation_nav
