// Trains the remission classifier from a training-set CSV (see training_set.hpp / README):
//   train_remission --input set.csv --output model/prefix [--sensor S] [--mounting M] ...
// Writes <prefix>.model (libsvm) and <prefix>.meta; shows one progress line per grid point on
// stderr and prints the result as `key: value` lines on stdout.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "tool_args.hpp"
#include "vegetation_nav/core/io/training_set.hpp"
#include "vegetation_nav/core/learning/svm.hpp"
#include "vegetation_nav/core/remission/remission_classifier.hpp"

using namespace vegetation_nav;

namespace {
void usage() {
  std::fprintf(
      stderr,
      "usage: train_remission --input SET.csv --output PREFIX [--sensor NAME]\n"
      "         [--mounting NAME] [--max-range M] [--min-probability P] [--threads N]\n"
      "         [--search-samples N] [--train-samples N] [--seed N] [--coarse]\n"
      "         [--remission-asinh-scale S]\n"
      "         [--log2-l MIN:MAX] [--log2-c MIN:MAX] [--coverage-bins R,I,M]\n"
      "         [--coverage-min-samples N] [--feature-box R0:R1,I0:I1,M0:M1]\n"
      "  SET.csv: header naming at least range,incidence,remission,label (1 = vegetation)\n"
      "  --max-range M        train only on points closer than M m (default 5.0)\n"
      "  --min-probability P  skip samples whose labeller confidence is below P (0)\n"
      "  --search-samples N   stratified subsample for the grid search (3000, 0 = all)\n"
      "  --train-samples N    stratified subsample for the final model (20000, 0 = all)\n"
      "  --coarse             log2 step 2 instead of the paper's full grid\n"
      "  --remission-asinh-scale S  the SVM sees asinh(remission / S), so the dark near\n"
      "                       range is resolved as well as the far one (default 200;\n"
      "                       0 = the raw remission; docs/remission.md)\n"
      "  --log2-l, --log2-c   grid ranges (paper: -15:3 and -5:15)\n"
      "  --coverage-bins R,I,M     bins of the training-coverage mask over the feature box\n"
      "                            (default 16,12,24); points in bins with fewer than\n"
      "  --coverage-min-samples N  N training samples (default 3; 0 = no mask) get p = prior\n"
      "  --feature-box R0:R1,I0:I1,M0:M1  the box the features must lie in (range [m],\n"
      "                       incidence [rad], raw remission), e.g. the sensor's remission\n"
      "                       scale; samples outside it are reported per axis and left out\n");
}
}  // namespace

