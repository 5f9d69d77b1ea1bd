// evaluate_borealtc: the vibration classifier on real Husky data (BorealTC), paved (ASPHALT,
// FLOORING) vs soft (SANDY_LOAM, SNOW), split BY RUN (borealTrainMask: alternate runs within
// each terrain). Features are chosen on the training runs only (--select: run-grouped CV);
// the test runs are touched once, by the final evaluation.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "tool_args.hpp"
#include "vegetation_nav/core/vibration/borealtc.hpp"
#include "vegetation_nav/core/vibration/vibration_classifier.hpp"

using namespace vegetation_nav;

namespace {

void usage() {
  std::cerr
      << "usage: evaluate_borealtc [--data DIR] [--config FILE] [--no-paper] [--model PREFIX]\n"
         "                         [--select FILE,FILE,...] [--grid-step N] [--threads N]\n"
         "  --data DIR      BorealTC root (default ../shared/data/borealtc from the package)\n"
         "  --config FILE   feature config (default config/vibration_borealtc.yaml)\n"
         "  --no-paper      skip the paper-feature baseline\n"
         "  --model PREFIX  also write the model trained on the training runs\n"
         "  --select LIST   only rank these feature configs by 3-fold run-grouped CV on the\n"
         "                  TRAINING runs (test runs untouched); prints select_cv_accuracy\n"
         "  --grid-step N   log2 grid step of the SVM search (default 1 = the paper's grid)\n"
         "  --grid L0,L1,C0,C1  log2 l and log2 C ranges (default -15,3,-5,15 = the paper's)\n";
}

struct Data {
  std::vector<std::vector<double>> X;
  std::vector<int> y;
  std::vector<int> run;  // index into runs
};

Data extract(const std::vector<BorealRun>& runs, const VibrationFeatureConfig& cfg,
             VibrationStreamStats* total) {
  Data d;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const std::size_t before = d.X.size();
    const VibrationStreamStats s = borealFeatures(runs[i], cfg, &d.X);
    for (std::size_t k = before; k < d.X.size(); ++k) {
      d.y.push_back(runs[i].label);
      d.run.push_back(int(i));
    }
    if (total) {
      total->imu_samples += s.imu_samples;
      total->windows_complete += s.windows_complete;
      total->windows_broken += s.windows_broken;
      total->windows_no_odom += s.windows_no_odom;
      total->windows_slow += s.windows_slow;
      total->gaps += s.gaps;
      total->nan_samples += s.nan_samples;
      total->out_of_order += s.out_of_order;
    }
  }
  return d;
}

struct Score {
  double accuracy = 0.0, balanced = 0.0;
  std::size_t n = 0;
};

Score score(const VibrationClassifier& c, const Data& d, const std::vector<bool>& use) {
  std::size_t tp = 0, tn = 0, np = 0, nn = 0;
  for (std::size_t i = 0; i < d.X.size(); ++i) {
    if (!use[std::size_t(d.run[i])]) continue;
    const int pred = c.svm().predict(d.X[i].data());
    if (d.y[i] == 1) {
      ++np;
      tp += pred == 1;
    } else {
      ++nn;
      tn += pred == 0;
    }
  }
  Score s;
  s.n = np + nn;
  s.accuracy = s.n ? double(tp + tn) / double(s.n) : 0.0;
  s.balanced = 0.5 * ((np ? double(tp) / np : 0.0) + (nn ? double(tn) / nn : 0.0));
  return s;
}

