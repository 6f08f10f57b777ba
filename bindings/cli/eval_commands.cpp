#include "eval_commands.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include <unistd.h>

#include <tbb/global_control.h>
#include <nlohmann/json.hpp>

#include "bag_commands.hpp"
#include "checks.hpp"
#include "incline/core/presets.hpp"
#include "incline/eval/evaluate.hpp"
#include "incline/mapping/map_casters.hpp"
#include "incline/raycast/octree_ray_caster.hpp"
#include "json_report.hpp"

namespace incline::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

/// A progress bar on stderr, redrawn when the percentage changes.
class Progress {
 public:
  Progress(std::string label, bool quiet) : label_(std::move(label)), quiet_(quiet) {}
  void operator()(double fraction) {
    if (quiet_) return;
    const int pct = static_cast<int>(std::lround(100.0 * std::clamp(fraction, 0.0, 1.0)));
    // Redrawn in place on a terminal; in a log, a line every 10 %.
    if (pct == last_ || (!tty_ && pct / 10 == last_ / 10)) return;
    last_ = pct;
    const int filled = pct * 30 / 100;
    std::cerr << (tty_ ? "\r" : "") << label_ << " ["
              << std::string(static_cast<std::size_t>(filled), '#')
              << std::string(static_cast<std::size_t>(30 - filled), ' ') << "] " << pct << "%"
              << (pct == 100 || !tty_ ? "\n" : "") << std::flush;
  }

 private:
  std::string label_;
  bool quiet_;
  bool tty_{isatty(2) != 0};
  int last_{-1};
};

eval::EvaluateOptions evaluate_options(const EvalOptions& o) {
  if (o.init_offset.size() != 3) throw std::invalid_argument("--init-offset must be DX,DY,DYAW");
  eval::EvaluateOptions e;
  e.world = o.world;
  e.route = o.route;
  e.map = o.map;
  e.map_resolution_m = o.map_resolution_m;
  e.sensors = o.sensors;
  e.backend = o.backend;
  e.init_offset = {o.init_offset[0], o.init_offset[1], o.init_offset[2]};
  e.config = o.config;
  e.preset = o.preset;
  e.overrides = o.overrides;
  e.seed = o.seed;
  e.speed_mps = o.speed_mps;
  e.imu_noise_rad = o.imu_noise_rad;
  e.odometry_error = o.odometry_error;
  e.settle_s = o.settle_s;
  for (const std::string& k : o.kidnaps) e.kidnaps.push_back(eval::parse_kidnap(k));
  e.start = o.start;
  e.global = o.global;
  e.plots = o.plots;
  e.report = o.report;
  return e;
}

/// Runs an evaluation with stage messages and a progress bar on stderr.
json evaluate_with_progress(const EvalOptions& o) {
  Progress bar(o.backend.empty() ? "localizing" : "localizing (" + o.backend + ")", o.quiet);
  eval::EvaluateCallbacks callbacks;
  callbacks.stage = [](std::string_view stage) { std::cerr << stage << "\n"; };
  callbacks.progress = std::ref(bar);
  json j = eval::evaluate(evaluate_options(o), callbacks);
  // The most threads the run could use (incline --threads, else the cores).
  j["threads"] = tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism);
  if (!o.plots.empty()) std::cerr << "wrote " << o.plots << "/summary.json\n";
  return j;
}

int run_simulate(const EvalOptions& o) {
  if (o.out.empty()) throw std::invalid_argument("--out: name the run folder to write");
  const TriangleMesh world = eval::load_world(o.world);
  const eval::Route route = eval::route_for(o.route, world, o.world, o.seed);
  std::cerr << "simulating " << o.sensors << " on " << o.world << " (route " << route.length_m
            << " m) ...\n";
  eval::SimulationParams sp =
      eval::simulation_params(o.sensors, o.speed_mps, o.seed, o.imu_noise_rad, o.odometry_error);
  eval::allow_time_for(route, sp);
  eval::Simulation sim(world, route.waypoints, route.start, sp);
  sim.run().world = o.world;
  std::cerr << "writing " << sim.run().scans.size() << " scans to " << o.out << " ...\n";
  eval::write_run(sim.run(), sim, o.out);
  std::printf("wrote run %s: %.1f s, %zu odometry, %zu scans\n", o.out.c_str(),
              sim.run().duration_s(), sim.run().odometry.size(), sim.run().scans.size());
  return 0;
}

