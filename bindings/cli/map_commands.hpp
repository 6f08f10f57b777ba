#pragma once
// `incline map ...`.

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace incline::cli {

/// Options of the map commands.
struct MapOptions {
  std::string map;
  std::string json_out;
  // build
  std::string input;
  double resolution_m{0.1};
  std::vector<double> seed;  ///< x, y[, z]
  double step_m{0.15};
  double clearance_m{0.1};
  double robot_height_m{1.0};
  std::string out;
  // compare
  std::string reference;
  int ignore_border{0};
  std::string png;
  // render
  int pixels_per_cell{2};
};

/// Adds the `map` command group to `app`; the chosen command sets `exit_code`.
void add_map_commands(CLI::App& app, MapOptions& options, int& exit_code);

}  // namespace incline::cli
