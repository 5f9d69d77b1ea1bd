#include "vegetation_nav/core/sim/sensor_model.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>
#include <vector>

#include "vegetation_nav/core/io/key_value_file.hpp"
#include "vegetation_nav/core/sim/world.hpp"

namespace vegetation_nav {
namespace sim {

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;

MaterialOptics makeOptics(double rho, double var, double n, double retro = 0.0, double spec = 0.0,
                          double wet_dark = 0.0) {
  MaterialOptics o;
  o.reflectance = rho;
  o.variation = var;
  o.incidence_exponent = n;
  o.retro = retro;
  o.specular = spec;
  o.wet_darkening = wet_dark;
  return o;
}

// All numeric keys of a sensor config with pointers into it (keeps load / toString symmetric).
std::vector<std::pair<std::string, double*>> numericKeys(LaserSensorConfig* s) {
  std::vector<std::pair<std::string, double*>> k = {
      {"wavelength_nm", &s->wavelength_nm},
      {"fov_deg", &s->fov_deg},
      {"scan_rate_hz", &s->scan_rate_hz},
      {"mirror_fov_deg", &s->mirror_fov_deg},
      {"range_min", &s->range_min},
      {"range_max", &s->range_max},
      {"range_noise_sigma", &s->range_noise_sigma},
      {"range_bias_sigma", &s->range_bias_sigma},
      {"range_resolution", &s->range_resolution},
      {"dropout_probability", &s->dropout_probability},
      {"min_power", &s->min_power},
      {"beam_divergence_deg", &s->beam_divergence_deg},
      {"mixed_pixel_min_jump", &s->mixed_pixel_min_jump},
      {"footprint_max_step", &s->footprint_max_step},
      {"near_range", &s->near_range},
      {"near_exponent", &s->near_exponent},
      {"near_floor", &s->near_floor},
      {"remission_max", &s->remission_max},
      {"remission_gain", &s->remission_gain},
      {"remission_noise", &s->remission_noise},
      {"remission_floor", &s->remission_floor},
  };
  for (int m = 1; m < static_cast<int>(Material::Count); ++m) {
    MaterialOptics& o = s->optics[m];
    const std::string p = std::string(materialName(static_cast<Material>(m))) + ".";
    k.emplace_back(p + "reflectance", &o.reflectance);
    k.emplace_back(p + "variation", &o.variation);
    k.emplace_back(p + "incidence_exponent", &o.incidence_exponent);
    k.emplace_back(p + "retro", &o.retro);
    k.emplace_back(p + "specular", &o.specular);
    k.emplace_back(p + "specular_width", &o.specular_width);
    k.emplace_back(p + "wet_darkening", &o.wet_darkening);
  }
  return k;
}
}  // namespace

LaserSensorConfig::LaserSensorConfig() {
  // Near-IR (905 nm) reflectances: see docs/simulator.md (spectral libraries, SICK remission
  // scale). Exponent < 1 = volume scattering (canopy), 1 = Lambertian.
  of(Material::None) = makeOptics(0.0, 0.0, 1.0);
  of(Material::Asphalt) = makeOptics(0.12, 0.35, 0.8, 0.0, 0.8, 0.45);
  of(Material::ConcreteTile) = makeOptics(0.24, 0.12, 1.0, 0.0, 0.4, 0.35);
  of(Material::TileJointGrass) = makeOptics(0.42, 0.12, 0.35);
  of(Material::Paint) = makeOptics(0.60, 0.15, 1.0, 1.2, 0.3, 0.2);
  of(Material::Grass) = makeOptics(0.50, 0.16, 0.3);
  of(Material::DryGrass) = makeOptics(0.38, 0.12, 0.4);
  of(Material::Curb) = makeOptics(0.30, 0.15, 1.0, 0.0, 0.3, 0.35);
  of(Material::Wall) = makeOptics(0.35, 0.30, 1.0);
  of(Material::TreeTrunk) = makeOptics(0.30, 0.20, 0.8);
  of(Material::Bush) = makeOptics(0.45, 0.15, 0.3);
  of(Material::Box) = makeOptics(0.35, 0.20, 1.0);
  of(Material::Column) = makeOptics(0.40, 0.15, 1.0);
  of(Material::Soil) = makeOptics(0.20, 0.20, 0.8, 0.0, 0.2, 0.4);
  min_power = 0.001;
}

double LaserSensorConfig::angleMin() const { return -0.5 * fov_deg * kDeg; }
double LaserSensorConfig::angleIncrement() const {
  return beams > 1 ? fov_deg * kDeg / (beams - 1) : 0.0;
}
double LaserSensorConfig::timeIncrement() const {
  return scanTime() * (angleIncrement() / kDeg) / mirror_fov_deg;
}

bool LaserSensorConfig::validate(std::string* why) const {
  auto bad = [&](const std::string& w) {
    if (why) *why = "sensor config '" + name + "': " + w;
    return false;
  };
  if (beams < 2 || beams > 10000) return bad("beams must be in [2, 10000]");
  if (!(fov_deg > 0 && fov_deg <= 360)) return bad("fov_deg must be in (0, 360]");
  if (!(scan_rate_hz > 0 && scan_rate_hz <= 1000)) return bad("scan_rate_hz must be in (0, 1000]");
  if (!(mirror_fov_deg >= fov_deg)) return bad("mirror_fov_deg must be >= fov_deg");
  if (!(range_min >= 0 && range_max > range_min)) return bad("need 0 <= range_min < range_max");
  if (!(range_noise_sigma >= 0 && range_bias_sigma >= 0 && range_resolution >= 0))
    return bad("range noise / resolution must be >= 0");
  if (!(dropout_probability >= 0 && dropout_probability < 1)) return bad("dropout in [0,1)");
  if (!(min_power >= 0)) return bad("min_power must be >= 0");
  if (!(beam_divergence_deg >= 0 && mixed_pixel_min_jump > 0)) return bad("mixed pixel params");
  if (!(footprint_max_step >= 0 && footprint_max_step <= 1))
    return bad("footprint_max_step must be in [0, 1] m");
  if (!(near_range > 0 && near_exponent > 2)) return bad("need near_range > 0, near_exponent > 2");
  if (!(near_floor >= 0 && near_floor < 1)) return bad("near_floor must be in [0, 1)");
  if (!(remission_max > 0 && remission_gain > 0)) return bad("remission_max, _gain must be > 0");
  if (!(remission_noise >= 0 && remission_floor >= 0)) return bad("remission noise must be >= 0");
  for (int m = 1; m < static_cast<int>(Material::Count); ++m) {
    const MaterialOptics& o = optics[m];
    const std::string n = materialName(static_cast<Material>(m));
    if (!(o.reflectance >= 0 && o.reflectance <= 1)) return bad(n + ".reflectance not in [0,1]");
    if (!(o.variation >= 0 && o.variation < 1)) return bad(n + ".variation not in [0,1)");
    if (!(o.incidence_exponent > 0 && o.incidence_exponent <= 4))
      return bad(n + ".incidence_exponent not in (0,4]");
    if (!(o.retro >= 0 && o.specular >= 0 && o.specular_width > 0))
      return bad(n + ": retro/specular must be >= 0, specular_width > 0");
    if (!(o.wet_darkening >= 0 && o.wet_darkening < 1)) return bad(n + ".wet_darkening in [0,1)");
  }
  return true;
}

bool LaserSensorConfig::parse(const std::string& text, std::string* err) {
  KeyValueFile f;
  if (!f.parse(text, err)) return false;
  LaserSensorConfig next = *this;
  auto keys = numericKeys(&next);
  std::string e;
  for (const auto& kv : f.values()) {
    const std::string& key = kv.first;
    if (key == "name") {
      if (!f.getString(key, &next.name, &e)) goto fail;
      continue;
    }
    if (key == "beams") {
      long b;
      if (!f.getInt(key, &b, &e)) goto fail;
      next.beams = static_cast<int>(std::max(-1L, std::min(b, 1000000L)));
      continue;
    }
    {
      auto it =
          std::find_if(keys.begin(), keys.end(),
                       [&](const std::pair<std::string, double*>& p) { return p.first == key; });
      if (it == keys.end()) {
        e = "unknown key '" + key + "'";
        goto fail;
      }
      if (!f.getDouble(key, it->second, &e)) goto fail;
    }
  }
  if (!next.validate(&e)) goto fail;
  *this = next;
  return true;
fail:
  if (err) *err = e;
  return false;
}

bool LaserSensorConfig::load(const std::string& path, std::string* err) {
  KeyValueFile f;
  std::string e;
  if (!f.load(path, &e)) {
    if (err) *err = e;
    return false;
  }
  if (!parse(f.toString(), &e)) {
    if (err) *err = path + ": " + e;
    return false;
  }
  return true;
}

std::string LaserSensorConfig::toString() const {
  LaserSensorConfig copy = *this;
  std::ostringstream os;
  os.precision(10);
  os << "name: " << name << "\nbeams: " << beams << "\n";
  for (const auto& kv : numericKeys(&copy)) os << kv.first << ": " << *kv.second << "\n";
  return os.str();
}

double effectiveReflectance(const MaterialOptics& o, double incidence, double variation,
                            double wetness) {
  const double a = std::min(std::max(std::abs(incidence), 0.0), 0.5 * 3.14159265358979);
  const double c = std::cos(a);
  double rho =
      o.reflectance * (1.0 + o.variation * (2.0 * std::min(std::max(variation, 0.0), 1.0) - 1.0));
  // Only the wettest part of the wetness field is actually wet (puddles after rain).
  double wet = std::min(std::max((wetness - 0.65) / 0.2, 0.0), 1.0);
  wet = wet * wet * (3 - 2 * wet);
  rho *= 1.0 - o.wet_darkening * wet;
  double g = std::pow(std::max(c, 0.0), o.incidence_exponent) * rho;
  g += o.retro * std::sqrt(std::max(c, 0.0));
  g += o.specular * wet * std::exp(-(a / o.specular_width) * (a / o.specular_width));
  return g;
}

double nearRangeResponse(const LaserSensorConfig& s, double range) {
  if (!(range > 0)) return 0.0;
  const double x = range / s.near_range;
  const double q = std::pow(x, s.near_exponent);
  // The floor grows as R^2 up to Rn, so the received power (N / R^2) stays flat close to the
  // scanner instead of rising again as 1/R^2 below the response's knee.
  return s.near_floor * std::min(1.0, x * x) + (1.0 - s.near_floor) * q / (1.0 + q);
}

double relativePower(const LaserSensorConfig& s, double reflectance_eff, double range) {
  if (!(range > 0)) return 0.0;
  // normalised so that a white Lambertian target at normal incidence at Rn gives 1
  return reflectance_eff * nearRangeResponse(s, range) * 2.0 * s.near_range * s.near_range /
         (range * range);
}

double remissionFromPower(const LaserSensorConfig& s, double p) {
  return s.remission_max * (1.0 - std::exp(-s.remission_gain * std::max(p, 0.0)));
}

double expectedRemission(const LaserSensorConfig& s, Material m, double range, double incidence,
                         double variation, double wetness) {
  return remissionFromPower(
      s, relativePower(s, effectiveReflectance(s.of(m), incidence, variation, wetness), range));
}

float noisyRemission(const LaserSensorConfig& s, double expected, std::mt19937_64& rng) {
  std::normal_distribution<double> n01(0.0, 1.0);
  double v = expected * (1.0 + s.remission_noise * n01(rng)) + s.remission_floor * n01(rng);
  v = std::min(std::max(std::round(v), 0.0), s.remission_max);
  return static_cast<float>(v);
}

}  // namespace sim
}  // namespace vegetation_nav
