// Trains the Hata-Wolf terrain MLPs (one per hidden-layer size) on patterns from simulated hata
// worlds: cells of the TraversabilityGrid labelled with the simulator's truth, 628 for training
// and 363 for validation as in the paper, a third per class. Writes PREFIX_h<H>.mlp, prints the
// paper's Table 1 figures on the validation patterns and (optionally) the Fig. 6 curves.
//   train_mlp --output /tmp/terrain [--seeds 101,102] [--hidden 4,8,16,32] [--plot fig6.png]
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "mlp_tool_common.hpp"
#include "tool_args.hpp"

using namespace vegetation_nav;

namespace {
void usage() {
  std::fprintf(stderr,
               "usage: train_mlp --output PREFIX [--seeds a,b] [--plot FIG6.png]\n"
               "         [--curves CURVES.csv] [shared options]\n"
               "  --output PREFIX    writes PREFIX_h<H>.mlp per hidden size\n"
               "  --seeds LIST       hata worlds the patterns come from (default 101,102);\n"
               "                     evaluate_mlp --seed N refuses models trained on N\n"
               "  --plot FILE.png    learning curves (paper Fig. 6) of the 4 and 32 unit nets\n"
               "  --curves FILE.csv  every network's MSE per epoch\n"
               "%s",
               tools::sharedUsage());
}
}  // namespace

int main(int argc, char** argv) {
  tools::MlpToolSettings s;
  std::vector<uint64_t> seeds = {101, 102};
  std::string output, plot, curves_csv;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] { return tools::argValue(argc, argv, &i, a); };
    if (tools::parseSharedOption(a, argc, argv, &i, &s)) continue;
    if (a == "--output")
      output = next();
    else if (a == "--seeds")
      seeds = tools::argUintList(next());
    else if (a == "--plot")
      plot = next();
    else if (a == "--curves")
      curves_csv = next();
    else if (a == "-h" || a == "--help") {
      usage();
      return 0;
    } else {
      std::fprintf(stderr, "train_mlp: unknown argument '%s'\n", a.c_str());
      usage();
      return 2;
    }
  }
  if (output.empty()) {
    std::fprintf(stderr, "train_mlp: --output PREFIX is required\n");
    usage();
    return 2;
  }
  std::string err;
  if (!tools::validateSettings(s, &err)) {
    std::fprintf(stderr, "train_mlp: %s\n", err.c_str());
    return 2;
  }
  bool plots_something = false;
  for (int h : s.hidden) plots_something |= h == 4 || h == 32;
  if (!plot.empty() && !plots_something) {
    std::fprintf(stderr, "train_mlp: --plot draws the 4 and 32 unit networks (--hidden)\n");
    return 2;
  }
  std::vector<TerrainPattern> pool;
  for (uint64_t seed : seeds) {
    tools::WorldPatterns w;
    std::fprintf(stderr, "world hata seed %llu\n", static_cast<unsigned long long>(seed));
    if (!tools::collectWorld(s, seed, false, 0.0, &w, &err)) {
      std::fprintf(stderr, "train_mlp: world %llu: %s\n", static_cast<unsigned long long>(seed),
                   err.c_str());
      return 1;
    }
    pool.insert(pool.end(), w.pool.begin(), w.pool.end());
  }
  const std::vector<TerrainPattern> drawn =
      drawBalancedPatterns(pool, s.train_patterns + s.validation_patterns, s.mlp.seed);
  const std::size_t n_train = std::min(s.train_patterns, drawn.size());
  const std::vector<TerrainPattern> train(drawn.begin(), drawn.begin() + n_train);
  const std::vector<TerrainPattern> validation(drawn.begin() + n_train, drawn.end());
  std::printf("train_scenario: hata\ntrain_seeds:");
  for (uint64_t t : seeds) std::printf(" %llu", static_cast<unsigned long long>(t));
  std::printf("\npattern_pool: %zu\ntrain_patterns: %zu\nvalidation_patterns: %zu\n", pool.size(),
              train.size(), validation.size());
  std::vector<std::pair<int, MlpLearningCurve>> fig;
  std::ofstream csv;
  if (!curves_csv.empty()) {
    csv.open(curves_csv);
    csv << "hidden,epoch,train_mse,validation_mse\n";
  }
  for (int h : s.hidden) {
    TerrainMlpConfig c = s.mlp;
    c.hidden = h;
    TerrainMlp net;
    MlpLearningCurve curve;
    const bool quiet = s.quiet;
    if (!TerrainMlp::train(
            train, validation, c, &net, &curve,
            [&](int e, double tm, double vm) {
              if (!quiet && e % 500 == 0)
                std::fprintf(stderr, "mlp%d epoch %d train_mse %.5f validation_mse %.5f\n", h, e,
                             tm, vm);
            },
            &err)) {
      std::fprintf(stderr, "train_mlp: mlp%d: %s\n", h, err.c_str());
      return 1;
    }
    const std::string path = output + "_h" + std::to_string(h) + ".mlp";
    if (!net.save(path, tools::modelMetadata(s, seeds, train, validation, curve), &err)) {
      std::fprintf(stderr, "train_mlp: %s\n", err.c_str());
      return 1;
    }
    const MlpAnalysis a = net.analyze(validation);
    std::printf("mlp%d_right: %.6f\nmlp%d_wrong: %.6f\nmlp%d_unknown: %.6f\n", h, a.rightShare(), h,
                a.wrongShare(), h, a.unknownShare());
    std::printf("mlp%d_train_mse: %.6g\nmlp%d_validation_mse: %.6g\nmlp%d_model: %s\n", h,
                net.mse(train), h, net.mse(validation), h, path.c_str());
    if (csv.is_open())
      for (std::size_t e = 0; e < curve.train_mse.size(); ++e)
        csv << h << "," << e + 1 << "," << curve.train_mse[e] << "," << curve.validation_mse[e]
            << "\n";
    if (h == 4 || h == 32) fig.emplace_back(h, curve);
  }
  if (!plot.empty()) {
    if (!tools::plotLearningCurves(plot, fig, &err)) {
      std::fprintf(stderr, "train_mlp: %s\n", err.c_str());
      return 1;
    }
    std::printf("plot_png: %s\n", plot.c_str());
  }
  return 0;
}
