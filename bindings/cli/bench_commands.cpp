#include "bench_commands.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <thread>

#include <octomap/OcTree.h>
#include <nlohmann/json.hpp>

#include "checks.hpp"
#include "incline/core/beam_pattern.hpp"
#include "incline/core/correction.hpp"
#include "incline/core/random.hpp"
#include "incline/eval/workload.hpp"
#include "incline/raycast/octree_ray_caster.hpp"
#include "incline/raycast/voxel_grid.hpp"
#include "json_report.hpp"
#include "raycast_commands.hpp"

namespace incline::cli {
namespace {

using Clock = std::chrono::steady_clock;

int run_bench_correction(const BenchCorrectionOptions& o) {
  if (o.point_step < 1) throw std::invalid_argument("--point-step must be >= 1");
  if (!(o.max_range_m > 0.0F) || !std::isfinite(o.max_range_m)) {
    throw std::invalid_argument("--max-range must be a finite number > 0");
  }
  if (o.repeats < 1) throw std::invalid_argument("--repeats must be >= 1");
  if (o.backends.empty()) throw std::invalid_argument("--backends: name at least one");
  (void)beam_pattern(o.sensor);  // fail on an unknown sensor before loading the map
  std::cerr << "loading map " << o.map << " ...\n";
  const std::unique_ptr<octomap::OcTree> tree = load_octree_arg(o.map);
  raycast::CasterParams params;
  params.threads = o.threads;
  std::vector<std::unique_ptr<raycast::OctreeRayCaster>> casters;
  for (const std::string& b : o.backends) casters.push_back(raycast::make_caster(b, *tree, params));
  const auto workload = eval::make_correction_workload(raycast::VoxelGrid(*tree), *casters.front(),
                                                       beam_pattern(o.sensor), o.particles,
                                                       o.point_step, o.max_range_m, o.seed);
  const eval::CorrectionWorkload& w = *workload;
  const std::size_t readings = w.batch.readings.ranges_m.size();
  const std::size_t rays = readings * o.particles;
  std::cerr << o.particles << " particles x " << readings << " readings (" << o.sensor
            << ", point step " << o.point_step << ") = " << rays << " rays per correction\n";

  std::vector<Corrector> correctors(casters.size());
  std::vector<std::vector<double>> times(casters.size());
  std::vector<double> quality(casters.size(), 0.0);
  const auto started = Clock::now();
  for (int round = 0; round < o.repeats; ++round) {
    for (std::size_t b = 0; b < casters.size(); ++b) {
      std::cerr << "round " << round + 1 << "/" << o.repeats << ": " << o.backends[b] << " ...\n";
      if (round == 0) {  // untimed: allocates the scratch, wakes the threads
        ParticleSet warm = w.particles;
        correctors[b].correct(warm, {&w.batch, 1}, *casters[b]);
      }
      ParticleSet p = w.particles;
      const auto t0 = Clock::now();
      const CorrectionStats stats = correctors[b].correct(p, {&w.batch, 1}, *casters[b]);
      times[b].push_back(std::chrono::duration<double>(Clock::now() - t0).count());
      quality[b] = stats.quality;
    }
    if (std::chrono::duration<double>(Clock::now() - started).count() > 120.0) break;
  }

  nlohmann::json j{
      {"map", o.map},
      {"sensor", o.sensor},
      {"particles", o.particles},
      {"readings", readings},
      {"rays", rays},
      {"point_step", o.point_step},
      {"max_range_m", o.max_range_m},
      {"seed", o.seed},
      {"threads",
       o.threads > 0 ? o.threads : static_cast<int>(std::thread::hardware_concurrency())},
      {"backends", nlohmann::json::object()}};
  for (std::size_t b = 0; b < casters.size(); ++b) {
    std::vector<double> t = times[b];
    std::sort(t.begin(), t.end());
    const double median = t[t.size() / 2];
    j["backends"][o.backends[b]] = {{"ms_per_correction", 1e3 * median},
                                    {"rays_per_s", static_cast<double>(rays) / median},
                                    {"rounds", t.size()},
                                    {"quality", quality[b]}};
    std::printf("%-10s %10.2f ms per correction  %8.2f Mrays/s  quality %.3f\n",
                o.backends[b].c_str(), 1e3 * median, static_cast<double>(rays) / median / 1e6,
                quality[b]);
  }
  const nlohmann::json& be = j["backends"];
  if (be.contains("embree") && be.contains("octomap")) {
    const double s = be["octomap"]["ms_per_correction"].get<double>() /
                     be["embree"]["ms_per_correction"].get<double>();
    j["speedup"] = s;
    std::printf("speedup    %.1fx (octomap ms over embree ms, same particles and readings)\n", s);
  }
  write_json(o.json_out, j);
  return 0;
}

}  // namespace

void add_bench_commands(CLI::App& app, BenchCorrectionOptions& o, int& exit_code) {
  CLI::App* bench = app.add_subcommand("bench", "benchmarks of the localizer");
  bench->require_subcommand(1);
  CLI::App* corr = bench->add_subcommand(
      "correction", "time one correction step (cast + score + weight update) per backend");
  corr->add_option("--map", o.map, "map YAML, .ot/.bt OctoMap, or 'builtin'")->required();
  corr->add_option("--particles", o.particles, "particles")
      ->check(integer_in(1, 100000))
      ->capture_default_str();
  corr->add_option("--sensor", o.sensor,
                   "beam pattern: vlp16, os1-64, os1-128, helios-32, hokuyo-ut")
      ->capture_default_str();
  corr->add_option("--max-range", o.max_range_m, "max range of the casts, metres")
      ->capture_default_str();
  corr->add_option("--point-step", o.point_step, "use every k-th beam")->capture_default_str();
  corr->add_option("--backends", o.backends, "comma-separated ray casters")
      ->delimiter(',')
      ->check(CLI::IsMember(raycast::caster_backends()))
      ->capture_default_str();
  corr->add_option("--threads", o.threads, "caster threads, 0 = all cores")
      ->check(integer_in(0, 4096))
      ->capture_default_str();
  corr->add_option("--seed", o.seed, "random seed of the pose and particles")
      ->check(seed_check())
      ->capture_default_str();
  corr->add_option("--repeats", o.repeats, "timed rounds per backend (median reported)")
      ->capture_default_str();
  corr->add_option("--json", o.json_out, "write the report as JSON to this file");
  corr->callback([&] { exit_code = run_bench_correction(o); });
}

}  // namespace incline::cli
