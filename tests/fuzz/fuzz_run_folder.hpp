#pragma once
// The run folder the run-folder fuzz target mutates (and its driver seeds
// from): 3 m across the tests' walled yard with the 2D laser and the 3D
// lidar at 5 Hz, simulated, written and read back as bytes.

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include "../eval/test_eval_world.hpp"
#include "incline/eval/simulator.hpp"
#include "incline/mapping/elevation_builder.hpp"
#include "scratch_file.hpp"

namespace incline::fuzz {

/// Each file of the base run the target may replace: its path in the run
/// folder and its bytes.
using RunFiles = std::vector<std::pair<std::string, std::vector<std::uint8_t>>>;

inline Pose3 base_run_start() { return Pose3::from_xyz_rpy(-6.0, -5.0, 0.0, 0.0, 0.0, 1.57); }

/// Simulates the base run into `dir` and returns the files the target
/// mutates: the run's YAML and CSVs, and the first scan of each sensor.
inline RunFiles base_run_files(const std::filesystem::path& dir) {
  eval::SimulationParams sp;
  sp.laser_rate_hz = sp.lidar_rate_hz = 5.0;
  const Pose3 start = base_run_start();
  eval::Simulation sim(testing::small_world(), {{-6.0, -3.0}, {-5.0, -3.0}},
                       {start.x(), start.y(), start.yaw()}, sp);
  eval::Run run = sim.run();
  eval::write_run(run, sim, dir);
  std::vector<std::string> names{"run.yaml", "odometry.csv", "imu.csv", "ground_truth.tum",
                                 "scans.csv"};
  for (const std::string sensor : {"laser", "lidar"}) {
    for (const eval::ScanRecord& r : run.scans) {
      if (run.sensors[r.sensor].name == sensor) {
        names.push_back(r.file);
        break;
      }
    }
  }
  RunFiles files;
  for (const std::string& n : names) {
    std::ifstream in(dir / n, std::ios::binary);
    files.emplace_back(n, std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in),
                                                    std::istreambuf_iterator<char>()));
  }
  return files;
}

/// The yard's map, as `incline map build` makes it, at 0.2 m.
inline mapping::Map base_run_map() {
  const Pose3 start = base_run_start();
  return mapping::build_map_from_mesh(testing::small_world(), 0.2, start.x(), start.y());
}

}  // namespace incline::fuzz
