// Google Benchmark twin of `incline bench correction`: one correction step
// (cast every reading from every particle, score, update the weights) with
// each backend on the same particles and readings. BM_Correction_<Backend>/
// <particles>/<sensor>, sensor 0 = hokuyo-ut (1,081 readings), 1 = vlp16
// every 4th beam (7,200), 2 = vlp16 (28,800); items per second = rays.
// Runs on house_uneven (../shared/data; skipped with a message when absent)
// with all cores.
//
//   ./build/bench/correction_bench --benchmark_format=json --benchmark_out=corr.json

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <tuple>

#include <benchmark/benchmark.h>
#include <octomap/OcTree.h>

#include "incline/core/beam_pattern.hpp"
#include "incline/core/correction.hpp"
#include "incline/eval/workload.hpp"
#include "incline/mapping/octree_io.hpp"
#include "incline/raycast/octree_ray_caster.hpp"

namespace {

namespace fs = std::filesystem;
using namespace incline;

constexpr const char* kMap = "maps/house_uneven.yaml";

const octomap::OcTree* tree() {
  static const std::unique_ptr<octomap::OcTree> t = [] {
    const fs::path path = fs::path(INCLINE_SHARED_DATA_DIR) / kMap;
    return fs::exists(path) ? mapping::load_octree(path) : nullptr;
  }();
  return t.get();
}

const raycast::OctreeRayCaster& caster(const std::string& backend) {
  static std::map<std::string, std::unique_ptr<raycast::OctreeRayCaster>> cache;
  auto& c = cache[backend];
  if (!c) c = raycast::make_caster(backend, *tree());
  return *c;
}

/// One workload per (particles, sensor), its readings cast with Embree when
/// compiled in, so both backends score the same readings.
const eval::CorrectionWorkload& workload(std::size_t particles, int sensor) {
  static std::map<std::pair<std::size_t, int>, std::unique_ptr<eval::CorrectionWorkload>> cache;
  auto& w = cache[{particles, sensor}];
  if (!w) {
    const BeamPattern pattern = beam_pattern(sensor == 0 ? "hokuyo-ut" : "vlp16");
    w = eval::make_correction_workload(raycast::VoxelGrid(*tree()),
                                       caster(raycast::caster_backends().front()), pattern,
                                       particles, sensor == 1 ? 4 : 1, 10.0F, 1);
  }
  return *w;
}

void correction(benchmark::State& state, const std::string& backend) {
  if (tree() == nullptr) {
    state.SkipWithError((std::string("shared data absent: ") + kMap).c_str());
    return;
  }
  const eval::CorrectionWorkload& w =
      workload(static_cast<std::size_t>(state.range(0)), static_cast<int>(state.range(1)));
  const RayCaster& c = caster(backend);
  Corrector corrector;
  ParticleSet p = w.particles;
  corrector.correct(p, {&w.batch, 1}, c);  // allocates the scratch
  for (auto _ : state) {
    state.PauseTiming();
    p = w.particles;
    state.ResumeTiming();
    benchmark::DoNotOptimize(corrector.correct(p, {&w.batch, 1}, c));
  }
  state.SetItemsProcessed(
      state.iterations() *
      static_cast<std::int64_t>(w.particles.size() * w.batch.readings.ranges_m.size()));
}

void sweep(benchmark::internal::Benchmark* b) {
  for (const int particles : {50, 200, 500}) {
    for (const int sensor : {0, 1, 2}) b->Args({particles, sensor});
  }
  b->ArgNames({"particles", "sensor"})->Unit(benchmark::kMillisecond)->UseRealTime();
}

#ifdef INCLINE_HAVE_EMBREE
BENCHMARK_CAPTURE(correction, Embree, std::string("embree"))
    ->Apply(sweep)
    ->Name("BM_Correction_Embree");
#endif
BENCHMARK_CAPTURE(correction, Octomap, std::string("octomap"))
    ->Apply(sweep)
    ->Iterations(1)
    ->Name("BM_Correction_Octomap");

}  // namespace

BENCHMARK_MAIN();
