#pragma once
// `incline world generate`: a procedural outdoor world written as a mesh.

#include <cstdint>
#include <string>

#include <CLI/CLI.hpp>

namespace incline::cli {

struct WorldOptions {
  double size_m{250.0};
  std::uint64_t seed{1};
  double ground_step_m{1.0};
  std::string out;
  std::string json_out;
};

/// Adds the `world` command group to `app`; the chosen command sets `exit_code`.
void add_world_commands(CLI::App& app, WorldOptions& options, int& exit_code);

}  // namespace incline::cli
