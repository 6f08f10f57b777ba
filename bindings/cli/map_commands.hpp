#pragma once
// `incline map ...`.

#include <string>

#include <CLI/CLI.hpp>

namespace incline::cli {

/// Options of the map commands.
struct MapOptions {
  std::string map;
  std::string json_out;
};

/// Adds the `map` command group to `app`; the chosen command sets `exit_code`.
void add_map_commands(CLI::App& app, MapOptions& options, int& exit_code);

}  // namespace incline::cli
