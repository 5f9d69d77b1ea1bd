// SvmClassifier::train: deterministic grid search with stratified k-fold cross-validation,
// the tie-break by out-of-fold log-loss, Platt on the out-of-fold decision values, and the
// final libsvm model.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <numeric>
#include <random>
#include <thread>

#include "svm_impl.hpp"
#include "vegetation_nav/core/learning/svm.hpp"

namespace vegetation_nav {
namespace {

using svm_detail::gammaFromLog2L;
using svm_detail::kMaxDims;
using svm_detail::orientedDecision;
using svm_detail::setErr;

void silentPrint(const char*) {}
void silenceLibsvm() {
  static std::once_flag once;
  std::call_once(once, [] { svm_set_print_string_function(&silentPrint); });
}

/// Deterministic stratified subsample of `idx` (all indices with their labels) to at most n.
std::vector<std::size_t> stratifiedSubsample(const std::vector<int>& y, std::size_t n,
                                             std::uint64_t seed) {
  std::vector<std::size_t> pos, neg;
  for (std::size_t i = 0; i < y.size(); ++i) (y[i] == 1 ? pos : neg).push_back(i);
  std::mt19937_64 rng(seed);
  std::shuffle(pos.begin(), pos.end(), rng);
  std::shuffle(neg.begin(), neg.end(), rng);
  if (n == 0 || n >= y.size()) {
    std::vector<std::size_t> all(y.size());
    std::iota(all.begin(), all.end(), 0);
    return all;
  }
  std::size_t take_pos = static_cast<std::size_t>(
      std::llround(static_cast<double>(n) * pos.size() / static_cast<double>(y.size())));
  take_pos =
      std::min(pos.size(), std::max<std::size_t>(take_pos, std::min<std::size_t>(pos.size(), 1)));
  std::size_t take_neg = std::min(neg.size(), n - std::min(n, take_pos));
  std::vector<std::size_t> out(pos.begin(), pos.begin() + static_cast<std::ptrdiff_t>(take_pos));
  out.insert(out.end(), neg.begin(), neg.begin() + static_cast<std::ptrdiff_t>(take_neg));
  std::sort(out.begin(), out.end());
  return out;
}

/// Dense libsvm nodes for scaled rows (index 1..d, terminator -1).
struct NodeTable {
  std::size_t d = 0;
  std::vector<svm_node> nodes;
  void build(const std::vector<std::vector<double>>& xs) {
    d = xs.empty() ? 0 : xs[0].size();
    nodes.resize(xs.size() * (d + 1));
    for (std::size_t i = 0; i < xs.size(); ++i) {
      svm_node* row = &nodes[i * (d + 1)];
      for (std::size_t j = 0; j < d; ++j) {
        row[j].index = static_cast<int>(j + 1);
        row[j].value = xs[i][j];
      }
      row[d].index = -1;
      row[d].value = 0.0;
    }
  }
  svm_node* row(std::size_t i) { return &nodes[i * (d + 1)]; }
};

svm_parameter makeParam(double log2_l, double log2_c, const SvmTrainConfig& c) {
  svm_parameter p;
  std::memset(&p, 0, sizeof(p));
  p.svm_type = C_SVC;
  p.kernel_type = RBF;
  p.gamma = gammaFromLog2L(log2_l);
  p.C = std::exp2(log2_c);
  p.cache_size = c.cache_mb;
  p.eps = c.eps;
  p.shrinking = 1;
  p.probability = 0;
  p.nr_weight = 0;
  return p;
}

}  // namespace

bool SvmTrainConfig::validate(std::string* why) const {
  auto fail = [&](const std::string& m) {
    setErr(why, m);
    return false;
  };
  if (log2_l_min > log2_l_max) return fail("log2_l_min > log2_l_max");
  if (log2_c_min > log2_c_max) return fail("log2_c_min > log2_c_max");
  if (log2_l_min < -30 || log2_l_max > 30 || log2_c_min < -30 || log2_c_max > 30)
    return fail("grid exponents must lie in [-30, 30]");
  if (log2_step < 1) return fail("log2_step must be >= 1");
  if (folds < 2 || folds > 100) return fail("folds must be in [2, 100]");
  if (threads < 1 || threads > 256) return fail("threads must be in [1, 256]");
  if (max_search_samples != 0 && max_search_samples < static_cast<std::size_t>(2 * folds))
    return fail("max_search_samples must be 0 or >= 2 * folds");
  if (!(cache_mb >= 1.0 && cache_mb <= 65536.0)) return fail("cache_mb must be in [1, 65536]");
  if (!(eps > 0.0 && eps < 1.0)) return fail("eps must be in (0, 1)");
  for (double s : feature_asinh_scale)
    if (!(s >= 0.0 && std::isfinite(s))) return fail("feature_asinh_scale must be finite and >= 0");
  return true;
}

std::unique_ptr<SvmClassifier> SvmClassifier::train(const std::vector<std::vector<double>>& X,
                                                    const std::vector<int>& y,
                                                    const SvmTrainConfig& config,
                                                    const Progress& progress, std::string* err) {
  silenceLibsvm();
  std::string why;
  if (!config.validate(&why)) {
    setErr(err, "invalid SvmTrainConfig: " + why);
    return nullptr;
  }
  if (X.empty() || X.size() != y.size()) {
    setErr(err, "SVM training: need equally many (> 0) feature rows and labels");
    return nullptr;
  }
  const std::size_t d = X[0].size();
  if (d == 0 || d > kMaxDims) {
    setErr(err, "SVM training: feature dimension must be in [1, 4096]");
    return nullptr;
  }
  std::size_t n_pos = 0;
  for (std::size_t i = 0; i < X.size(); ++i) {
    if (X[i].size() != d) {
      setErr(err, "SVM training: row " + std::to_string(i) + " has " + std::to_string(X[i].size()) +
                      " features, expected " + std::to_string(d));
      return nullptr;
    }
    for (double v : X[i])
      if (!std::isfinite(v)) {
        setErr(err, "SVM training: non-finite feature in row " + std::to_string(i));
        return nullptr;
      }
    if (y[i] != 0 && y[i] != 1) {
      setErr(err, "SVM training: labels must be 0 or 1 (row " + std::to_string(i) + ")");
      return nullptr;
    }
    n_pos += static_cast<std::size_t>(y[i]);
  }
  const std::size_t n_neg = y.size() - n_pos;
  const std::size_t need = static_cast<std::size_t>(config.folds);
  if (n_pos < need || n_neg < need) {
    setErr(err, "SVM training: need at least " + std::to_string(need) +
                    " samples of each class (have " + std::to_string(n_pos) + " positive, " +
                    std::to_string(n_neg) + " negative)");
    return nullptr;
  }

  std::unique_ptr<SvmClassifier> clf(new SvmClassifier);
  Impl& m = *clf->impl_;
  if (!config.feature_asinh_scale.empty() && config.feature_asinh_scale.size() != d) {
    setErr(err, "SVM training: feature_asinh_scale has " +
                    std::to_string(config.feature_asinh_scale.size()) + " entries, features " +
                    std::to_string(d));
    return nullptr;
  }
  m.dims = d;
  m.scaling.fit(X);
  m.scaling.asinh_scale = config.feature_asinh_scale;
  auto scaled = [&](const std::vector<std::size_t>& idx, std::vector<std::vector<double>>* xs,
                    std::vector<int>* ys) {
    xs->assign(idx.size(), std::vector<double>(d));
    ys->resize(idx.size());
    for (std::size_t k = 0; k < idx.size(); ++k) {
      m.scaling.apply(X[idx[k]].data(), (*xs)[k].data());
      (*ys)[k] = y[idx[k]];
    }
  };

  // --- search subset and deterministic stratified folds ---
  const std::vector<std::size_t> search_idx =
      stratifiedSubsample(y, config.max_search_samples, config.seed);
  std::vector<std::vector<double>> sx;
  std::vector<int> sy;
  scaled(search_idx, &sx, &sy);
  const std::size_t ns = sx.size();
  m.search_samples = ns;
  std::vector<int> fold(ns);
  {
    std::vector<std::size_t> pos, neg;
    for (std::size_t i = 0; i < ns; ++i) (sy[i] == 1 ? pos : neg).push_back(i);
    std::mt19937_64 rng(config.seed ^ 0x9e3779b97f4a7c15ULL);
    std::shuffle(pos.begin(), pos.end(), rng);
    std::shuffle(neg.begin(), neg.end(), rng);
    for (std::size_t k = 0; k < pos.size(); ++k) fold[pos[k]] = static_cast<int>(k % need);
    for (std::size_t k = 0; k < neg.size(); ++k) fold[neg[k]] = static_cast<int>(k % need);
  }
  NodeTable snodes;
  snodes.build(sx);
  std::vector<double> sy_pm(ns);
  for (std::size_t i = 0; i < ns; ++i) sy_pm[i] = sy[i] == 1 ? 1.0 : -1.0;

  std::vector<std::pair<int, int>> points;
  for (int ll = config.log2_l_min; ll <= config.log2_l_max; ll += config.log2_step)
    for (int cc = config.log2_c_min; cc <= config.log2_c_max; cc += config.log2_step)
      points.emplace_back(ll, cc);
  const std::size_t total = points.size();
  std::vector<double> acc(total, 0.0);
  std::vector<std::vector<double>> oof(total);
  std::atomic<std::size_t> next{0};
  std::size_t done = 0;
  std::mutex mu;
  auto worker = [&]() {
    std::vector<svm_node*> px;
    std::vector<double> py;
    std::vector<double> f(ns);
    while (true) {
      const std::size_t g = next.fetch_add(1);
      if (g >= total) break;
      svm_parameter param = makeParam(points[g].first, points[g].second, config);
      std::size_t correct = 0;
      for (int k = 0; k < config.folds; ++k) {
        px.clear();
        py.clear();
        for (std::size_t i = 0; i < ns; ++i)
          if (fold[i] != k) {
            px.push_back(snodes.row(i));
            py.push_back(sy_pm[i]);
          }
        svm_problem prob;
        prob.l = static_cast<int>(px.size());
        prob.x = px.data();
        prob.y = py.data();
        svm_model* model = svm_train(&prob, &param);
        for (std::size_t i = 0; i < ns; ++i)
          if (fold[i] == k) {
            f[i] = orientedDecision(model, snodes.row(i));
            if ((f[i] > 0) == (sy[i] == 1)) ++correct;
          }
        svm_free_and_destroy_model(&model);
      }
      acc[g] = static_cast<double>(correct) / static_cast<double>(ns);
      oof[g] = f;
      std::lock_guard<std::mutex> lock(mu);
      ++done;
      if (progress)
        progress(SvmGridPoint{static_cast<double>(points[g].first),
                              static_cast<double>(points[g].second), acc[g]},
                 done, total);
    }
  };
  {
    std::vector<std::thread> pool;
    const int nt = std::min<int>(config.threads, static_cast<int>(total));
    for (int t = 0; t < nt; ++t) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
  }
  // Best: highest CV accuracy. Separable data saturates accuracy on a subsample (every
  // error is 1/ns), so ties are broken by the out-of-fold log-loss of the Platt-calibrated
  // probabilities (the quantity the map consumes), then by the smoothest model (largest l,
  // then smallest C).
  double best_acc = 0.0;
  for (std::size_t g = 0; g < total; ++g) best_acc = std::max(best_acc, acc[g]);
  std::vector<double> loss(total, std::numeric_limits<double>::infinity());
  for (std::size_t g = 0; g < total; ++g) {
    if (acc[g] != best_acc) continue;
    double a = 0, b = 0;
    if (!fitPlatt(oof[g], sy, config.platt_zero_bias, &a, &b, nullptr) || !(a < 0.0)) continue;
    double nll = 0.0;
    for (std::size_t i = 0; i < ns; ++i) {
      const double z = a * oof[g][i] + b;  // P(y=1) = 1 / (1 + exp(z))
      // -log P(y_i) = log(1 + exp(+-z)), computed without overflow.
      const double t = sy[i] == 1 ? z : -z;
      nll += t > 0 ? t + std::log1p(std::exp(-t)) : std::log1p(std::exp(t));
    }
    loss[g] = nll / static_cast<double>(ns);
  }
  std::size_t best = total;
  for (std::size_t g = 0; g < total; ++g) {
    if (acc[g] != best_acc) continue;
    if (best == total) {
      best = g;
      continue;
    }
    const auto& pb = points[best];
    const auto& pg = points[g];
    const bool smoother = pg.first > pb.first || (pg.first == pb.first && pg.second < pb.second);
    if (loss[g] < loss[best] || (loss[g] == loss[best] && smoother)) best = g;
  }
  m.cv_log_loss = loss[best];
  m.grid.reserve(total);
  for (std::size_t g = 0; g < total; ++g)
    m.grid.push_back(SvmGridPoint{static_cast<double>(points[g].first),
                                  static_cast<double>(points[g].second), acc[g]});
  m.log2_l = points[best].first;
  m.log2_c = points[best].second;
  m.gamma = gammaFromLog2L(m.log2_l);
  m.cv_accuracy = acc[best];

  if (!fitPlatt(oof[best], sy, config.platt_zero_bias, &m.platt_a, &m.platt_b, &why)) {
    setErr(err, "SVM training: " + why);
    return nullptr;
  }
  if (!(m.platt_a < 0.0)) {
    setErr(err,
           "SVM training: Platt fit gave A >= 0 (decision values carry no class "
           "information at the best grid point)");
    return nullptr;
  }
  for (std::size_t i = 0; i < ns; ++i) {
    const bool by_sign = oof[best][i] > 0;
    const bool by_p = m.platt_a * oof[best][i] + m.platt_b <= 0;
    if (by_sign != by_p) ++m.disagreements;
  }

  // --- final model ---
  const std::vector<std::size_t> train_idx =
      stratifiedSubsample(y, config.max_train_samples, config.seed + 1);
  std::vector<std::vector<double>> tx;
  std::vector<int> ty;
  scaled(train_idx, &tx, &ty);
  NodeTable tnodes;
  tnodes.build(tx);
  std::vector<svm_node*> px(tx.size());
  std::vector<double> py(tx.size());
  for (std::size_t i = 0; i < tx.size(); ++i) {
    px[i] = tnodes.row(i);
    py[i] = ty[i] == 1 ? 1.0 : -1.0;
  }
  svm_problem prob;
  prob.l = static_cast<int>(px.size());
  prob.x = px.data();
  prob.y = py.data();
  svm_parameter param = makeParam(m.log2_l, m.log2_c, config);
  const char* perr = svm_check_parameter(&prob, &param);
  if (perr) {
    setErr(err, std::string("libsvm rejected the parameters: ") + perr);
    return nullptr;
  }
  svm_model* model = svm_train(&prob, &param);
  if (!model || model->nr_class != 2) {
    if (model) svm_free_and_destroy_model(&model);
    setErr(err, "libsvm training failed");
    return nullptr;
  }
  m.adopt(model);
  svm_free_and_destroy_model(&model);
  m.training_samples = tx.size();
  return clf;
}

}  // namespace vegetation_nav
