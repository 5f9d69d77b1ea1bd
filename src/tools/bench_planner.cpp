// bench_planner: quality and speed of the GlobalPlanner (OMPL) against the grid reference on
// the simulator's `navigation` world (paper Fig. 8: goal 80 m ahead, a lawn between, a street
// around). The 100 m x 100 m, 0.1 m cost grid is built from the world's GROUND TRUTH
// (evaluation-style, truth_cost_grid.hpp: lethal = primitives in the robot's height band,
// vegetation cost = share of vegetation in the cell, unknown = outside the world), i.e. the
// best map the robot could build: it measures the planner alone, not the map.
//
// Fair comparison. OMPL's path is continuous; an 8-connected grid path is up to 8 % longer than
// the straight line in open space. Every path is therefore judged by the SAME continuous
// integral (CostField::pathCost), and the reference is the grid optimum made continuous: the
// 8-connected A* path, then the same cost-aware shortcutting the planner applies (which only
// accepts a shortcut when the integral drops). The 16-connected A* optimum (metric error < 3 %)
// is shortcut the same way and the lower of the two is the reference.
//
// Prints key: value lines (stdout); progress on stderr. The planner comparison table (RRT*,
// Informed RRT*, BIT*, PRM*) comes from ompl::tools::Benchmark, N runs each.
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/tools/benchmark/Benchmark.h>
#include <ompl/util/Console.h>

#include <algorithm>
#include <cctype>
#include <limits>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "tool_args.hpp"
#include "vegetation_nav/core/planning/global_planner.hpp"
#include "vegetation_nav/core/planning/grid_planner.hpp"
#include "vegetation_nav/core/planning/ompl_problem.hpp"
#include "vegetation_nav/core/planning/truth_cost_grid.hpp"
#include "vegetation_nav/core/sim/scenarios.hpp"

using namespace vegetation_nav;
using namespace vegetation_nav::planning;
using Vec2 = Eigen::Vector2d;

namespace {

void usage() {
  std::fprintf(stderr,
               "usage: bench_planner [--seed N] [--planner NAME] [--time S] [--runs N]\n"
               "                     [--weight W] [--unknown-cost U] [--robot-radius M]\n"
               "                     [--vegetation-inflation M] [--benchmark-runs N]\n"
               "                     [--benchmark-log FILE] [--table FILE]\n"
               "  planners: rrtstar informed_rrtstar bitstar prmstar\n"
               "  --benchmark-runs 0 skips the OMPL Benchmark table\n");
}

using Clock = std::chrono::steady_clock;
double ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

double median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }),
          v.end());
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
double maxOf(const std::vector<double>& v) {
  double m = -std::numeric_limits<double>::infinity();
  for (double x : v)
    if (std::isfinite(x)) m = std::max(m, x);
  return std::isfinite(m) ? m : std::nan("");
}

// OMPL 1.4 and 1.5 both have these Request fields, but older releases did not: set them
// only where they exist.
template <class R>
auto noSimplify(R& r, int) -> decltype(r.simplify = false, void()) {
  r.simplify = false;  // OMPL's simplifier checks validity only: it would cut across grass
}
template <class R>
void noSimplify(R&, long) {}
template <class R>
auto updateEvery(R& r, double s, int) -> decltype(r.timeBetweenUpdates = s, void()) {
  r.timeBetweenUpdates = s;
}
template <class R>
void updateEvery(R&, double, long) {}

// ompl::tools::Benchmark samples the planners' progress properties from its own thread while
// they run. BIT*'s sample and vertex counters race with its graph (a segfault in
// ImplicitGraph::numSamples, OMPL 1.5.2, about one run in three); only "best cost" (one
// double, needed for the first-solution time) is kept.
template <class P>
class CostProgressOnly : public P {
 public:
  template <class... A>
  explicit CostProgressOnly(A&&... a) : P(std::forward<A>(a)...) {
    auto& props = this->plannerProgressProperties_;
    for (auto it = props.begin(); it != props.end();)
      it = it->first.rfind("best cost", 0) == 0 ? std::next(it) : props.erase(it);
  }
};

