// SvmClassifier model files: <prefix>.model, a plain libsvm model read by our own parser
// (libsvm's loader trusts the counts in the file, CVE-2020-28975), and <prefix>.meta, a flat
// `key: value` file read and written through KeyValueFile like every metadata file.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <set>

#include "svm_impl.hpp"
#include "vegetation_nav/core/io/atomic_file.hpp"
#include "vegetation_nav/core/io/key_value_file.hpp"
#include "vegetation_nav/core/learning/svm.hpp"

namespace vegetation_nav {
namespace {

using svm_detail::gammaFromLog2L;
using svm_detail::kMaxDims;
using svm_detail::setErr;

constexpr int kMetaVersion = 1;
// A model with transformed features (scale_asinh) is version 2: a reader of version 1 would
// take it for a linear one and answer wrongly, so it must refuse it instead.
constexpr int kMetaVersionTransformed = 2;
constexpr const char* kMetaFormat = "vegetation_nav_svm";

/// The keys save() writes itself; callers' metadata may not use them.
const std::set<std::string>& reservedKeys() {
  static const std::set<std::string> keys = {
      "format",         "version",         "dims",        "scale_min",
      "scale_max",      "platt_a",         "platt_b",     "log2_l",
      "log2_c",         "gamma",           "cv_accuracy", "training_samples",
      "search_samples", "support_vectors", "grid_points", "platt_sign_disagreements",
      "cv_log_loss"};
  return keys;
}

std::string fmt(double v) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

// ---- text parsing helpers (never throw, never read out of bounds) --------------------------
bool parseDouble(const std::string& s, double* v) {
  if (s.empty() || s.size() > 64) return false;
  char* end = nullptr;
  errno = 0;
  double d = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || !std::isfinite(d)) return false;
  *v = d;
  return true;
}
bool parseLong(const std::string& s, long long* v) {
  if (s.empty() || s.size() > 20) return false;
  char* end = nullptr;
  errno = 0;
  long long d = std::strtoll(s.c_str(), &end, 10);
  if (end != s.c_str() + s.size() || errno == ERANGE) return false;
  *v = d;
  return true;
}
std::vector<std::string> splitWs(const std::string& s) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r')) ++i;
    std::size_t b = i;
    while (i < s.size() && s[i] != ' ' && s[i] != '\t' && s[i] != '\r') ++i;
    if (i > b) out.push_back(s.substr(b, i - b));
  }
  return out;
}
std::vector<std::string> splitLines(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t b = 0;
  while (b < text.size()) {
    std::size_t e = text.find('\n', b);
    if (e == std::string::npos) e = text.size();
    lines.push_back(text.substr(b, e - b));
    b = e + 1;
  }
  return lines;
}

/// 1-based line of `key:` in a key: value text (0 if absent), so that an error about a
/// value names its line although KeyValueFile keeps only the values.
std::size_t lineOfKey(const std::string& text, const std::string& key) {
  const std::vector<std::string> lines = splitLines(text);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::string& l = lines[i];
    const std::size_t b = l.find_first_not_of(" \t");
    if (b == std::string::npos || l.compare(b, key.size(), key) != 0) continue;
    const std::size_t c = l.find_first_not_of(" \t", b + key.size());
    if (c != std::string::npos && l[c] == ':') return i + 1;
  }
  return 0;
}

/// The text to store for a metadata value so that KeyValueFile reads `v` back exactly: as is,
/// or quoted when it holds a '#' (comment), surrounding blanks or quotes. False if neither
/// quoting round-trips (a value with both quote characters and a '#').
bool encodeValue(const std::string& v, std::string* out) {
  for (const std::string& c : {v, "\"" + v + "\"", "'" + v + "'"}) {
    KeyValueFile probe;
    std::string ignored;
    if (probe.parse("k: " + c + "\n", &ignored) && probe.values().size() == 1 &&
        probe.values().begin()->second == v) {
      *out = c;
      return true;
    }
  }
  return false;
}

std::string joinDoubles(const std::vector<double>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? " " : "") + fmt(v[i]);
  return s;
}