int run_localize(const EvalOptions& o) {
  eval::LocalizeOptions l;
  l.map = o.map;
  l.run = o.run;
  l.bag = o.bag;
  l.bag_options.base_frame = o.base_frame;
  l.bag_options.odom_frame = o.odom_frame;
  l.bag_options.odom_topic = o.odom_topic;
  l.bag_options.imu_topic = o.imu_topic;
  l.config = o.config;
  l.preset = o.preset;
  l.overrides = o.overrides;
  l.backend = o.run_backend;
  l.out = o.out;
  l.report = o.report;
  l.settle_s = o.settle_s;
  l.global = o.global;
  std::cerr << "loading the " << (o.bag.empty() ? "run" : "bag") << " and the map " << o.map
            << " ...\n";
  Progress bar("localizing", o.quiet);
  const json j = eval::localize(l, std::ref(bar));
  write_json(o.json_out, j);
  if (j.contains("bag")) print_bag_conversion(j["bag"]);
  const json& r = j["replay"];
  std::printf(
      "%zu corrections over %.1f s of data in %.1f s (real-time factor %.1f), %.2f ms per "
      "correction\n",
      r["corrections"].get<std::size_t>(), r["duration_s"].get<double>(), r["wall_s"].get<double>(),
      r["realtime_factor"].get<double>(), r["correct_ms_mean"].get<double>());
  if (j.contains("metrics")) {
    const json& m = j["metrics"];
    std::printf("translation error mean %.3f m, max %.3f m; yaw mean %.4f rad, max %.4f rad\n",
                m["translation_mean_m"].get<double>(), m["translation_max_m"].get<double>(),
                m["yaw_mean_rad"].get<double>(), m["yaw_max_rad"].get<double>());
  }
  return 0;
}

int run_evaluate(const EvalOptions& o) {
  const json j = evaluate_with_progress(o);
  write_json(o.json_out, j);
  std::printf(
      "translation mean %.3f m, max %.3f m; yaw mean %.4f rad, max %.4f rad; %.1f ms per "
      "correction; real-time factor %.2f\n",
      j["translation_mean_m"].get<double>(), j["translation_max_m"].get<double>(),
      j["yaw_mean_rad"].get<double>(), j["yaw_max_rad"].get<double>(),
      j["correct_ms_mean"].get<double>(), j["realtime_factor"].get<double>());
  const auto seconds = [](const json& v) {
    return v.is_null() ? std::string("never") : std::to_string(v.get<double>()) + " s";
  };
  if (j.contains("global_converged_s")) {
    std::printf("global localization: converged (under 0.3 m and 0.1 rad for good) after %s\n",
                j["global_converged_s"].is_null()
                    ? "never"
                    : (std::to_string(j["global_converged_s"].get<double>()) + " s").c_str());
  }
  for (const json& k : j.value("kidnaps", json::array())) {
    std::printf(
        "kidnap at %.2f s: quality noticed after %s, covariance trace after %s; recovered "
        "after %s\n",
        k["t"].get<double>(), seconds(k["detect_quality_s"]).c_str(),
        seconds(k["detect_trace_s"]).c_str(), seconds(k["recovery_s"]).c_str());
  }
  return 0;
}

int run_demo(EvalOptions o) {
  if (o.plots.empty()) o.plots = "out/demo";
  if (o.json_out.empty()) o.json_out = o.plots + "/demo.json";
  if (o.report.empty()) o.report = o.plots;
  std::error_code ec;
  fs::create_directories(o.plots, ec);
  const json j = evaluate_with_progress(o);
  write_json(o.json_out, j);
  std::printf("\nincline demo: built-in world, route %s, sensors %s, backend %s, seed %llu\n",
              o.route.c_str(), o.sensors.c_str(), j["backend"].get<std::string>().c_str(),
              static_cast<unsigned long long>(o.seed));
  std::printf("  start offset          %.2f m, %.2f rad\n",
              std::hypot(o.init_offset[0], o.init_offset[1]), o.init_offset[2]);
  std::printf("  translation error     mean %.3f m   max %.3f m   (3D; 2D mean %.3f m)\n",
              j["translation_mean_m"].get<double>(), j["translation_max_m"].get<double>(),
              j["translation_2d"]["mean"].get<double>());
  std::printf("  yaw error             mean %.4f rad max %.4f rad\n",
              j["yaw_mean_rad"].get<double>(), j["yaw_max_rad"].get<double>());
  std::printf("  roll / pitch error    mean %.4f / %.4f rad\n", j["roll"]["mean"].get<double>(),
              j["pitch"]["mean"].get<double>());
  std::printf("  correction            %.1f ms mean, %.1f ms p95 (%zu corrections)\n",
              j["correct_ms_mean"].get<double>(), j["correct_ms_p95"].get<double>(),
              j["replay"]["corrections"].get<std::size_t>());
  std::printf("  real-time factor      %.2f (%.0f s of data in %.0f s)\n",
              j["realtime_factor"].get<double>(), j["replay"]["duration_s"].get<double>(),
              j["replay"]["wall_s"].get<double>());
  std::printf("  paper (sim, 2D + 3D)  mean 0.106 m, max 0.314 m, yaw mean 0.006 rad\n");
  std::printf(
      "plots: %s/trajectory.png %s/errors.png; page: %s/report.html; data: %s (trajectory.tum, "
      "steps.csv, errors.csv)\n",
      o.plots.c_str(), o.plots.c_str(), o.report.c_str(), o.json_out.c_str());
  return 0;
}

