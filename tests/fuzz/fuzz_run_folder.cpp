// Fuzz target: a run folder (bench/eval's run.yaml, odometry.csv, imu.csv,
// ground_truth.tum, scans.csv and the scans' .bin files) read, replayed
// through the localizer on a small map and scored, as `incline localize
// --run` does. A short simulated run on a walled yard is the base; the
// input's first byte picks the file it replaces, the rest is the file.
// Every input must replay or throw RunError (or another runtime_error, as
// "nothing to score") or std::invalid_argument: no
// crash, no hang, and no estimate that is not finite (that aborts: a
// silently wrong answer).

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <unistd.h>
#include <yaml-cpp/exceptions.h>

#include "fuzz_run_folder.hpp"
#include "incline/core/presets.hpp"
#include "incline/eval/replay.hpp"
#include "incline/eval/run.hpp"
#include "incline/mapping/map_casters.hpp"

namespace {

namespace fs = std::filesystem;

/// The base run's folder, its files' bytes, and what it replays against.
struct Base {
  fs::path dir;
  incline::fuzz::RunFiles files;
  incline::mapping::Map map;
  std::unique_ptr<incline::RayCaster> caster;
  incline::LocalizerParams params;
};

const Base& base() {
  static const Base b = [] {
    Base x;
    x.dir = fs::temp_directory_path() / ("incline_fuzz_" + std::to_string(::getpid()) + "_run");
    x.files = incline::fuzz::base_run_files(x.dir);
    x.map = incline::fuzz::base_run_map();
    x.caster = incline::mapping::make_map_caster("embree", x.map, {});
    // The default preset's laser and lidar at a few particles and beams.
    const incline::Preset& p = incline::preset("default");
    x.params = p.params;
    x.params.sources = {p.source("laser", incline::SourceParams::Type::kLaser),
                        p.source("lidar", incline::SourceParams::Type::kPointCloud)};
    for (auto& s : x.params.sources) s.point_step = 16;
    x.params.reseed.min_particles = 20;
    x.params.reseed.max_particles = 40;
    x.params.init_pose = incline::fuzz::base_run_start();
    return x;
  }();
  return b;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const Base& b = base();
  if (size == 0) return 0;
  // Every file as the base has it, then the one picked replaced by the input.
  for (const auto& [name, bytes] : b.files) incline::fuzz::write_file(b.dir / name, bytes);
  const std::string& name = b.files[data[0] % b.files.size()].first;
  incline::fuzz::write_file(b.dir / name, data + 1, size - 1);
  try {
    const incline::eval::Run run = incline::eval::read_run(b.dir);
    const incline::eval::DiskScans scans(run, b.dir);
    const incline::eval::Replay r =
        incline::eval::replay(run, scans, *b.caster, b.map.grid, b.params);
    for (const incline::eval::Step& s : r.steps) {
      if (!s.pose.all_finite() || !std::isfinite(s.quality)) std::abort();  // silently wrong
    }
    (void)incline::eval::score(r, run.ground_truth, 0.0);
  } catch (const YAML::Exception&) {
    std::abort();  // yaml-cpp's own error escaped: the message names no file
  } catch (const std::runtime_error&) {
    // The expected answer to a bad file (RunError), or to one that leaves
    // nothing to score.
  } catch (const std::invalid_argument&) {
    // A run the localizer or the scoring cannot use (no data to score).
  }
  return 0;
}