ompl::base::PlannerPtr benchPlanner(const std::string& name,
                                    const ompl::base::SpaceInformationPtr& si, double range) {
  namespace og = ompl::geometric;
  if (name == "rrtstar") {
    auto p = std::make_shared<CostProgressOnly<og::RRTstar>>(si);
    if (range > 0) p->setRange(range);
    return p;
  }
  if (name == "informed_rrtstar") {
    auto p = std::make_shared<CostProgressOnly<og::InformedRRTstar>>(si);
    if (range > 0) p->setRange(range);
    return p;
  }
  if (name == "bitstar") return std::make_shared<CostProgressOnly<og::BITstar>>(si, "kBITstar");
  return std::make_shared<CostProgressOnly<og::PRMstar>>(si);
}

std::string pretty(const std::string& ompl_name) {
  if (ompl_name.find("InformedRRTstar") != std::string::npos) return "Informed RRT*";
  if (ompl_name.find("RRTstar") != std::string::npos) return "RRT*";
  if (ompl_name.find("BITstar") != std::string::npos) return "BIT*";
  if (ompl_name.find("PRMstar") != std::string::npos) return "PRM*";
  return ompl_name;
}

double num(const std::map<std::string, std::string>& run, const std::string& key) {
  const auto it = run.find(key);
  if (it == run.end()) return std::nan("");
  char* end = nullptr;
  const double v = std::strtod(it->second.c_str(), &end);
  return end == it->second.c_str() ? std::nan("") : v;
}

}  // namespace

