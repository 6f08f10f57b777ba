#pragma once
// `incline bench correction`: one correction step of the localizer, timed
// with each ray-casting backend on the same particles and readings.

#include <cstdint>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace incline::cli {

struct BenchCorrectionOptions {
  std::string map;  ///< map YAML, .ot/.bt, or "builtin"
  std::size_t particles{200};
  std::string sensor{"vlp16"};
  float max_range_m{10.0F};  ///< the paper's configs
  int point_step{1};
  std::vector<std::string> backends{"embree", "octomap"};
  int threads{0};
  std::uint64_t seed{1};
  int repeats{5};
  std::string json_out;
};

/// Adds the `bench` command group (`bench correction`) to `app`.
void add_bench_commands(CLI::App& app, BenchCorrectionOptions& options, int& exit_code);

}  // namespace incline::cli