int main(int argc, char** argv) {
  std::string input, output, sensor = "unknown", mounting = "unknown";
  double max_range = 5.0, min_probability = 0.0;
  SvmTrainConfig tc;
  tc.max_train_samples = 20000;
  double asinh_scale = kRemissionAsinhScale;
  RemissionCoverageConfig cc;
  bool have_box = false;
  double box[3][2] = {{0, 0}, {0, 0}, {0, 0}};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] { return vegetation_nav::tools::argValue(argc, argv, &i, a); };
    if (a == "--input")
      input = next();
    else if (a == "--output")
      output = next();
    else if (a == "--sensor")
      sensor = next();
    else if (a == "--remission-asinh-scale")
      asinh_scale = vegetation_nav::tools::argDouble(next());
    else if (a == "--mounting")
      mounting = next();
    else if (a == "--max-range")
      max_range = vegetation_nav::tools::argDouble(next());
    else if (a == "--min-probability")
      min_probability = vegetation_nav::tools::argDouble(next());
    else if (a == "--threads")
      tc.threads = vegetation_nav::tools::argInt(next());
    else if (a == "--search-samples")
      tc.max_search_samples = vegetation_nav::tools::argUint(next());
    else if (a == "--train-samples")
      tc.max_train_samples = vegetation_nav::tools::argUint(next());
    else if (a == "--seed")
      tc.seed = vegetation_nav::tools::argUint(next());
    else if (a == "--coarse")
      tc.log2_step = 2;
    else if (a == "--coverage-bins") {
      const std::string v = next();
      if (std::sscanf(v.c_str(), "%d,%d,%d", &cc.bins[0], &cc.bins[1], &cc.bins[2]) != 3) {
        std::fprintf(stderr, "train_remission: --coverage-bins wants R,I,M\n");
        return 2;
      }
    } else if (a == "--feature-box") {
      const std::string v = next();
      if (std::sscanf(v.c_str(), "%lf:%lf,%lf:%lf,%lf:%lf", &box[0][0], &box[0][1], &box[1][0],
                      &box[1][1], &box[2][0], &box[2][1]) != 6 ||
          !(box[0][0] < box[0][1] && box[1][0] < box[1][1] && box[2][0] < box[2][1])) {
        std::fprintf(stderr,
                     "train_remission: --feature-box wants R0:R1,I0:I1,M0:M1 with min < max\n");
        return 2;
      }
      have_box = true;
    } else if (a == "--coverage-min-samples")
      cc.min_samples = vegetation_nav::tools::argInt(next());
    else if (a == "--log2-l" || a == "--log2-c") {
      const std::string v = next();
      int lo = 0, hi = 0;
      if (std::sscanf(v.c_str(), "%d:%d", &lo, &hi) != 2) {
        std::fprintf(stderr, "train_remission: %s wants MIN:MAX\n", a.c_str());
        return 2;
      }
      (a == "--log2-l" ? tc.log2_l_min : tc.log2_c_min) = lo;
      (a == "--log2-l" ? tc.log2_l_max : tc.log2_c_max) = hi;
    } else if (a == "-h" || a == "--help") {
      usage();
      return 0;
    } else {
      std::fprintf(stderr, "train_remission: unknown argument '%s'\n", a.c_str());
      usage();
      return 2;
    }
  }
  if (input.empty() || output.empty()) {
    usage();
    return 2;
  }
  if (!(max_range > 0.0)) {
    std::fprintf(stderr, "train_remission: --max-range must be > 0\n");
    return 2;
  }
  std::string err;
  if (!cc.validate(&err)) {
    std::fprintf(stderr, "train_remission: %s\n", err.c_str());
    return 2;
  }
  std::vector<TrainingSample> samples;
  if (!readTrainingSetCsv(input, &samples, &err)) {
    std::fprintf(stderr, "train_remission: %s\n", err.c_str());
    return 1;
  }
  std::vector<std::vector<double>> X;
  std::vector<int> y;
  std::size_t skipped_range = 0, skipped_prob = 0, outside_box = 0;
  std::size_t outside_axis[3][2] = {{0, 0}, {0, 0}, {0, 0}};  // below min, above max
  for (const TrainingSample& s : samples) {
    if (!(s.range <= max_range)) {
      ++skipped_range;
      continue;
    }
    if (s.probability < min_probability) {
      ++skipped_prob;
      continue;
    }
    if (have_box) {
      const double f[3] = {s.range, s.incidence, s.remission};
      bool out = false;
      for (int k = 0; k < 3; ++k) {
        // NaN fails both comparisons; count it as above the box.
        if (f[k] < box[k][0]) {
          ++outside_axis[k][0];
          out = true;
        } else if (!(f[k] <= box[k][1])) {
          ++outside_axis[k][1];
          out = true;
        }
      }
      if (out) {
        ++outside_box;
        continue;
      }
    }
    X.push_back({s.range, s.incidence, s.remission});
    y.push_back(s.label);
  }
  if (have_box && outside_box > 0) {
    // A set outside the box it should lie in is almost always a unit or scale mix-up (degrees
    // for radians, another sensor's remission scale): say so loudly, per axis.
    static const char* kAxis[3] = {"range [m]", "incidence [rad]", "remission"};
    std::fprintf(
        stderr,
        "train_remission: WARNING: %zu of %zu samples (%.1f %%) lie outside the feature box "
        "and are left out:\n",
        outside_box, samples.size() - skipped_range - skipped_prob,
        100.0 * static_cast<double>(outside_box) /
            static_cast<double>(
                std::max<std::size_t>(1, samples.size() - skipped_range - skipped_prob)));
    for (int k = 0; k < 3; ++k)
      if (outside_axis[k][0] + outside_axis[k][1] > 0)
        std::fprintf(stderr, "  %s: %zu below %g, %zu above %g\n", kAxis[k], outside_axis[k][0],
                     box[k][0], outside_axis[k][1], box[k][1]);
  }
  std::printf("samples_outside_box: %zu\n", outside_box);
  if (y.empty()) {
    std::fprintf(stderr, "train_remission: no sample left to train on%s\n",
                 outside_box > 0 ? " (all outside the feature box: check units and sensor)" : "");
    return 1;
  }
  std::size_t n_veg = 0;
  for (int v : y) n_veg += static_cast<std::size_t>(v);
  std::printf("samples_read: %zu\nsamples_beyond_max_range: %zu\nsamples_low_probability: %zu\n",
              samples.size(), skipped_range, skipped_prob);
  std::printf("samples_used: %zu\nsamples_vegetation: %zu\nsamples_street: %zu\n", y.size(), n_veg,
              y.size() - n_veg);
  std::fflush(stdout);
  auto progress = [](const SvmGridPoint& g, std::size_t done, std::size_t total) {
    std::fprintf(stderr, "grid %zu/%zu log2_l %+.0f log2_c %+.0f cv_accuracy %.5f\n", done, total,
                 g.log2_l, g.log2_c, g.cv_accuracy);
  };
  tc.feature_asinh_scale = remissionFeatureAsinhScale(asinh_scale);
  auto svm = SvmClassifier::train(X, y, tc, progress, &err);
  if (!svm) {
    std::fprintf(stderr, "train_remission: %s\n", err.c_str());
    return 1;
  }
  const RemissionCoverage coverage = RemissionCoverage::forModel(*svm, X, cc);
  auto md = RemissionClassifier::modelMetadata(sensor, mounting, max_range, &coverage);
  md["training_set"] = input;
  if (!svm->save(output, md, &err)) {
    std::fprintf(stderr, "train_remission: %s\n", err.c_str());
    return 1;
  }
  std::printf("log2_l: %g\nlog2_c: %g\ncv_accuracy: %.6f\n", svm->log2L(), svm->log2C(),
              svm->cvAccuracy());
  std::printf("support_vectors: %zu\ntraining_samples: %zu\nplatt_a: %.6g\nplatt_b: %.6g\n",
              svm->supportVectors(), svm->trainingSamples(), svm->plattA(), svm->plattB());
  std::printf("coverage_bins: %d,%d,%d\ncoverage_min_samples: %d\ncoverage_occupied_share: %.4f\n",
              coverage.bins[0], coverage.bins[1], coverage.bins[2], coverage.min_samples,
              coverage.occupiedShare());
  std::printf("platt_sign_disagreements: %zu\nmodel: %s.model\nmeta: %s.meta\n",
              svm->plattSignDisagreements(), output.c_str(), output.c_str());
  return 0;
}