/// Parses both texts; error messages start with the file name (model_name / meta_name) and,
/// where one line is at fault, its number.
std::unique_ptr<SvmClassifier::Impl> parseModelFiles(
    const std::string& model_text, const std::string& meta_text, const std::string& model_name,
    const std::string& meta_name, std::map<std::string, std::string>* metadata, std::string* err);

}  // namespace

// ---------------------------------------------------------------------------------------------
bool SvmClassifier::save(const std::string& prefix,
                         const std::map<std::string, std::string>& metadata,
                         std::string* err) const {
  const Impl& m = *impl_;
  KeyValueFile meta;
  for (const auto& kv : metadata) {
    if (reservedKeys().count(kv.first)) {
      setErr(err, "metadata key '" + kv.first + "' is reserved");
      return false;
    }
    if (kv.first.empty() ||
        kv.first.find_first_not_of(
            "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_") !=
            std::string::npos) {
      setErr(err, "metadata key '" + kv.first + "' must be [A-Za-z0-9_]+");
      return false;
    }
    if (kv.second.find('\n') != std::string::npos || kv.second.find('\r') != std::string::npos) {
      setErr(err, "metadata value of '" + kv.first + "' must be a single line");
      return false;
    }
    std::string stored;
    if (!encodeValue(kv.second, &stored)) {
      setErr(err, "metadata value of '" + kv.first +
                      "' cannot be stored (holds '#' and both quote characters)");
      return false;
    }
    meta.set(kv.first, stored);
  }
  std::string model;
  model += "svm_type c_svc\nkernel_type rbf\ngamma " + fmt(m.gamma) + "\nnr_class 2\ntotal_sv " +
           std::to_string(m.l) + "\nrho " + fmt(m.rho) + "\nlabel " + std::to_string(m.label[0]) +
           " " + std::to_string(m.label[1]) + "\nnr_sv " + std::to_string(m.nsv[0]) + " " +
           std::to_string(m.nsv[1]) + "\nSV\n";
  for (std::size_t i = 0; i < m.l; ++i) {
    model += fmt(m.coef_raw[i]);
    for (std::size_t j = 0; j < m.dims; ++j)
      model += " " + std::to_string(j + 1) + ":" + fmt(m.sv_dense[i * m.dims + j]);
    model += "\n";
  }
  bool transformed = false;
  for (std::size_t j = 0; j < m.dims; ++j) transformed = transformed || !m.scaling.linear(j);
  meta.set("format", std::string(kMetaFormat));
  meta.set("version", std::to_string(transformed ? kMetaVersionTransformed : kMetaVersion));
  meta.set("dims", std::to_string(m.dims));
  // Space-separated lists, as version 1 has always written them (older readers keep working).
  meta.set("scale_min", joinDoubles(m.scaling.min));
  meta.set("scale_max", joinDoubles(m.scaling.max));
  if (transformed) meta.set("scale_asinh", joinDoubles(m.scaling.asinh_scale));
  meta.set("platt_a", m.platt_a);
  meta.set("platt_b", m.platt_b);
  meta.set("log2_l", m.log2_l);
  meta.set("log2_c", m.log2_c);
  meta.set("gamma", m.gamma);
  meta.set("cv_accuracy", m.cv_accuracy);
  if (std::isfinite(m.cv_log_loss)) meta.set("cv_log_loss", m.cv_log_loss);
  meta.set("training_samples", std::to_string(m.training_samples));
  meta.set("search_samples", std::to_string(m.search_samples));
  meta.set("support_vectors", std::to_string(m.l));
  meta.set("grid_points", std::to_string(m.grid.size()));
  meta.set("platt_sign_disagreements", std::to_string(m.disagreements));
  // The model first: a reader that finds the new meta finds the model it describes.
  return writeFileAtomic(prefix + ".model", model, err) && meta.save(prefix + ".meta", err);
}

std::unique_ptr<SvmClassifier> SvmClassifier::load(const std::string& prefix, std::string* err,
                                                   std::map<std::string, std::string>* metadata) {
  std::string model_text, meta_text, why;
  if (!readFile(prefix + ".meta", &meta_text, &why) ||
      !readFile(prefix + ".model", &model_text, &why)) {
    setErr(err, "SVM model '" + prefix + "': " + why);
    return nullptr;
  }
  std::unique_ptr<Impl> impl =
      parseModelFiles(model_text, meta_text, prefix + ".model", prefix + ".meta", metadata, err);
  if (!impl) return nullptr;
  std::unique_ptr<SvmClassifier> clf(new SvmClassifier);
  clf->impl_ = std::move(impl);
  return clf;
}

