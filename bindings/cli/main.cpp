// The incline command-line tool.

#include <exception>
#include <iostream>

#include <CLI/CLI.hpp>

#include "bench_commands.hpp"
#include "eval_commands.hpp"
#include "map_commands.hpp"
#include "raycast_commands.hpp"
#include "world_commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"incline: 6-DoF localization on non-planar terrain, with Embree ray casting"};
  app.set_version_flag("--version", std::string("incline ") + INCLINE_VERSION);
  app.require_subcommand(1);
  int exit_code = 0;
  incline::cli::RaycastOptions raycast;
  incline::cli::add_raycast_commands(app, raycast, exit_code);
  incline::cli::MapOptions map;
  incline::cli::add_map_commands(app, map, exit_code);
  incline::cli::BenchCorrectionOptions bench;
  incline::cli::add_bench_commands(app, bench, exit_code);
  incline::cli::EvalOptions eval;
  incline::cli::add_eval_commands(app, eval, exit_code);
  incline::cli::WorldOptions world;
  incline::cli::add_world_commands(app, world, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::cerr << "incline: error: " << e.what() << "\n";
    return 1;
  }
  return exit_code;
}