int main(int argc, char** argv) {
  uint64_t seed = 1;
  GlobalPlannerConfig cfg;
  cfg.time_budget_s = 1.0;
  cfg.cost.robot_radius_m = 0.4;
  int runs = 10, bench_runs = 10;
  std::string bench_log, table_file;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] { return tools::argValue(argc, argv, &i, a); };
    if (a == "--seed")
      seed = tools::argUint(next());
    else if (a == "--planner")
      cfg.planner = next();
    else if (a == "--time")
      cfg.time_budget_s = tools::argDouble(next());
    else if (a == "--runs")
      runs = tools::argInt(next());
    else if (a == "--weight")
      cfg.cost.vegetation_weight = tools::argDouble(next());
    else if (a == "--unknown-cost")
      cfg.cost.unknown_cost = tools::argDouble(next());
    else if (a == "--robot-radius")
      cfg.cost.robot_radius_m = tools::argDouble(next());
    else if (a == "--vegetation-inflation")
      cfg.cost.vegetation_inflation_m = tools::argDouble(next());
    else if (a == "--benchmark-runs")
      bench_runs = tools::argInt(next());
    else if (a == "--benchmark-log")
      bench_log = next();
    else if (a == "--table")
      table_file = next();
    else if (a == "-h" || a == "--help") {
      usage();
      return 0;
    } else {
      std::fprintf(stderr, "bench_planner: unknown argument '%s'\n", a.c_str());
      usage();
      return 2;
    }
  }
  std::string why;
  if (!cfg.validate(&why) || runs < 1 || bench_runs < 0) {
    std::fprintf(stderr, "bench_planner: %s\n", why.empty() ? "runs must be >= 1" : why.c_str());
    return 2;
  }

  // --- world and truth cost grid
  std::fprintf(stderr, "bench_planner: building the navigation world (seed %llu)...\n",
               static_cast<unsigned long long>(seed));
  sim::Scenario sc;
  if (!sim::buildScenario("navigation", seed, 0.05, 0.0, &sc, &why)) {
    std::fprintf(stderr, "bench_planner: %s\n", why.c_str());
    return 1;
  }
  TruthCostConfig tc;  // 100 m x 100 m at 0.1 m from (-10, -29)
  CostGrid grid;
  if (!truthCostGrid(sc.world, tc, &grid, &why)) {
    std::fprintf(stderr, "bench_planner: %s\n", why.c_str());
    return 1;
  }
  size_t lethal = 0, unknown = 0, veg = 0;
  for (float c : grid.cost) {
    if (CostGrid::isLethal(c))
      ++lethal;
    else if (CostGrid::isUnknown(c))
      ++unknown;
    else if (c > 0.5f)
      ++veg;
  }
  const Pose2 start{sc.path.front().x, sc.path.front().y, M_PI / 2};
  const Pose2 goal{sc.info.goal_x, sc.info.goal_y, -M_PI / 2};
  const double n_cells = static_cast<double>(grid.cost.size());
  std::printf("grid_cells: %d x %d\n", grid.width, grid.height);
  std::printf("grid_resolution_m: %.3f\n", grid.resolution);
  std::printf("grid_lethal_share: %.4f\n", lethal / n_cells);
  std::printf("grid_vegetation_share: %.4f\n", veg / n_cells);
  std::printf("grid_unknown_share: %.4f\n", unknown / n_cells);
  std::printf("start: %.2f %.2f\n", start.x, start.y);
  std::printf("goal: %.2f %.2f\n", goal.x, goal.y);
  std::printf("straight_line_m: %.2f\n", std::hypot(goal.x - start.x, goal.y - start.y));
  std::printf("vegetation_weight: %.2f\n", cfg.cost.vegetation_weight);
  std::printf("robot_radius_m: %.2f\n", cfg.cost.robot_radius_m);

  auto t0 = Clock::now();
  const auto field = std::make_shared<const CostField>(grid, cfg.cost);
  std::printf("field_build_ms: %.1f\n", ms(t0, Clock::now()));
  const Vec2 s(start.x, start.y), g(goal.x, goal.y);

  // --- grid reference
  std::fprintf(stderr, "bench_planner: grid A* (8- and 16-connected)...\n");
  GridPlannerConfig g8, g16;
  g16.connectivity = 16;
  t0 = Clock::now();
  const GridPlanResult r8 = GridPlanner(g8).plan(*field, s, g);
  const double grid_ms = ms(t0, Clock::now());
  t0 = Clock::now();
  const GridPlanResult r16 = GridPlanner(g16).plan(*field, s, g);
  const double grid16_ms = ms(t0, Clock::now());
  if (!r8.found || !r16.found) {
    std::fprintf(stderr, "bench_planner: the grid planner found no path: %s\n",
                 r8.message.c_str());
    return 1;
  }
  std::vector<Vec2> p8 = r8.path, p16 = r16.path;
  t0 = Clock::now();
  simplifyPath(*field, cfg.simplifier, &p8);
  const double smooth_ms = ms(t0, Clock::now());
  simplifyPath(*field, cfg.simplifier, &p16);
  const PathCost c8 = field->pathCost(r8.path), c8s = field->pathCost(p8);
  const PathCost c16 = field->pathCost(r16.path), c16s = field->pathCost(p16);
  const PathCost ref = c8s.cost <= c16s.cost ? c8s : c16s;
  std::printf("grid_planner_ms: %.1f\n", grid_ms);
  std::printf("grid_expanded_cells: %zu\n", r8.expanded);
  std::printf("grid_cost_8conn: %.3f\n", c8.cost);
  std::printf("grid_cost_8conn_smoothed: %.3f\n", c8s.cost);
  std::printf("grid_smoothing_ms: %.1f\n", smooth_ms);
  std::printf("grid16_planner_ms: %.1f\n", grid16_ms);
  std::printf("grid_cost_16conn: %.3f\n", c16.cost);
  std::printf("grid_cost_16conn_smoothed: %.3f\n", c16s.cost);
  std::printf("reference_cost: %.3f\n", ref.cost);
  std::printf("reference_length_m: %.2f\n", ref.length_m);
  std::printf("reference_vegetation_m: %.3f\n", ref.vegetation_m);
  {
    // the foil: vegetation ignored (shortest obstacle-free path)
    CostModelConfig c0 = cfg.cost;
    c0.vegetation_weight = 0.0;
    const CostField f0(grid, c0);
    const GridPlanResult r0 = GridPlanner(g8).plan(f0, s, g);
    if (r0.found) {
      std::vector<Vec2> p0 = r0.path;
      simplifyPath(f0, cfg.simplifier, &p0);
      std::printf("shortest_length_m: %.2f\n", f0.pathCost(p0).length_m);
      std::printf("shortest_vegetation_m: %.2f\n", field->pathCost(p0).vegetation_m);
    }
  }

  // --- the GlobalPlanner (OMPL + cost-aware shortcutting), `runs` times
  std::vector<double> ratio, raw_ratio, first_ms, veg_m, solve_ms, len_m;
  int exact = 0, from_grid = 0;
  for (int k = 0; k < runs; ++k) {
    std::fprintf(stderr, "bench_planner: %s run %d/%d (%.1f s)...\n", cfg.planner.c_str(), k + 1,
                 runs, cfg.time_budget_s);
    GlobalPlannerConfig c = cfg;
    c.seed = static_cast<uint32_t>(seed * 1000 + k + 1);
    GlobalPlanner planner(c);
    planner.setField(field);
    const PlanResult r = planner.plan(start, goal);
    if (!r.ok()) {
      std::fprintf(stderr, "bench_planner: run %d: %s (%s)\n", k, statusName(r.status),
                   r.message.c_str());
      continue;
    }
    if (r.source == PathSource::Ompl) {
      ++exact;
      raw_ratio.push_back(r.raw_cost / ref.cost);
    } else {
      ++from_grid;
    }
    ratio.push_back(r.cost.cost / ref.cost);
    first_ms.push_back(1000.0 * r.first_solution_s);
    veg_m.push_back(r.cost.vegetation_m);
    solve_ms.push_back(1000.0 * r.ompl_time_s);
    len_m.push_back(r.cost.length_m);
  }
  std::printf("planner: %s\n", cfg.planner.c_str());
  std::printf("ompl_time_budget_s: %.2f\n", cfg.time_budget_s);
  std::printf("ompl_runs: %d\n", runs);
  std::printf("ompl_exact_runs: %d\n", exact);
  std::printf("ompl_fallback_runs: %d\n", from_grid);
  std::printf("ompl_cost_ratio: %.4f\n", median(ratio));
  std::printf("ompl_cost_ratio_max: %.4f\n", maxOf(ratio));
  std::printf("ompl_raw_cost_ratio: %.4f\n", median(raw_ratio));
  std::printf("ompl_first_solution_ms: %.1f\n", median(first_ms));
  std::printf("ompl_first_solution_ms_max: %.1f\n", maxOf(first_ms));
  std::printf("ompl_path_length_m: %.2f\n", median(len_m));
  std::printf("ompl_vegetation_m: %.3f\n", median(veg_m));
  std::printf("ompl_solve_ms: %.1f\n", median(solve_ms));
  std::printf("grid_planner_speedup_vs_ompl_budget: %.1f\n",
              1000.0 * cfg.time_budget_s / std::max(grid_ms, 1e-3));

  if (bench_runs == 0) return 0;

  // --- OMPL Benchmark: the four planners, same problem, bench_runs runs of time_budget_s
  std::fprintf(stderr, "bench_planner: ompl::tools::Benchmark, 4 planners x %d runs x %.1f s...\n",
               bench_runs, cfg.time_budget_s);
  GlobalPlannerConfig bc = cfg;
  bc.seed = 0;
  OmplProblem prob(*field, bc, start, goal);
  ompl::tools::Benchmark bench(prob.setup(), "vegetation_nav navigation seed " +
                                                 std::to_string(seed));
  for (const std::string& n : plannerNames())
    bench.addPlanner(benchPlanner(n, prob.setup().getSpaceInformation(), bc.range_m));
  bench.setPostRunEvent([&](const ompl::base::PlannerPtr&, ompl::tools::Benchmark::RunProperties& run) {
    // J of the planner's own path, and after the planner's cost-aware shortcutting
    if (!prob.setup().haveExactSolutionPath()) return;
    OmplOutcome o;
    prob.extract(prob.setup().getSolutionPath(), &o);
    std::vector<Vec2> p = o.path;
    run["vegnav cost REAL"] = std::to_string(field->pathCost(p).cost);
    simplifyPath(*field, cfg.simplifier, &p);
    run["vegnav simplified cost REAL"] = std::to_string(field->pathCost(p).cost);
    run["vegnav simplified vegetation REAL"] = std::to_string(field->pathCost(p).vegetation_m);
  });
  ompl::tools::Benchmark::Request req(cfg.time_budget_s, 4096.0, static_cast<unsigned>(bench_runs));
  req.displayProgress = false;
  req.saveConsoleOutput = false;
  noSimplify(req, 0);
  updateEvery(req, 0.005, 0);
  bench.benchmark(req);
  if (!bench_log.empty()) bench.saveResultsToFile(bench_log.c_str());

  const auto& ex = bench.getRecordedExperimentData();
  std::string table;
  char line[512];
  std::snprintf(line, sizeof line,
                "| planner | exact solutions | first solution [ms] (median) | J after %.0f s, raw "
                "(median) | J after shortcutting (median / worst) | ratio to grid optimum | "
                "metres on grass | raw J within 5 %% of optimum after [ms] (median; runs) |\n",
                cfg.time_budget_s);
  table += line;
  table += "|---|---|---|---|---|---|---|---|\n";
  for (const auto& pe : ex.planners) {
    std::vector<double> raw, simp, vegs, first;
    int solved = 0;
    for (const auto& run : pe.runs) {
      if (num(run, "solved BOOLEAN") == 1) ++solved;
      raw.push_back(num(run, "vegnav cost REAL"));
      simp.push_back(num(run, "vegnav simplified cost REAL"));
      vegs.push_back(num(run, "vegnav simplified vegetation REAL"));
    }
    std::vector<double> near;  // time until the raw J is within 5 % of the grid optimum
    int reached = 0;
    for (const auto& prog : pe.runsProgressData) {
      double t_first = std::nan(""), t_near = std::nan("");
      for (const auto& sample : prog) {
        double c = std::nan("");
        for (const auto& kv : sample)
          if (kv.first.rfind("best cost", 0) == 0) c = std::strtod(kv.second.c_str(), nullptr);
        if (std::isfinite(c) && std::isnan(t_first)) t_first = num(sample, "time REAL");
        if (std::isfinite(c) && c <= 1.05 * ref.cost) {
          t_near = num(sample, "time REAL");
          break;
        }
      }
      first.push_back(1000.0 * t_first);
      near.push_back(1000.0 * t_near);
      if (std::isfinite(t_near)) ++reached;
    }
    const std::string name = pretty(pe.name);
    std::snprintf(line, sizeof line,
                  "| %s | %d / %zu | %.0f | %.1f | %.1f / %.1f | %.3f | %.2f | %.0f; %d / %zu |\n",
                  name.c_str(), solved, pe.runs.size(), median(first), median(raw), median(simp),
                  maxOf(simp), median(simp) / ref.cost, median(vegs), median(near), reached,
                  pe.runsProgressData.size());
    table += line;
    std::string key = name;
    for (char& ch : key) ch = std::isalnum(static_cast<unsigned char>(ch)) ? std::tolower(ch) : '_';
    while (!key.empty() && key.back() == '_') key.pop_back();
    std::printf("bench_%s_exact: %d/%zu\n", key.c_str(), solved, pe.runs.size());
    std::printf("bench_%s_cost_ratio: %.4f\n", key.c_str(), median(simp) / ref.cost);
    std::printf("bench_%s_first_solution_ms: %.1f\n", key.c_str(), median(first));
  }
  std::snprintf(line, sizeof line,
                "\nGrid optimum (8-connected A* %.0f ms + cost-aware shortcutting): J = %.1f, "
                "%.1f m, %.2f m on grass. %d runs x %.1f s per planner (ompl::tools::Benchmark), "
                "navigation world seed %llu, truth cost grid %d x %d at %.2f m, w = %.1f.\n",
                grid_ms, ref.cost, ref.length_m, ref.vegetation_m, bench_runs,
                cfg.time_budget_s, static_cast<unsigned long long>(seed), grid.width,
                grid.height, grid.resolution, cfg.cost.vegetation_weight);
  table += line;
  std::fprintf(stderr, "\n%s\n", table.c_str());
  if (!table_file.empty()) {
    FILE* f = std::fopen(table_file.c_str(), "w");
    if (!f || std::fputs(table.c_str(), f) < 0 || std::fclose(f) != 0) {
      std::fprintf(stderr, "bench_planner: cannot write %s\n", table_file.c_str());
      return 1;
    }
  }
  return 0;
}