std::unique_ptr<SvmClassifier> SvmClassifier::loadFromStrings(
    const std::string& model_text, const std::string& meta_text, std::string* err,
    std::map<std::string, std::string>* metadata) {
  std::unique_ptr<Impl> impl =
      parseModelFiles(model_text, meta_text, "model", "meta", metadata, err);
  if (!impl) return nullptr;
  std::unique_ptr<SvmClassifier> clf(new SvmClassifier);
  clf->impl_ = std::move(impl);
  return clf;
}

namespace {

std::unique_ptr<SvmClassifier::Impl> parseModelFiles(
    const std::string& model_text, const std::string& meta_text, const std::string& model_name,
    const std::string& meta_name, std::map<std::string, std::string>* metadata, std::string* err) {
  using Impl = SvmClassifier::Impl;
  auto fail = [&](const std::string& msg) -> std::unique_ptr<Impl> {
    setErr(err, msg);
    return nullptr;
  };
  // An error about a meta value, at the line of its key.
  auto failMeta = [&](const char* key, const std::string& msg) {
    const std::size_t line = lineOfKey(meta_text, key);
    return fail(meta_name + (line ? ": line " + std::to_string(line) : std::string()) + ": " + msg);
  };
  // Our writer ends every line with '\n': a missing final newline means a cut-off file whose
  // last number may still parse.
  if (meta_text.empty() || meta_text.back() != '\n')
    return fail(meta_name + ": empty or not ending in a newline (truncated?)");
  if (model_text.empty() || model_text.back() != '\n')
    return fail(model_name + ": empty or not ending in a newline (truncated?)");

  // ---- meta ----
  KeyValueFile meta;
  std::string why;
  if (!meta.parse(meta_text, &why)) return fail(meta_name + ": " + why);
  std::string v;
  if (!meta.getString("format", &v, &why))
    return fail(meta_name + ": no 'format' key (not a vegetation_nav model?)");
  if (v != kMetaFormat) return failMeta("format", "format is '" + v + "', expected " + kMetaFormat);
  long ver = 0;
  if (!meta.getInt("version", &ver, &why)) return failMeta("version", why);
  if (ver != kMetaVersion && ver != kMetaVersionTransformed)
    return failMeta("version", "version " + std::to_string(ver) + " not supported (expected " +
                                   std::to_string(kMetaVersion) + " or " +
                                   std::to_string(kMetaVersionTransformed) + ")");
  long dims = 0;
  if (!meta.getInt("dims", &dims, &why) || dims < 1 || dims > static_cast<long>(kMaxDims))
    return failMeta("dims", "'dims' missing or not in [1, 4096]");
  std::unique_ptr<Impl> impl(new Impl);
  Impl& m = *impl;
  m.dims = static_cast<std::size_t>(dims);
  auto vec = [&](const char* key, std::vector<double>* out) {
    std::string s;
    if (!meta.getString(key, &s, nullptr)) return false;
    const std::vector<std::string> tok = splitWs(s);
    if (tok.size() != m.dims) return false;
    out->resize(m.dims);
    for (std::size_t j = 0; j < m.dims; ++j)
      if (!parseDouble(tok[j], &(*out)[j])) return false;
    return true;
  };
  if (!vec("scale_min", &m.scaling.min))
    return failMeta("scale_min",
                    "'scale_min' missing or not " + std::to_string(dims) + " finite numbers");
  if (!vec("scale_max", &m.scaling.max))
    return failMeta("scale_max",
                    "'scale_max' missing or not " + std::to_string(dims) + " finite numbers");
  for (std::size_t j = 0; j < m.dims; ++j)
    if (m.scaling.min[j] > m.scaling.max[j])
      return failMeta("scale_max", "scale_min > scale_max for feature " + std::to_string(j + 1));
  if (meta.has("scale_asinh") != (ver == kMetaVersionTransformed))
    return failMeta("scale_asinh", "'scale_asinh' belongs to version 2 models, and only to them");
  if (meta.has("scale_asinh")) {
    if (!vec("scale_asinh", &m.scaling.asinh_scale))
      return failMeta("scale_asinh",
                      "'scale_asinh' is not " + std::to_string(dims) + " finite numbers");
    for (double v : m.scaling.asinh_scale)
      if (!(v >= 0.0)) return failMeta("scale_asinh", "'scale_asinh' entries must be >= 0");
  }
  auto num = [&](const char* key, double* out) { return meta.getDouble(key, out, nullptr); };
  if (!num("platt_a", &m.platt_a) || !(m.platt_a < 0.0))
    return failMeta("platt_a", "'platt_a' missing or not a negative number");
  if (!num("platt_b", &m.platt_b)) return failMeta("platt_b", "'platt_b' missing or not finite");
  if (!num("log2_l", &m.log2_l) || std::fabs(m.log2_l) > 30)
    return failMeta("log2_l", "'log2_l' missing or out of range");
  if (!num("log2_c", &m.log2_c) || std::fabs(m.log2_c) > 30)
    return failMeta("log2_c", "'log2_c' missing or out of range");
  if (!num("cv_accuracy", &m.cv_accuracy) || m.cv_accuracy < 0 || m.cv_accuracy > 1)
    return failMeta("cv_accuracy", "'cv_accuracy' missing or not in [0, 1]");
  m.cv_log_loss = std::numeric_limits<double>::quiet_NaN();  // optional (older models lack it)
  if (meta.has("cv_log_loss") && (!num("cv_log_loss", &m.cv_log_loss) || m.cv_log_loss < 0))
    return failMeta("cv_log_loss", "'cv_log_loss' is not a non-negative number");
  long ts = 0;
  if (!meta.getInt("training_samples", &ts, nullptr) || ts < 0)
    return failMeta("training_samples", "'training_samples' missing or negative");
  m.training_samples = static_cast<std::size_t>(ts);
  long ss = 0;  // informational: a bad value is ignored
  if (meta.getInt("search_samples", &ss, nullptr) && ss >= 0)
    m.search_samples = static_cast<std::size_t>(ss);
  long dis = 0;
  if (meta.getInt("platt_sign_disagreements", &dis, nullptr) && dis >= 0)
    m.disagreements = static_cast<std::size_t>(dis);

  // ---- libsvm model (own parser: libsvm's loader trusts counts) ----
  const std::vector<std::string> lines = splitLines(model_text);
  std::size_t li = 0;
  bool have_type = false, have_kernel = false, have_gamma = false, have_nr = false,
       have_total = false, have_rho = false, have_label = false, have_nsv = false, have_sv = false;
  long long total_sv = 0;
  for (; li < lines.size(); ++li) {
    const std::vector<std::string> tok = splitWs(lines[li]);
    if (tok.empty()) continue;
    const std::string where = model_name + ": line " + std::to_string(li + 1) + ": ";
    const std::string& key = tok[0];
    if (key == "SV") {
      if (tok.size() != 1) return fail(where + "junk after 'SV'");
      have_sv = true;
      ++li;
      break;
    } else if (key == "svm_type") {
      if (tok.size() != 2 || tok[1] != "c_svc") return fail(where + "svm_type must be c_svc");
      have_type = true;
    } else if (key == "kernel_type") {
      if (tok.size() != 2 || tok[1] != "rbf") return fail(where + "kernel_type must be rbf");
      have_kernel = true;
    } else if (key == "gamma") {
      if (tok.size() != 2 || !parseDouble(tok[1], &m.gamma) || !(m.gamma > 0))
        return fail(where + "gamma must be a positive number");
      have_gamma = true;
    } else if (key == "nr_class") {
      long long nc = 0;
      if (tok.size() != 2 || !parseLong(tok[1], &nc) || nc != 2)
        return fail(where + "nr_class must be 2");
      have_nr = true;
    } else if (key == "total_sv") {
      if (tok.size() != 2 || !parseLong(tok[1], &total_sv) || total_sv < 1)
        return fail(where + "total_sv must be a positive integer");
      have_total = true;
    } else if (key == "rho") {
      if (tok.size() != 2 || !parseDouble(tok[1], &m.rho))
        return fail(where + "rho must be exactly one finite number (binary model)");
      have_rho = true;
    } else if (key == "label") {
      long long a = 0, b = 0;
      if (tok.size() != 3 || !parseLong(tok[1], &a) || !parseLong(tok[2], &b) ||
          !((a == 1 && b == -1) || (a == -1 && b == 1)))
        return fail(where + "label must be '1 -1' or '-1 1'");
      m.label[0] = static_cast<int>(a);
      m.label[1] = static_cast<int>(b);
      have_label = true;
    } else if (key == "nr_sv") {
      long long a = 0, b = 0;
      if (tok.size() != 3 || !parseLong(tok[1], &a) || !parseLong(tok[2], &b) || a < 0 || b < 0 ||
          a > (1LL << 30) || b > (1LL << 30))
        return fail(where + "nr_sv must be two non-negative integers");
      m.nsv[0] = static_cast<int>(a);
      m.nsv[1] = static_cast<int>(b);
      have_nsv = true;
    } else if (key == "probA" || key == "probB" || key == "degree" || key == "coef0") {
      double tmp;
      if (tok.size() != 2 || !parseDouble(tok[1], &tmp))
        return fail(where + key + " must be one finite number");
    } else {
      return fail(where + "unknown key '" + key + "'");
    }
  }
  if (!have_type || !have_kernel || !have_gamma || !have_nr || !have_total || !have_rho ||
      !have_label || !have_nsv)
    return fail(model_name +
                ": header incomplete (need svm_type, kernel_type, gamma, nr_class, "
                "total_sv, rho, label, nr_sv)");
  if (!have_sv) return fail(model_name + ": no 'SV' section (truncated?)");
  if (static_cast<long long>(m.nsv[0]) + m.nsv[1] != total_sv)
    return fail(model_name + ": nr_sv " + std::to_string(m.nsv[0]) + " + " +
                std::to_string(m.nsv[1]) + " != total_sv " + std::to_string(total_sv));
  // A count larger than the remaining lines cannot be satisfied: refuse before allocating.
  if (total_sv > static_cast<long long>(lines.size() - li))
    return fail(model_name + ": promises " + std::to_string(total_sv) +
                " support vectors but has only " + std::to_string(lines.size() - li) +
                " lines left (truncated?)");
  const double expected_gamma = gammaFromLog2L(m.log2_l);
  if (std::fabs(m.gamma - expected_gamma) > 1e-9 * expected_gamma)
    return fail(model_name + ": gamma " + fmt(m.gamma) + " does not match log2_l " + fmt(m.log2_l) +
                " of " + meta_name);
  m.l = static_cast<std::size_t>(total_sv);
  m.sv_dense.assign(m.l * m.dims, 0.0);
  m.coef_raw.resize(m.l);
  std::size_t got = 0;
  for (; li < lines.size(); ++li) {
    const std::vector<std::string> tok = splitWs(lines[li]);
    if (tok.empty()) continue;
    const std::string where = model_name + ": line " + std::to_string(li + 1) + ": ";
    if (got == m.l) return fail(where + "more support vectors than total_sv");
    if (!parseDouble(tok[0], &m.coef_raw[got]))
      return fail(where + "coefficient is not a finite number");
    long long last = 0;
    for (std::size_t t = 1; t < tok.size(); ++t) {
      const std::size_t colon = tok[t].find(':');
      long long idx = 0;
      double val = 0;
      if (colon == std::string::npos || !parseLong(tok[t].substr(0, colon), &idx) ||
          !parseDouble(tok[t].substr(colon + 1), &val))
        return fail(where + "expected index:value, got '" + tok[t] + "'");
      if (idx <= last || idx > dims)
        return fail(where + "feature index " + std::to_string(idx) +
                    " not increasing or outside [1, dims]");
      last = idx;
      m.sv_dense[got * m.dims + static_cast<std::size_t>(idx - 1)] = val;
    }
    ++got;
  }
  if (got != m.l)
    return fail(model_name + ": has " + std::to_string(got) + " support vectors, total_sv says " +
                std::to_string(m.l) + " (truncated?)");
  m.finalize();
  if (metadata) *metadata = meta.values();
  return impl;
}

}  // namespace
}  // namespace vegetation_nav
