// Google Benchmark suite of the ray casters: BM_Cast_<Backend>/<map> casts
// the vlp16 beams of 20 sensor poses (576,000 rays, 10 m max range) on one
// thread; items per second = rays per second. The OctoMap reference runs on
// the same rays, so every speed-up has its denominator. Shared maps are
// skipped (with a message) when ../shared/data is absent.
//
//   ./build/bench/raycast_bench --benchmark_format=json --benchmark_out=bench.json

#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <string>

#include <benchmark/benchmark.h>
#include <octomap/OcTree.h>

#include "incline/eval/workload.hpp"
#include "incline/eval/world.hpp"
#include "incline/mapping/octree_io.hpp"
#include "incline/raycast/octree_ray_caster.hpp"

namespace {

namespace fs = std::filesystem;
using namespace incline;

struct Input {
  std::unique_ptr<octomap::OcTree> tree;
  std::vector<Ray> rays;
};

/// Loads each map once per process.
const Input* input(const std::string& map) {
  static std::map<std::string, std::unique_ptr<Input>> cache;
  if (auto it = cache.find(map); it != cache.end()) return it->second.get();
  auto in = std::make_unique<Input>();
  if (map == "builtin") {
    in->tree = eval::make_builtin_octree();
  } else {
    const fs::path path = fs::path(INCLINE_SHARED_DATA_DIR) / map;
    if (!fs::exists(path)) return cache.emplace(map, nullptr).first->second.get();
    in->tree = mapping::load_octree(path);
  }
  const raycast::VoxelGrid grid(*in->tree);
  eval::PoseSamplingParams sampling;
  sampling.count = 20;
  in->rays =
      eval::make_rays(eval::sample_sensor_poses(grid, sampling), beam_pattern("vlp16"), 10.0F);
  return cache.emplace(map, std::move(in)).first->second.get();
}

void cast(benchmark::State& state, const std::string& backend, const std::string& map,
          raycast::CasterParams params) {
  const Input* in = input(map);
  if (in == nullptr) {
    state.SkipWithError(("shared data absent: " + map).c_str());
    return;
  }
  params.threads = static_cast<int>(state.range(0));
  const auto caster = raycast::make_caster(backend, *in->tree, params);
  std::vector<RayResult> results(in->rays.size());
  for (auto _ : state) {
    caster->cast(in->rays, results);
    benchmark::DoNotOptimize(results.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * in->rays.size()));
  state.counters["primitives"] = static_cast<double>(caster->build_info().primitives);
  state.counters["build_s"] = caster->build_info().build_s;
}

void register_all() {
  const char* maps[] = {"builtin", "maps/home.yaml", "maps/uneven_floor.yaml",
                        "maps/house_uneven.yaml", "real/catec.bt"};
  raycast::CasterParams merged;
  raycast::CasterParams unit;
  unit.geometry = raycast::CasterParams::Geometry::kUnitQuads;
  raycast::CasterParams boxes;
  boxes.geometry = raycast::CasterParams::Geometry::kLeafBoxes;
  raycast::CasterParams unclipped;
  unclipped.clip_to_map = false;
  for (const char* map : maps) {
    const std::string m = map;
    const std::string label = fs::path(m).stem().string();
    benchmark::RegisterBenchmark(("BM_Cast_Embree/" + label).c_str(),
                                 [m, merged](benchmark::State& s) { cast(s, "embree", m, merged); })
        ->Arg(1)
        ->Arg(2)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark(("BM_Cast_EmbreeUnitQuads/" + label).c_str(),
                                 [m, unit](benchmark::State& s) { cast(s, "embree", m, unit); })
        ->Arg(1)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark(("BM_Cast_EmbreeLeafBoxes/" + label).c_str(),
                                 [m, boxes](benchmark::State& s) { cast(s, "embree", m, boxes); })
        ->Arg(1)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark(
        ("BM_Cast_Octomap/" + label).c_str(),
        [m, merged](benchmark::State& s) { cast(s, "octomap", m, merged); })
        ->Arg(1)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime()
        ->Iterations(2);
    benchmark::RegisterBenchmark(
        ("BM_Cast_OctomapUnclipped/" + label).c_str(),
        [m, unclipped](benchmark::State& s) { cast(s, "octomap", m, unclipped); })
        ->Arg(1)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime()
        ->Iterations(2);
  }
}

}  // namespace

int main(int argc, char** argv) {
  register_all();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