void add_world_options(CLI::App* cmd, EvalOptions& o) {
  cmd->add_option("--world", o.world,
                  "builtin, outdoor:SIZE:SEED (a generated outdoor world), or a mesh (.dae .obj "
                  ".stl .ply)")
      ->capture_default_str();
  cmd->add_option("--route", o.route,
                  "builtin, auto:LENGTH_M (made for the world and --seed), or a CSV of x,y "
                  "waypoints (the first is the start)")
      ->capture_default_str();
  cmd->add_option("--sensors", o.sensors,
                  "comma-separated: 2d (or hokuyo-ut), and 3d (a VLP-16) or another 3D lidar: "
                  "os1-64, os1-128, helios-32")
      ->capture_default_str();
  cmd->add_option("--seed", o.seed, "seed of every noise")
      ->check(seed_check())
      ->capture_default_str();
  cmd->add_option("--speed", o.speed_mps, "robot speed, m/s")->capture_default_str();
  cmd->add_option("--imu-noise", o.imu_noise_rad, "std of the simulated IMU's roll and pitch, rad")
      ->capture_default_str();
  cmd->add_option("--odometry-error", o.odometry_error,
                  "std of the simulated odometry's distance and turn scale errors (heading drift "
                  "scales with it: 0.5 deg/m at 0.05)")
      ->capture_default_str();
}

void add_preset_option(CLI::App* cmd, EvalOptions& o) {
  std::vector<std::string> names;
  for (const Preset& p : presets()) names.push_back(p.name);
  cmd->add_option(
         "--preset", o.preset,
         "without --config: start from this preset (paper: the paper's settings; outdoor: "
         "the cloud cast to 100 m, 600 effective readings, one per 2 m cube, for large open "
         "worlds)")
      ->check(CLI::IsMember(names))
      ->capture_default_str();
  cmd->add_option("--set", o.overrides,
                  "KEY=VALUE: set a localizer key over the config or preset (repeatable; "
                  "correction_sources.NAME.KEY for a source's key, VALUE is YAML)");
}

void add_eval_options(CLI::App* cmd, EvalOptions& o) {
  add_world_options(cmd, o);
  cmd->add_option("--map", o.map, "auto (built from the world) or a map YAML")
      ->capture_default_str();
  cmd->add_option("--map-resolution", o.map_resolution_m, "voxel size of the auto map, m")
      ->capture_default_str();
  cmd->add_option("--backend", o.backend,
                  "embree or octomap (the map's voxels), terrain (Embree, ground from the "
                  "elevation grid), or mesh (the world itself: the oracle); default: the "
                  "config's")
      ->check(CLI::IsMember(eval::evaluate_backends()));
  cmd->add_option("--init-offset", o.init_offset, "DX,DY,DYAW of the initial estimate")
      ->delimiter(',')
      ->expected(3)
      ->capture_default_str();
  cmd->add_option("--config", o.config, "localizer YAML (default: the built-in defaults)");
  add_preset_option(cmd, o);
  cmd->add_option("--settle", o.settle_s, "seconds of convergence left out of the error statistics")
      ->check(finite_in(0.0, 1e6))
      ->capture_default_str();
  cmd->add_option("--json", o.json_out, "write the metrics as JSON to this file");
  cmd->add_flag("--quiet", o.quiet, "no progress bar");
}

}  // namespace

