// Benchmarks the VegetationMap insertion against plain OctoMap on the same simulated sweeps in
// the same run, alternating rounds and keeping the best of each (the machine is shared):
//   octomap_insert_points_per_s  octomap::OcTree::insertPointCloud with ray casting, as
//                                octomap_server inserts a cloud (key sets per cloud, then
//                                updateNode per key), one cloud per scan line from that line's
//                                laser origin (the true viewpoint; a whole sweep from one
//                                origin would cast wrong rays while the robot moves)
//   map_points_per_s_raycast     ours with ray casting (occupancy + vegetation): same origins,
//                                same max range, one key set per sweep, one tree descent
//   map_points_per_s             ours with the default settings (no ray casting)
//   map_speedup_raycast, map_speedup, map_bytes_per_voxel, ...
//   octomap_sweep_cloud_points_per_s  (for reference) OctoMap with the whole sweep as one
//                                cloud from its middle line's origin: OctoMap's own key sets
//                                per sweep, but rays from one viewpoint (wrong while moving)
// p_vegetation per point stands in for the classifier: 0.9 on vegetation, 0.1 on street
// (simulator truth), the prior 0.5 beyond 5 m and on other materials (no evidence).
//   bench_map [--scenario campus] [--seed N] [--sweeps N] [--rounds N] [--max-range M]
#include <octomap/OcTree.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "tool_args.hpp"
#include "vegetation_nav/core/datasets/remission_dataset.hpp"
#include "vegetation_nav/core/map/vegetation_map.hpp"

using namespace vegetation_nav;

namespace {

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void usage() {
  std::fprintf(stderr,
               "usage: bench_map [--scenario campus] [--seed N] [--sweeps N] [--rounds N]\n"
               "                 [--max-range M]\n"
               "  --scenario S   simulated scenario (default campus: Powerbot, fixed -20 deg)\n"
               "  --seed N       world seed (default 1)\n"
               "  --sweeps N     sweeps inserted per round (default 40, 1 s each on the campus)\n"
               "  --rounds N     alternating rounds, best of each kept (default 3)\n"
               "  --max-range M  [m] max range of both inserters, also the ray length (30)\n");
}

struct Sample {
  Sweep sweep;
  std::vector<float> p;
  std::vector<octomap::Pointcloud> lines;  ///< valid points of each scan line
  std::vector<octomap::point3d> origins;
  octomap::Pointcloud all;  ///< every valid point (the one-cloud reference)
};

}  // namespace