std::unique_ptr<VibrationClassifier> trainOn(const VibrationFeatureConfig& cfg, const Data& d,
                                             const std::vector<bool>& use,
                                             const SvmTrainConfig& svm, bool verbose,
                                             std::string* err) {
  std::vector<std::vector<double>> X;
  std::vector<int> y;
  for (std::size_t i = 0; i < d.X.size(); ++i) {
    if (!use[std::size_t(d.run[i])]) continue;
    X.push_back(d.X[i]);
    y.push_back(d.y[i]);
  }
  SvmClassifier::Progress progress;
  if (verbose) {
    progress = [](const SvmGridPoint& p, std::size_t done, std::size_t total) {
      if (done % 25 == 0 || done == total)
        std::fprintf(stderr, "  grid %zu/%zu log2_l=%g log2_c=%g cv=%.4f\n", done, total,
                     p.log2_l, p.log2_c, p.cv_accuracy);
    };
  }
  return VibrationClassifier::train(cfg, X, y, svm, progress, err);
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string e;
  while (std::getline(ss, e, sep))
    if (!e.empty()) out.push_back(e);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::string data = "", config = "config/vibration_borealtc.yaml", model, select;
  bool paper = true;
  int grid_step = 1, threads = 2;
  int grid[4] = {-15, 3, -5, 15};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] { return vegetation_nav::tools::argValue(argc, argv, &i, a); };
    if (a == "--data") data = next();
    else if (a == "--config") config = next();
    else if (a == "--no-paper") paper = false;
    else if (a == "--model") model = next();
    else if (a == "--select") select = next();
    else if (a == "--grid-step") grid_step = vegetation_nav::tools::argInt(next());
    else if (a == "--grid") {
      vegetation_nav::tools::argGrid(next(), &grid[0], &grid[1], &grid[2], &grid[3]);
    } else if (a == "--threads") threads = vegetation_nav::tools::argInt(next());
    else if (a == "--help" || a == "-h") {
      usage();
      return 0;
    } else {
      std::cerr << "evaluate_borealtc: unknown argument " << a << "\n";
      usage();
      return 2;
    }
  }
  if (data.empty()) {
    const std::string pkg = findPackageFile("package.xml");
    const auto slash = pkg.rfind('/');
    data = (slash == std::string::npos ? std::string(".") : pkg.substr(0, slash)) +
           "/../shared/data/borealtc";
  }
  std::string err;
  std::vector<BorealRun> runs;
  std::vector<std::string> warnings;
  if (!loadBorealTc(data, {"ASPHALT", "FLOORING", "SANDY_LOAM", "SNOW"}, 0.555, &runs, &err,
                    &warnings)) {
    std::cerr << "evaluate_borealtc: " << err << "\n";
    return 1;
  }
  for (const std::string& w : warnings) std::cerr << "evaluate_borealtc: warning: " << w << "\n";
  std::cout << "borealtc_load_warnings: " << warnings.size() << "\n";
  const std::vector<bool> train_mask = borealTrainMask(runs);
  std::vector<bool> test_mask(runs.size());
  std::size_t ntrain = 0;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    test_mask[i] = !train_mask[i];
    ntrain += train_mask[i];
  }
  std::cout << "borealtc_runs: " << runs.size() << "\nborealtc_train_runs: " << ntrain
            << "\nborealtc_test_runs: " << runs.size() - ntrain << "\n";
  {
    std::ostringstream tr, te;
    for (std::size_t i = 0; i < runs.size(); ++i)
      (train_mask[i] ? tr : te) << " " << runs[i].name();
    std::cerr << "train runs:" << tr.str() << "\ntest runs:" << te.str() << "\n";
  }

  SvmTrainConfig svm;
  svm.log2_step = grid_step;
  svm.log2_l_min = grid[0];
  svm.log2_l_max = grid[1];
  svm.log2_c_min = grid[2];
  svm.log2_c_max = grid[3];
  svm.threads = threads;
  if (!svm.validate(&err)) {
    std::cerr << "evaluate_borealtc: " << err << "\n";
    return 2;
  }

  if (!select.empty()) {
    // Run-grouped 3-fold CV on the training runs only: round-robin within each terrain.
    std::vector<int> group(runs.size(), -1);
    std::map<std::string, int> counter;
    for (std::size_t i = 0; i < runs.size(); ++i)
      if (train_mask[i]) group[i] = counter[runs[i].terrain]++ % 3;
    // A reduced grid for ranking feature sets (the full paper grid for the final model):
    // in [0, 1]-scaled units of >= 34 dims, length scales below 2^-4 only memorize.
    SvmTrainConfig sel = svm;
    sel.log2_l_min = -3;
    sel.log2_l_max = 3;
    sel.log2_c_min = -3;
    sel.log2_c_max = 11;
    sel.log2_step = 2;
    sel.max_search_samples = 1500;
    for (const std::string& file : split(select, ',')) {
      VibrationFeatureConfig cfg;
      if (!cfg.load(findPackageFile(file), &err)) {
        std::cerr << "evaluate_borealtc: " << err << "\n";
        return 1;
      }
      const auto t0 = std::chrono::steady_clock::now();
      const Data d = extract(runs, cfg, nullptr);
      double acc = 0.0, bal = 0.0;
      for (int g = 0; g < 3; ++g) {
        std::vector<bool> tr(runs.size()), va(runs.size());
        for (std::size_t i = 0; i < runs.size(); ++i) {
          tr[i] = group[i] >= 0 && group[i] != g;
          va[i] = group[i] == g;
        }
        auto c = trainOn(cfg, d, tr, sel, false, &err);
        if (!c) {
          std::cerr << "evaluate_borealtc: " << err << "\n";
          return 1;
        }
        const Score s = score(*c, d, va);
        acc += s.accuracy / 3.0;
        bal += s.balanced / 3.0;
      }
      std::cout << "select_cv_accuracy: " << acc << " balanced: " << bal << " config: " << file << " seconds: "
                << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()
                << "\n"
                << std::flush;
    }
    return 0;
  }

  auto run_config = [&](const VibrationFeatureConfig& cfg, const std::string& key,
                        const std::string& model_prefix) -> bool {
    const auto t0 = std::chrono::steady_clock::now();
    VibrationStreamStats st;
    const Data d = extract(runs, cfg, &st);
    std::cerr << key << ": " << d.X.size() << " windows (" << st.windows_broken
              << " broken, " << st.windows_no_odom << " without odometry, " << st.windows_slow
              << " slow), " << cfg.dims() << " features\n";
    auto c = trainOn(cfg, d, train_mask, svm, true, &err);
    if (!c) {
      std::cerr << "evaluate_borealtc: " << err << "\n";
      return false;
    }
    const Score s = score(*c, d, test_mask);
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cout << key << ": " << s.accuracy << "\n"
              << key << "_balanced: " << s.balanced << "\n"
              << key << "_test_windows: " << s.n << "\n"
              << key << "_train_cv_accuracy: " << c->svm().cvAccuracy() << "\n"
              << key << "_log2_l: " << c->svm().log2L() << "\n"
              << key << "_log2_c: " << c->svm().log2C() << "\n"
              << key << "_seconds: " << secs << "\n"
              << std::flush;
    if (!model_prefix.empty()) {
      if (!c->save(model_prefix, {{"trained_on", "borealtc train runs (alternate split)"}},
                   &err)) {
        std::cerr << "evaluate_borealtc: " << err << "\n";
        return false;
      }
    }
    return true;
  };

  VibrationFeatureConfig cfg;
  const std::string cfg_path = findPackageFile(config);
  if (!cfg.load(cfg_path, &err)) {
    std::cerr << "evaluate_borealtc: " << err << "\n";
    return 1;
  }
  std::cerr << "feature config: " << cfg_path << "\n";
  if (paper) {
    VibrationFeatureConfig p = VibrationFeatureConfig::paper();
    p.imu_rate = cfg.imu_rate;  // the paper set, at this dataset's IMU rate
    if (!run_config(p, "borealtc_accuracy_paper_features", "")) return 1;
  }
  if (!run_config(cfg, "borealtc_accuracy", model)) return 1;
  return 0;
}
