// The incline command-line tool.

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <iostream>
#include <memory>
#include <new>
#include <sstream>
#include <string>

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
  // The address space the process may take (setrlimit RLIMIT_AS): an
  // input that asks for more fails with "out of memory" rather than
  // swapping the machine to a halt. Default: three quarters of the RAM.
  const double ram_gb = static_cast<double>(sysconf(_SC_PHYS_PAGES)) *
                        static_cast<double>(sysconf(_SC_PAGE_SIZE)) / 1e9;
  double max_memory_gb = std::max(2.0, std::floor(0.75 * ram_gb));
  app.add_option("--max-memory", max_memory_gb,
                 "GB of memory the command may take at most (before the command); 0 = no "
                 "limit; default three quarters of this machine's RAM (not applied in a sanitizer "
                 "build)")
      ->check(incline::cli::finite_in(0.0, 1e6))
      ->capture_default_str();
  app.parse_complete_callback([&max_memory_gb] {
  // AddressSanitizer and ThreadSanitizer reserve terabytes of address
  // space for their shadow memory: under them the limit is not set (they
  // could not start their threads and allocators under it).
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
    constexpr bool kLimitAddressSpace = false;
#else
    constexpr bool kLimitAddressSpace = true;
#endif
    if (!kLimitAddressSpace || max_memory_gb <= 0.0) return;
    rlimit limit{};
    limit.rlim_cur = limit.rlim_max = static_cast<rlim_t>(max_memory_gb * 1e9);
    rlimit now{};
    if (getrlimit(RLIMIT_AS, &now) == 0 && now.rlim_max != RLIM_INFINITY) {
      limit.rlim_cur = limit.rlim_max = std::min(limit.rlim_max, now.rlim_max);
    }
    if (setrlimit(RLIMIT_AS, &limit) != 0) {
      std::cerr << "incline: warning: could not limit memory to " << max_memory_gb << " GB\n";
    }
  });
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
  } catch (const std::bad_alloc&) {
    // Where it happened is gone; what it worked on is in the arguments.
    std::ostringstream args;
    for (int i = 1; i < argc; ++i) args << (i > 1 ? " " : "") << argv[i];
    std::cerr << "incline: error: out of memory (the limit: " << max_memory_gb
              << " GB, --max-memory) running: incline " << args.str() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "incline: error: " << e.what() << "\n";
    return 1;
  }
  return exit_code;
}