int main(int argc, char** argv) {
  std::string scenario = "campus";
  uint64_t seed = 1;
  std::size_t n_sweeps = 40, rounds = 3;
  double max_range = 30.0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] { return vegetation_nav::tools::argValue(argc, argv, &i, a); };
    if (a == "--scenario")
      scenario = next();
    else if (a == "--seed")
      seed = vegetation_nav::tools::argUint(next());
    else if (a == "--sweeps")
      n_sweeps = vegetation_nav::tools::argUint(next());
    else if (a == "--rounds")
      rounds = vegetation_nav::tools::argUint(next());
    else if (a == "--max-range")
      max_range = vegetation_nav::tools::argDouble(next());
    else if (a == "-h" || a == "--help") {
      usage();
      return 0;
    } else {
      std::fprintf(stderr, "bench_map: unknown argument '%s'\n", a.c_str());
      usage();
      return 2;
    }
  }
  if (n_sweeps == 0 || rounds == 0 || !(max_range > 0)) {
    std::fprintf(stderr, "bench_map: --sweeps, --rounds and --max-range must be > 0\n");
    return 2;
  }

  // ---- the sweeps (simulated once, shared by every inserter) ----
  std::vector<Sample> samples;
  SimSweepConfig sc;
  sc.scenario = scenario;
  sc.seed = seed;
  sc.max_sweeps = n_sweeps;
  // max_sweeps only stops the delivery: end the simulation soon after the last sweep too.
  sc.duration = 3.0 * static_cast<double>(n_sweeps) + 10.0;  // nodding sweeps take 2.5 s
  SimSweepInfo info;
  std::string err;
  std::fprintf(stderr, "bench_map: simulating %zu sweeps of scenario %s seed %llu\n", n_sweeps,
               scenario.c_str(), static_cast<unsigned long long>(seed));
  std::size_t valid_points = 0;
  if (!simulateSweeps(
          sc,
          [&](const Sweep& s, const std::vector<Material>& truth) {
            Sample smp;
            smp.sweep = s;
            smp.p.resize(s.points.size(), 0.5f);
            smp.lines.resize(s.scans);
            smp.origins.resize(s.scans);
            for (uint32_t r = 0; r < s.scans; ++r) {
              const float* o = s.rows[r].origin;
              smp.origins[r] = octomap::point3d(o[0], o[1], o[2]);
            }
            for (std::size_t k = 0; k < s.points.size(); ++k) {
              const SweepPoint& pt = s.points[k];
              if (!pt.valid()) continue;
              ++valid_points;
              smp.lines[k / s.beams].push_back(pt.x, pt.y, pt.z);
              smp.all.push_back(pt.x, pt.y, pt.z);
              if (pt.range <= 5.0f) {
                if (isVegetation(truth[k])) smp.p[k] = 0.9f;
                if (isStreet(truth[k])) smp.p[k] = 0.1f;
              }
            }
            samples.push_back(std::move(smp));
          },
          &info, &err)) {
    std::fprintf(stderr, "bench_map: %s\n", err.c_str());
    return 1;
  }
  if (samples.empty() || samples.front().sweep.rows.size() != samples.front().sweep.scans) {
    std::fprintf(stderr, "bench_map: no sweeps with per-line origins were simulated\n");
    return 1;
  }
  std::fprintf(stderr, "bench_map: %zu sweeps, %zu valid points\n", samples.size(), valid_points);

  VegetationMapConfig ray_cfg, def_cfg;
  ray_cfg.ray_casting = true;
  ray_cfg.max_range_m = ray_cfg.max_ray_length_m = max_range;
  def_cfg.max_range_m = def_cfg.max_ray_length_m = max_range;

  double best_octo = 1e30, best_ray = 1e30, best_def = 1e30, best_layers = 1e30;
  double best_octo_sweep = 1e30;
  std::size_t octo_leaves = 0, octo_bytes = 0;
  double ray_bytes_per_voxel = 0, def_bytes_per_voxel = 0, def_height_bytes_per_voxel = 0;
  std::size_t ray_leaves = 0, def_leaves = 0;
  VegetationMapStats ray_stats, def_stats;
  for (std::size_t round = 0; round < rounds; ++round) {
    {  // plain OctoMap
      octomap::OcTree tree(def_cfg.resolution_m);
      tree.setProbHit(def_cfg.prob_hit);
      tree.setProbMiss(def_cfg.prob_miss);
      tree.setClampingThresMin(def_cfg.occupancy_clamp_min);
      tree.setClampingThresMax(def_cfg.occupancy_clamp_max);
      const double t0 = now();
      for (const Sample& s : samples)
        for (std::size_t r = 0; r < s.lines.size(); ++r)
          if (s.lines[r].size())
            tree.insertPointCloud(s.lines[r], s.origins[r], max_range, false, false);
      best_octo = std::min(best_octo, now() - t0);
      octo_leaves = tree.getNumLeafNodes();
      octo_bytes = tree.memoryUsage();
    }
    {  // OctoMap, one cloud per sweep (reference)
      octomap::OcTree tree(def_cfg.resolution_m);
      tree.setProbHit(def_cfg.prob_hit);
      tree.setProbMiss(def_cfg.prob_miss);
      tree.setClampingThresMin(def_cfg.occupancy_clamp_min);
      tree.setClampingThresMax(def_cfg.occupancy_clamp_max);
      const double t0 = now();
      for (const Sample& s : samples)
        tree.insertPointCloud(s.all, s.origins[s.origins.size() / 2], max_range, false, false);
      best_octo_sweep = std::min(best_octo_sweep, now() - t0);
    }
    {  // ours, ray casting
      VegetationMap map(ray_cfg);
      const double t0 = now();
      for (const Sample& s : samples) map.insertSweep(s.sweep, s.p, Eigen::Isometry3d::Identity());
      best_ray = std::min(best_ray, now() - t0);
      ray_bytes_per_voxel = map.bytesPerVoxel();
      ray_leaves = map.tree().getNumLeafNodes();
      ray_stats = map.stats();
    }
    {  // ours, defaults (+ the 2D layers, timed apart)
      VegetationMap map(def_cfg);
      double t_layers = 0;
      const double t0 = now();
      for (const Sample& s : samples) {
        map.insertSweep(s.sweep, s.p, Eigen::Isometry3d::Identity());
        const double tl = now();
        map.updateLayers();
        t_layers += now() - tl;
      }
      best_def = std::min(best_def, now() - t0 - t_layers);
      best_layers = std::min(best_layers, t_layers);
      def_bytes_per_voxel = map.bytesPerVoxel();
      def_leaves = map.tree().getNumLeafNodes();
      def_height_bytes_per_voxel =
          def_leaves ? static_cast<double>(map.columnHeightBytes()) / def_leaves : 0.0;
      def_stats = map.stats();
    }
    std::fprintf(stderr,
                 "round %zu/%zu: octomap %.3f s, ours raycast %.3f s, ours default %.3f s "
                 "(best so far)\n",
                 round + 1, rounds, best_octo, best_ray, best_def);
  }
  const double n = static_cast<double>(valid_points);
  std::printf("scenario: %s\nseed: %llu\n", scenario.c_str(), static_cast<unsigned long long>(seed));
  std::printf("sweeps: %zu\npoints: %zu\nrounds: %zu\nmax_range_m: %g\nresolution_m: %g\n",
              samples.size(), valid_points, rounds, max_range, def_cfg.resolution_m);
  std::printf("octomap_insert_points_per_s: %.0f\n", n / best_octo);
  std::printf("map_points_per_s_raycast: %.0f\n", n / best_ray);
  std::printf("map_points_per_s: %.0f\n", n / best_def);
  std::printf("map_speedup_raycast: %.2f\n", best_octo / best_ray);
  std::printf("map_speedup: %.2f\n", best_octo / best_def);
  std::printf("octomap_sweep_cloud_points_per_s: %.0f\n", n / best_octo_sweep);
  std::printf("map_speedup_raycast_vs_sweep_cloud: %.2f\n", best_octo_sweep / best_ray);
  std::printf("map_layers_ms_per_sweep: %.2f\n", 1e3 * best_layers / samples.size());
  std::printf("map_node_bytes: %zu\n", sizeof(VegetationOcTreeNode));
  std::printf("octomap_node_bytes: %zu\n", sizeof(octomap::OcTreeNode));
  std::printf("map_bytes_per_voxel: %.2f\n", def_bytes_per_voxel);
  std::printf("map_bytes_per_voxel_raycast: %.2f\n", ray_bytes_per_voxel);
  // The per-column sub-voxel heights (a 2D grid beside the tree, like the layers).
  std::printf("map_column_height_bytes_per_voxel: %.2f\n", def_height_bytes_per_voxel);
  std::printf("octomap_bytes_per_voxel: %.2f\n",
              octo_leaves ? static_cast<double>(octo_bytes) / octo_leaves : 0.0);
  std::printf("map_leaves: %zu\nmap_leaves_raycast: %zu\noctomap_leaves: %zu\n", def_leaves,
              ray_leaves, octo_leaves);
  std::printf("map_hit_updates_per_sweep: %.0f\n",
              double(def_stats.voxel_hit_updates) / samples.size());
  std::printf("map_free_updates_per_sweep_raycast: %.0f\n",
              double(ray_stats.voxel_free_updates) / samples.size());
  std::printf("map_ray_voxels_per_sweep_raycast: %.0f\n",
              double(ray_stats.ray_voxels) / samples.size());
  return 0;
}
