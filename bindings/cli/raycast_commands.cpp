#include "raycast_commands.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <thread>

#include <octomap/OcTree.h>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "checks.hpp"
#include "incline/core/beam_pattern.hpp"
#include "incline/core/random.hpp"
#include "incline/eval/workload.hpp"
#include "incline/eval/world.hpp"
#include "incline/mapping/octree_io.hpp"
#include "incline/raycast/agreement.hpp"
#include "incline/raycast/octree_ray_caster.hpp"
#include "incline/raycast/voxel_grid.hpp"
#include "json_report.hpp"

namespace incline::cli {
namespace {

/// Bounds of one workload: 2 x 10^7 rays are 0.9 GB of rays and results.
constexpr double kMaxParticles = 100000;
constexpr std::size_t kMaxRays = 20000000;

using nlohmann::json;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// The workload both commands cast: poses above the map's ground, the
/// sensor's beams from each.
struct Workload {
  std::unique_ptr<octomap::OcTree> tree;
  std::vector<Ray> rays;
  std::size_t occupied_voxels{0};
};

Workload make_workload(const RaycastOptions& o) {
  const BeamPattern pattern = beam_pattern(o.sensor);  // unknown names throw here
  // Before the map and the poses: a workload past the bound allocates nothing.
  const std::size_t rays = o.particles * pattern.directions.size();
  if (rays > kMaxRays) {
    throw std::invalid_argument("--particles " + std::to_string(o.particles) + " x " +
                                std::to_string(pattern.directions.size()) + " beams of " +
                                o.sensor + " = " + std::to_string(rays) +
                                " rays, more than the limit of " + std::to_string(kMaxRays));
  }
  Workload w;
  std::cerr << "loading map " << o.map << " ...\n";
  w.tree = load_octree_arg(o.map);
  const raycast::VoxelGrid grid(*w.tree);
  if (grid.empty()) throw std::runtime_error(o.map + ": the map has no occupied voxels");
  w.occupied_voxels = grid.occupied_count();
  eval::PoseSamplingParams sampling;
  sampling.count = o.particles;
  sampling.seed = o.seed;
  if (o.poses != "spread" && o.poses != "converged") {
    throw std::invalid_argument("--poses must be spread or converged (got '" + o.poses + "')");
  }
  if (o.order != "particle-major" && o.order != "beam-major") {
    throw std::invalid_argument("--order must be particle-major or beam-major (got '" + o.order +
                                "')");
  }
  auto poses = eval::sample_sensor_poses(grid, sampling);
  if (o.poses == "converged") {  // a cloud around the first pose
    Rng rng(o.seed, 0x636c6f7564ULL);
    for (std::size_t i = 1; i < poses.size(); ++i) {
      Eigen::Isometry3f p = poses[0];
      p.translation() += Eigen::Vector3f(static_cast<float>(0.2 * rng.normal()),
                                         static_cast<float>(0.2 * rng.normal()), 0.0F);
      p.linear() = p.linear() * Eigen::AngleAxisf(static_cast<float>(0.05 * rng.normal()),
                                                  Eigen::Vector3f::UnitZ())
                                    .toRotationMatrix();
      poses[i] = p;
    }
  }
  w.rays = eval::make_rays(poses, pattern, o.max_range_m);
  if (o.order == "beam-major") {
    const std::size_t beams = pattern.directions.size();
    std::vector<Ray> reordered;
    reordered.reserve(w.rays.size());
    for (std::size_t b = 0; b < beams; ++b) {
      for (std::size_t p = 0; p < poses.size(); ++p) reordered.push_back(w.rays[p * beams + b]);
    }
    w.rays = std::move(reordered);
  }
  std::cerr << o.particles << " particles x " << pattern.directions.size() << " beams (" << o.sensor
            << ") = " << w.rays.size() << " rays, max range " << o.max_range_m << " m\n";
  return w;
}

json result_json(const RayResult& r) {
  json j{{"status", std::string(to_string(r.status))}, {"range_m", r.range_m}};
  if (r.status == RayStatus::kHit || r.status == RayStatus::kOriginOccupied) {
    j["voxel_centre"] = {r.voxel_centre.x(), r.voxel_centre.y(), r.voxel_centre.z()};
  }
  return j;
}

json common_json(const RaycastOptions& o, const Workload& w) {
  return json{{"map", o.map},
              {"sensor", o.sensor},
              {"particles", o.particles},
              {"max_range_m", o.max_range_m},
              {"seed", o.seed},
              {"resolution_m", w.tree->getResolution()},
              {"occupied_voxels", w.occupied_voxels},
              {"rays", w.rays.size()}};
}

int run_verify(const RaycastOptions& o) {
  Workload w = make_workload(o);
  raycast::CasterParams params;
  params.threads = o.threads;
  std::vector<RayResult> ref(w.rays.size());
  std::vector<RayResult> cand(w.rays.size());
  auto t0 = Clock::now();
  const auto octomap = raycast::make_caster("octomap", *w.tree, params);
  std::cerr << "casting with octomap (reference) ...\n";
  octomap->cast(w.rays, ref);
  std::cerr << "  " << seconds_since(t0) << " s\n";
  t0 = Clock::now();
  const auto embree = raycast::make_caster("embree", *w.tree, params);
  std::cerr << "casting with embree ...\n";
  embree->cast(w.rays, cand);
  std::cerr << "  " << seconds_since(t0) << " s (including the scene build)\n";

  const raycast::AgreementReport rep =
      raycast::compare_results(w.rays, ref, cand, w.tree->getResolution());
  const bool passed = rep.same_hit_miss >= o.min_agreement && rep.same_voxel >= o.min_agreement;

  json j = common_json(o, w);
  j["same_hit_miss"] = rep.same_hit_miss;
  j["same_voxel"] = rep.same_voxel;
  j["both_hit"] = rep.both_hit;
  j["range_diff_max_m"] = rep.range_diff_max_m;
  j["range_diff_p999_m"] = rep.range_diff_p999_m;
  j["range_diff_median_m"] = rep.range_diff_median_m;
  j["disagreement_count"] = rep.disagreements;
  j["categories"] = rep.categories;
  j["min_agreement"] = o.min_agreement;
  j["passed"] = passed;
  json list = json::array();
  for (const auto& d : rep.examples) {
    list.push_back({{"index", d.index},
                    {"category", raycast::to_string(d.category)},
                    {"origin", {d.ray.origin.x(), d.ray.origin.y(), d.ray.origin.z()}},
                    {"direction", {d.ray.direction.x(), d.ray.direction.y(), d.ray.direction.z()}},
                    {"max_range_m", d.ray.max_range_m},
                    {"octomap", result_json(d.reference)},
                    {"embree", result_json(d.candidate)}});
  }
  j["disagreements"] = list;
  write_json(o.json_out, j);

  std::printf("rays               %zu\n", rep.rays);
  std::printf("same hit/miss      %.6f\n", rep.same_hit_miss);
  std::printf("same voxel         %.6f\n", rep.same_voxel);
  std::printf("range diff max     %.3g m (p99.9 %.3g m, over %zu rays hit by both)\n",
              rep.range_diff_max_m, rep.range_diff_p999_m, rep.both_hit);
  std::printf("disagreements      %zu", rep.disagreements);
  for (const auto& [name, count] : rep.categories) std::printf("  %s: %zu", name.c_str(), count);
  std::printf("\n%s (min agreement %.6f)\n", passed ? "PASS" : "FAIL", o.min_agreement);
  return passed ? 0 : 2;
}

/// A backend with options: "embree", "embree:unit-quads+packet1",
/// "octomap:unclipped". Options: merged-quads, unit-quads, leaf-boxes, no-robust, high (BVH
/// quality), packet1/4/8/16, lane-by-lane (Embree), unclipped (OctoMap), threadsN (either).
struct BackendSpec {
  std::string label;
  std::string backend;
  raycast::CasterParams params;
};

BackendSpec parse_backend(const std::string& spec, int threads) {
  BackendSpec b{spec, spec.substr(0, spec.find(':')), {}};
  b.params.threads = threads;
  const auto known = raycast::caster_backends();
  if (std::find(known.begin(), known.end(), b.backend) == known.end()) {
    throw std::invalid_argument("--backends: unknown backend '" + b.backend + "'");
  }
  if (spec.find(':') == std::string::npos) return b;
  std::string rest = spec.substr(spec.find(':') + 1);
  while (!rest.empty()) {
    const std::string opt = rest.substr(0, rest.find('+'));
    rest = rest.find('+') == std::string::npos ? "" : rest.substr(rest.find('+') + 1);
    if (b.backend == "embree" && opt == "merged-quads") {
      b.params.geometry = raycast::CasterParams::Geometry::kMergedQuads;
    } else if (b.backend == "embree" && opt == "unit-quads") {
      b.params.geometry = raycast::CasterParams::Geometry::kUnitQuads;
    } else if (b.backend == "embree" && opt == "leaf-boxes") {
      b.params.geometry = raycast::CasterParams::Geometry::kLeafBoxes;
    } else if (b.backend == "embree" && opt == "high") {
      b.params.high_quality_bvh = true;
    } else if (b.backend == "embree" && opt == "lane-by-lane") {
      b.params.lane_parallel = false;
    } else if (b.backend == "embree" && opt == "no-robust") {
      b.params.robust = false;
    } else if (b.backend == "embree" && opt.rfind("packet", 0) == 0) {
      b.params.packet_width = std::atoi(opt.c_str() + 6);
    } else if (opt.rfind("threads", 0) == 0) {
      b.params.threads = std::atoi(opt.c_str() + 7);  // overrides --threads
    } else if (b.backend == "embree" && opt == "bare") {
      b.params.bare_traversal = true;
    } else if (b.backend == "octomap" && opt == "unclipped") {
      b.params.clip_to_map = false;
    } else {
      throw std::invalid_argument("--backends: unknown option '" + opt + "' for " + b.backend);
    }
  }
  return b;
}

int run_bench(const RaycastOptions& o) {
  if (o.repeats < 1) throw std::invalid_argument("--repeats must be >= 1");
  std::vector<BackendSpec> specs;
  for (const auto& b : o.backends) specs.push_back(parse_backend(b, o.threads));
  Workload w = make_workload(o);
  json j = common_json(o, w);
  j["threads"] = o.threads > 0 ? o.threads : static_cast<int>(std::thread::hardware_concurrency());
  j["backends"] = json::object();
  j["poses"] = o.poses;
  j["order"] = o.order;

  std::vector<std::unique_ptr<raycast::OctreeRayCaster>> casters;
  for (const auto& spec : specs) {
    // The first scene build in a process pays one-off start-up costs.
    (void)raycast::make_caster(spec.backend, *w.tree, spec.params);
    casters.push_back(raycast::make_caster(spec.backend, *w.tree, spec.params));
  }
  // Rounds interleave the backends, so drift in machine speed hits all alike.
  std::vector<std::vector<double>> times(specs.size());
  std::vector<std::size_t> hits(specs.size(), 0);
  std::vector<RayResult> results(w.rays.size());
  const auto started = Clock::now();
  for (int r = 0; r < o.repeats; ++r) {
    for (std::size_t b = 0; b < specs.size(); ++b) {
      std::cerr << "round " << r + 1 << "/" << o.repeats << ": " << specs[b].label << " ...\n";
      // A short untimed cast first wakes the caster's worker threads, so the
      // timed one measures throughput, not thread wake-up.
      const std::size_t warm = std::min<std::size_t>(w.rays.size(), 16384);
      casters[b]->cast(std::span<const Ray>(w.rays).first(warm),
                       std::span<RayResult>(results).first(warm));
      const auto t0 = Clock::now();
      casters[b]->cast(w.rays, results);
      times[b].push_back(seconds_since(t0));
      hits[b] = static_cast<std::size_t>(
          std::count_if(results.begin(), results.end(),
                        [](const RayResult& x) { return x.status == RayStatus::kHit; }));
    }
    if (seconds_since(started) > 120.0) break;  // slow backends: enough rounds
  }
  for (std::size_t b = 0; b < specs.size(); ++b) {
    std::vector<double> t = times[b];
    std::sort(t.begin(), t.end());
    const double median = t[t.size() / 2];
    const raycast::BuildInfo& info = casters[b]->build_info();
    const double rate = static_cast<double>(w.rays.size()) / median;
    j["backends"][specs[b].label] = {
        {"rays_per_s", rate},
        {"threads", specs[b].params.threads > 0
                        ? specs[b].params.threads
                        : static_cast<int>(std::thread::hardware_concurrency())},
        {"cast_s", median},
        {"rounds", t.size()},
        {"build_s", info.build_s},
        {"memory_mb", static_cast<double>(info.memory_bytes) / 1e6},
        {"primitives", info.primitives},
        {"representation", info.representation},
        {"hit_fraction", static_cast<double>(hits[b]) / static_cast<double>(w.rays.size())}};
    std::printf("%-24s %9.3f Mrays/s  build %.3f s  %8.1f MB  %9zu %s\n", specs[b].label.c_str(),
                rate / 1e6, info.build_s, static_cast<double>(info.memory_bytes) / 1e6,
                info.primitives, info.representation.c_str());
  }
  const json& be = j["backends"];
  if (be.contains("embree") && be.contains("octomap")) {
    const double s =
        be["embree"]["rays_per_s"].get<double>() / be["octomap"]["rays_per_s"].get<double>();
    j["speedup"] = s;
    std::printf("speedup  %.1fx (embree rays/s over octomap rays/s)\n", s);
  }
  if (be.contains("embree") && be.contains("octomap:unclipped")) {
    const double s = be["embree"]["rays_per_s"].get<double>() /
                     be["octomap:unclipped"]["rays_per_s"].get<double>();
    j["speedup_vs_unclipped_castray"] = s;
    std::printf("speedup  %.1fx (embree over plain castRay, as upstream calls it)\n", s);
  }
  if (be.contains("embree") && be.contains("embree:bare")) {
    const double s =
        be["embree:bare"]["rays_per_s"].get<double>() / be["embree"]["rays_per_s"].get<double>();
    j["bare_over_embree"] = s;
    std::printf("overhead %.2fx (Embree's bare traversal rays/s over the caster's)\n", s);
  }
  if (be.contains("embree") && be.contains("embree:threads2") && o.threads == 1) {
    const double s = be["embree:threads2"]["rays_per_s"].get<double>() /
                     be["embree"]["rays_per_s"].get<double>();
    j["embree_scaling_2_threads"] = s;
    std::printf("scaling  %.2fx (embree on 2 threads over 1)\n", s);
  }
  write_json(o.json_out, j);
  return 0;
}

void add_common(CLI::App* cmd, RaycastOptions& o) {
  cmd->add_option("--map", o.map, "map YAML, .ot/.bt OctoMap, or 'builtin'")->required();
  cmd->add_option("--sensor", o.sensor,
                  "beam pattern: vlp16, os1-64, os1-128, helios-32, hokuyo-ut")
      ->capture_default_str();
  cmd->add_option("--particles", o.particles, "sensor poses to cast from")
      ->check(integer_in(1, kMaxParticles))
      ->capture_default_str();
  cmd->add_option("--max-range", o.max_range_m, "max range, metres")
      ->check(finite_in(1e-3, 1e4))
      ->capture_default_str();
  cmd->add_option("--seed", o.seed, "random seed for the poses")
      ->check(seed_check())
      ->capture_default_str();
  cmd->add_option("--threads", o.threads, "threads per cast, 0 = all cores")
      ->check(integer_in(0, 4096))
      ->capture_default_str();
  cmd->add_option("--json", o.json_out, "write the report as JSON to this file");
}

}  // namespace

std::unique_ptr<octomap::OcTree> load_octree_arg(const std::string& map) {
  if (map == "builtin") return eval::make_builtin_octree();
  return mapping::load_octree(map);
}

void add_raycast_commands(CLI::App& app, RaycastOptions& o, int& exit_code) {
  CLI::App* raycast = app.add_subcommand("raycast", "ray-casting engine: verify and benchmark");
  raycast->require_subcommand(1);

  CLI::App* verify = raycast->add_subcommand(
      "verify", "cast the same rays with embree and octomap and compare them ray for ray");
  add_common(verify, o);
  verify
      ->add_option("--min-agreement", o.min_agreement,
                   "exit non-zero when same hit/miss or same voxel falls below this")
      ->check(finite_in(0.0, 1.0))
      ->capture_default_str();
  verify->callback([&] { exit_code = run_verify(o); });

  CLI::App* bench = raycast->add_subcommand("bench", "time each backend on the same rays");
  add_common(bench, o);
  bench
      ->add_option(
          "--backends", o.backends,
          "comma-separated backends, each with optional ':opt+opt' (embree: unit-quads, "
          "leaf-boxes, "
          "no-robust, high, packet1/4/8/16, lane-by-lane, bare (the engine's traversal alone); "
          "octomap: unclipped; both: "
          "threadsN)")
      ->delimiter(',')
      ->capture_default_str();
  bench->add_option("--repeats", o.repeats, "timed rounds per backend (median is reported)")
      ->capture_default_str();
  bench
      ->add_option("--poses", o.poses,
                   "spread (over the map) or converged (around one pose: 0.2 m, 0.05 rad)")
      ->capture_default_str();
  bench
      ->add_option("--order", o.order,
                   "particle-major (each pose's beams together, as the correction casts) or "
                   "beam-major (the same beam of consecutive poses together)")
      ->capture_default_str();
  bench->callback([&] { exit_code = run_bench(o); });
}

}  // namespace incline::cli