void add_eval_commands(CLI::App& app, EvalOptions& o, int& exit_code) {
  CLI::App* sim = app.add_subcommand("simulate", "simulate a run on a world and write it");
  add_world_options(sim, o);
  sim->add_option("--out", o.out, "run folder to write")->required();
  sim->callback([&] { exit_code = run_simulate(o); });

  CLI::App* loc = app.add_subcommand("localize", "replay a run through the localizer");
  loc->add_option("--map", o.map, "map YAML")->required();
  CLI::Option* run_opt = loc->add_option("--run", o.run, "run folder");
  CLI::Option* bag_opt =
      loc->add_option("--bag", o.bag,
                      "a ROS 2 bag (its folder, or a .db3 / .mcap file) instead of --run: "
                      "LaserScan and PointCloud2 topics on the robot, odometry from "
                      "nav_msgs/Odometry or TF, roll and pitch from an Imu; the config's "
                      "correction_sources.NAME.topic picks topics");
  run_opt->excludes(bag_opt);
  loc->add_option("--base-frame", o.base_frame,
                  "--bag: the robot's base frame (default: the config's base_frame, else the "
                  "odometry's child frame)")
      ->needs(bag_opt);
  loc->add_option("--odom-frame", o.odom_frame,
                  "--bag: the odometry frame (default: the config's odom_frame, else the "
                  "odometry's frame_id)")
      ->needs(bag_opt);
  loc->add_option("--odom-topic", o.odom_topic,
                  "--bag: a nav_msgs/Odometry topic, or tf (default: the bag's one Odometry "
                  "topic, else TF)")
      ->needs(bag_opt);
  loc->add_option("--imu-topic", o.imu_topic,
                  "--bag: a sensor_msgs/Imu topic, or none (default: the bag's one Imu topic)")
      ->needs(bag_opt);
  loc->add_option("--config", o.config, "localizer YAML (default: built-in defaults)");
  add_preset_option(loc, o);
  loc->add_option("--backend", o.run_backend, "embree, octomap or terrain (default: the config's)")
      ->check(CLI::IsMember(mapping::map_backends()));
  loc->add_option("--out", o.out, "folder for trajectory.tum, steps.csv, summary.json");
  loc->add_option("--json", o.json_out, "write the summary as JSON to this file");
  loc->add_option("--report", o.report,
                  "folder for report.html: one page (offline) with the trajectory over the map, "
                  "the timelines, the phase timings and the config");
  loc->add_flag("--quiet", o.quiet, "no progress bar");
  loc->add_flag("--global", o.global,
                "global localization: ignore the config's init_pose and search the map for "
                "the first scans (init: global)");
  loc->callback([&, run_opt, bag_opt] {
    if (run_opt->count() + bag_opt->count() == 0) {
      throw CLI::RequiredError("--run or --bag");
    }
    exit_code = run_localize(o);
  });

  CLI::App* ev = app.add_subcommand("evaluate", "simulate, localize and score");
  add_eval_options(ev, o);
  ev->add_option("--plots", o.plots, "folder for the PNG plots, CSV and TUM files");
  ev->add_option("--report", o.report,
                 "folder for report.html: one page (offline) with the trajectory over the map, "
                 "the timelines, the phase timings and the config");
  ev->add_option("--kidnap", o.kidnaps,
                 "T:DX,DY,DYAW: at data time T (s) carry the simulated robot by DX, DY (m, world "
                 "frame) and turn it by DYAW (rad) while the odometry sees nothing; repeatable. "
                 "The JSON's kidnaps say when quality and covariance noticed and when it recovered")
      ->allow_extra_args(false);
  ev->add_option("--start", o.start,
                 "route: the route's start; random: a seeded random pose on ground with room for "
                 "the robot (needs --route auto:LENGTH_M, planned from there)")
      ->check(CLI::IsMember({"route", "random"}))
      ->capture_default_str();
  ev->add_flag("--global", o.global,
               "global localization: the filter is not told where the robot starts (init: "
               "global); the JSON's global_converged_s says when it found it");
  ev->callback([&] { exit_code = run_evaluate(o); });

  CLI::App* demo = app.add_subcommand(
      "demo",
      "evaluate on the built-in world with 2D + 3D lidar and the default configuration (the "
      "terrain caster unless --backend names another), with plots");
  add_eval_options(demo, o);
  demo->add_option("--plots", o.plots, "output folder (default out/demo)");
  demo->callback([&o, &exit_code] { exit_code = run_demo(o); });
}

}  // namespace incline::cli
