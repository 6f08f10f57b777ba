// The incline command-line tool.

#include <exception>
#include <iostream>
#include <memory>

#include <tbb/global_control.h>
#include <CLI/CLI.hpp>

#include "bag_commands.hpp"
#include "bench_commands.hpp"
#include "checks.hpp"
#include "eval_commands.hpp"
#include "map_commands.hpp"
#include "raycast_commands.hpp"
#include "world_commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"incline: 6-DoF localization on non-planar terrain, with Embree ray casting"};
  app.set_version_flag("--version", std::string("incline ") + INCLINE_VERSION);
  app.require_subcommand(1);
  // Before the subcommand runs (its callback): a cap on every TBB thread of
  // the process (the simulator, the map build, the ray casters), for runs
  // that share a machine, such as the workers of a sweep.
  std::unique_ptr<tbb::global_control> thread_cap;
  app.add_option_function<int>(
         "--threads",
         [&thread_cap](int n) {
           if (n > 0) {
             thread_cap = std::make_unique<tbb::global_control>(
                 tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(n));
           }
         },
         "use at most N threads for everything the command does (before the command: "
         "incline --threads 1 evaluate ...); 0 = all cores")
      ->check(incline::cli::integer_in(0, 4096))
      ->trigger_on_parse();
  int exit_code = 0;
  incline::cli::RaycastOptions raycast;
  incline::cli::add_raycast_commands(app, raycast, exit_code);
  incline::cli::MapOptions map;
  incline::cli::add_map_commands(app, map, exit_code);
  incline::cli::BenchCorrectionOptions bench;
  incline::cli::add_bench_commands(app, bench, exit_code);
  incline::cli::EvalOptions eval;
  incline::cli::add_eval_commands(app, eval, exit_code);
  incline::cli::BagOptions bag;
  incline::cli::add_bag_commands(app, bag, exit_code);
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
