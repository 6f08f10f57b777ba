#include "eval_commands.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include <unistd.h>

#include <octomap/OcTree.h>
#include <nlohmann/json.hpp>

#include "incline/eval/plots.hpp"
#include "incline/eval/replay.hpp"
#include "incline/eval/run.hpp"
#include "incline/eval/simulator.hpp"
#include "incline/mapping/localizer_config.hpp"
#include "incline/mapping/map.hpp"
#include "incline/mapping/world.hpp"
#include "incline/raycast/caster.hpp"
#include "json_report.hpp"

namespace incline::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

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

TriangleMesh load_world(const std::string& world) {
  return world == "builtin" ? mapping::make_builtin_world() : mapping::load_mesh(world);
}

struct Route {
  std::vector<Eigen::Vector2d> waypoints;
  Eigen::Vector3d start;
};

Route load_route(const std::string& route) {
  if (route == "builtin") return {mapping::builtin_route(), mapping::builtin_route_start()};
  Route r;
  r.waypoints = eval::read_route(route);
  if (r.waypoints.size() < 2) {
    throw std::invalid_argument(route + ": a route needs at least two waypoints");
  }
  const Eigen::Vector2d d = r.waypoints[1] - r.waypoints[0];
  r.start = {r.waypoints[0].x(), r.waypoints[0].y(), std::atan2(d.y(), d.x())};
  r.waypoints.erase(r.waypoints.begin());
  return r;
}

eval::SimulationParams sim_params(const EvalOptions& o) {
  eval::SimulationParams p;
  p.seed = o.seed;
  p.speed_mps = o.speed_mps;
  if (!(o.speed_mps > 0.0) || o.speed_mps > 5.0) {
    throw std::invalid_argument("--speed must be in (0, 5] m/s");
  }
  p.laser = p.lidar = false;
  std::string rest = o.sensors;
  while (!rest.empty()) {
    const std::string s = rest.substr(0, rest.find(','));
    rest = rest.find(',') == std::string::npos ? "" : rest.substr(rest.find(',') + 1);
    if (s == "2d") {
      p.laser = true;
    } else if (s == "3d") {
      p.lidar = true;
    } else {
      throw std::invalid_argument("--sensors: unknown sensor '" + s + "' (2d, 3d)");
    }
  }
  if (!p.laser && !p.lidar) throw std::invalid_argument("--sensors: name 2d, 3d or both");
  return p;
}

/// The localizer's configuration: the file, or the defaults with a source
/// per sensor of the run and init errors that cover the evaluation's offset.
LocalizerParams localizer_params(const EvalOptions& o, const eval::Run& run) {
  LocalizerParams p;
  if (!o.config.empty()) {
    p = mapping::load_localizer_params(o.config);
  } else {
    p.init_error_x = p.init_error_y = 0.3;
    p.init_error_yaw = 0.1;
    for (const eval::SensorSpec& s : run.sensors) {
      SourceParams src;
      src.name = s.name;
      src.type = s.type;
      p.sources.push_back(src);
    }
  }
  p.seed = o.seed;
  return p;
}

void write_steps_csv(const eval::Replay& r, const fs::path& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path.string() + ": cannot open for writing");
  out << "t,x,y,z,roll,pitch,yaw,quality,covariance_trace,particles,rays,correct_ms,sensor\n";
  out.precision(6);
  out << std::fixed;
  for (const eval::Step& s : r.steps) {
    const Rpy a = s.pose.rpy();
    out << s.stamp_s << ',' << s.pose.x() << ',' << s.pose.y() << ',' << s.pose.z() << ','
        << a.roll_rad << ',' << a.pitch_rad << ',' << a.yaw_rad << ',' << s.quality << ','
        << s.covariance_trace << ',' << s.particles << ',' << s.rays << ',' << s.correct_ms << ','
        << s.sensor << '\n';
  }
}

void write_errors_csv(const eval::Metrics& m, const fs::path& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path.string() + ": cannot open for writing");
  out << "t,translation_2d_m,translation_3d_m,yaw_rad,roll_rad,pitch_rad\n";
  out.precision(6);
  out << std::fixed;
  for (const eval::StepError& e : m.errors) {
    out << e.stamp_s << ',' << e.translation_2d_m << ',' << e.translation_3d_m << ',' << e.yaw_rad
        << ',' << e.roll_rad << ',' << e.pitch_rad << '\n';
  }
}

std::vector<eval::StampedPose> trajectory(const eval::Replay& r) {
  std::vector<eval::StampedPose> out;
  for (const eval::Step& s : r.steps) out.push_back({s.stamp_s, s.pose});
  return out;
}

json stats_json(const eval::ErrorStats& s) {
  return {{"mean", s.mean}, {"rmse", s.rmse}, {"p95", s.p95}, {"max", s.max}};
}

json replay_json(const eval::Replay& r) {
  return {{"corrections", r.steps.size()},
          {"duration_s", r.duration_s},
          {"wall_s", r.wall_s},
          {"realtime_factor", r.wall_s > 0 ? r.duration_s / r.wall_s : 0.0},
          {"correct_ms_mean", r.timings.correct.mean_ms()},
          {"predict_ms_mean", r.timings.predict.mean_ms()},
          {"reseed_ms_mean", r.timings.reseed.mean_ms()},
          {"rejected_inputs", r.rejected},
          {"rejections", r.rejections},
          {"ignored_sensors", r.ignored_sensors}};
}

json metrics_json(const eval::Metrics& m) {
  return {{"samples", m.samples},
          {"translation_mean_m", m.translation_3d.mean},
          {"translation_max_m", m.translation_3d.max},
          {"translation_rmse_m", m.translation_3d.rmse},
          {"translation_p95_m", m.translation_3d.p95},
          {"translation_2d", stats_json(m.translation_2d)},
          {"translation_3d", stats_json(m.translation_3d)},
          {"yaw_mean_rad", m.yaw.mean},
          {"yaw_max_rad", m.yaw.max},
          {"yaw", stats_json(m.yaw)},
          {"roll", stats_json(m.roll)},
          {"pitch", stats_json(m.pitch)},
          {"quality_mean", m.quality_mean},
          {"covariance_trace_mean", m.covariance_trace_mean},
          {"correct_ms_mean", m.correct_ms.mean},
          {"correct_ms_p95", m.correct_ms.p95},
          {"predict_ms_mean", m.predict_ms.mean},
          {"predict_ms_p95", m.predict_ms.p95},
          {"reseed_ms_mean", m.reseed_ms.mean},
          {"reseed_ms_p95", m.reseed_ms.p95},
          {"realtime_factor", m.realtime_factor}};
}

int run_simulate(const EvalOptions& o) {
  if (o.out.empty()) throw std::invalid_argument("--out: name the run folder to write");
  const TriangleMesh world = load_world(o.world);
  const Route route = load_route(o.route);
  std::cerr << "simulating " << o.sensors << " on " << o.world << " ...\n";
  eval::Simulation sim(world, route.waypoints, route.start, sim_params(o));
  sim.run().world = o.world;
  std::cerr << "writing " << sim.run().scans.size() << " scans to " << o.out << " ...\n";
  eval::write_run(sim.run(), sim, o.out);
  std::printf("wrote run %s: %.1f s, %zu odometry, %zu scans\n", o.out.c_str(),
              sim.run().duration_s(), sim.run().odometry.size(), sim.run().scans.size());
  return 0;
}

/// What `localize` and `evaluate` share: replay, score, write.
struct Outcome {
  eval::Replay replay;
  eval::Metrics metrics;
  bool scored{false};
};

Outcome localize_and_score(const EvalOptions& o, const eval::Run& run,
                           const eval::ScanSource& scans, const mapping::Map& map,
                           LocalizerParams params) {
  if (!map.octree) throw std::invalid_argument(o.map + ": the map has no octomap_file");
  raycast::CasterParams cp;
  cp.threads = params.threads;
  const std::string backend = o.backend.empty() ? params.backend : o.backend;
  const auto caster = raycast::make_caster(backend, *map.octree, cp);
  Progress bar("localizing (" + backend + ")", o.quiet);
  Outcome out;
  out.replay = eval::replay(run, scans, *caster, map.grid, params, std::ref(bar));
  if (!run.ground_truth.empty()) {
    out.metrics = eval::score(out.replay, run.ground_truth, o.settle_s);
    out.scored = true;
  }
  return out;
}

void write_outputs(const Outcome& r, const eval::Run& run, const mapping::Map& map,
                   const fs::path& dir, bool plots) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir.string() + ": cannot create: " + ec.message());
  eval::write_tum(trajectory(r.replay), dir / "trajectory.tum");
  write_steps_csv(r.replay, dir / "steps.csv");
  if (r.scored) {
    write_errors_csv(r.metrics, dir / "errors.csv");
    eval::write_tum(run.ground_truth, dir / "ground_truth.tum");
  }
  if (plots) {
    eval::plot_trajectories(map.grid, run.ground_truth, r.replay, dir / "trajectory.png");
    if (r.scored) eval::plot_errors(r.metrics, r.replay, dir / "errors.png");
  }
}

int run_localize(EvalOptions o) {
  if (o.run.empty()) throw std::invalid_argument("--run: name the run folder");
  if (o.map.empty() || o.map == "auto") throw std::invalid_argument("--map: name a map YAML");
  const eval::Run run = eval::read_run(o.run);
  const eval::DiskScans scans(run, o.run);
  std::cerr << "loading map " << o.map << " ...\n";
  const mapping::Map map = mapping::load_map(o.map);
  LocalizerParams params = localizer_params(o, run);
  if (o.config.empty() && !run.ground_truth.empty()) {
    params.init_pose = run.ground_truth.front().pose;  // no config: start at the truth
  }
  o.backend = o.backend.empty() ? params.backend : o.backend;
  const Outcome r = localize_and_score(o, run, scans, map, params);
  json j{{"run", o.run}, {"map", o.map}, {"backend", o.backend}, {"replay", replay_json(r.replay)}};
  if (r.scored) j["metrics"] = metrics_json(r.metrics);
  if (!o.out.empty()) {
    write_outputs(r, run, map, o.out, true);
    write_json((fs::path(o.out) / "summary.json").string(), j);
  }
  write_json(o.json_out, j);
  std::printf(
      "%zu corrections over %.1f s of data in %.1f s (real-time factor %.1f), %.2f ms per "
      "correction\n",
      r.replay.steps.size(), r.replay.duration_s, r.replay.wall_s,
      r.replay.wall_s > 0 ? r.replay.duration_s / r.replay.wall_s : 0.0,
      r.replay.timings.correct.mean_ms());
  if (r.scored) {
    std::printf("translation error mean %.3f m, max %.3f m; yaw mean %.4f rad, max %.4f rad\n",
                r.metrics.translation_3d.mean, r.metrics.translation_3d.max, r.metrics.yaw.mean,
                r.metrics.yaw.max);
  }
  return 0;
}

json run_evaluate_json(const EvalOptions& o, Outcome* kept = nullptr) {
  const auto t0 = Clock::now();
  const TriangleMesh world = load_world(o.world);
  const Route route = load_route(o.route);
  std::cerr << "simulating " << o.sensors << " on " << o.world << " ...\n";
  eval::Simulation sim(world, route.waypoints, route.start, sim_params(o));
  sim.run().world = o.world;
  mapping::Map map;
  if (o.map == "auto") {
    if (!(o.map_resolution_m >= 0.01 && o.map_resolution_m <= 1.0)) {
      throw std::invalid_argument("--map-resolution must be in [0.01, 1] m");
    }
    std::cerr << "building the map from the world (" << o.map_resolution_m << " m) ...\n";
    map = mapping::build_map_from_mesh(world, o.map_resolution_m, route.start.x(), route.start.y());
  } else {
    map = mapping::load_map(o.map);
  }
  LocalizerParams params = localizer_params(o, sim.run());
  if (o.init_offset.size() != 3) throw std::invalid_argument("--init-offset must be DX,DY,DYAW");
  const Pose3& start = sim.run().ground_truth.front().pose;
  const Rpy r0 = start.rpy();
  params.init_pose =
      Pose3::from_xyz_rpy(start.x() + o.init_offset[0], start.y() + o.init_offset[1], start.z(),
                          r0.roll_rad, r0.pitch_rad, r0.yaw_rad + o.init_offset[2]);
  Outcome r = localize_and_score(o, sim.run(), sim, map, params);
  json j{{"world", o.world},
         {"route", o.route},
         {"map", o.map},
         {"sensors", o.sensors},
         {"backend", o.backend},
         {"seed", o.seed},
         {"init_offset", o.init_offset},
         {"settle_s", o.settle_s},
         {"replay", replay_json(r.replay)},
         {"total_s", std::chrono::duration<double>(Clock::now() - t0).count()}};
  const json m = metrics_json(r.metrics);
  for (auto it = m.begin(); it != m.end(); ++it) j[it.key()] = it.value();
  if (!o.plots.empty()) {
    write_outputs(r, sim.run(), map, o.plots, true);
    write_json((fs::path(o.plots) / "summary.json").string(), j);
  }
  if (kept != nullptr) *kept = std::move(r);
  return j;
}

int run_evaluate(const EvalOptions& o) {
  const json j = run_evaluate_json(o);
  write_json(o.json_out, j);
  std::printf(
      "translation mean %.3f m, max %.3f m; yaw mean %.4f rad, max %.4f rad; %.1f ms per "
      "correction; real-time factor %.2f\n",
      j["translation_mean_m"].get<double>(), j["translation_max_m"].get<double>(),
      j["yaw_mean_rad"].get<double>(), j["yaw_max_rad"].get<double>(),
      j["correct_ms_mean"].get<double>(), j["realtime_factor"].get<double>());
  return 0;
}

int run_demo(EvalOptions o) {
  if (o.plots.empty()) o.plots = "out/demo";
  if (o.json_out.empty()) o.json_out = o.plots + "/demo.json";
  std::error_code ec;
  fs::create_directories(o.plots, ec);
  const json j = run_evaluate_json(o);
  write_json(o.json_out, j);
  std::printf("\nincline demo: built-in world, route %s, sensors %s, backend %s, seed %llu\n",
              o.route.c_str(), o.sensors.c_str(), o.backend.c_str(),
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
      "plots: %s/trajectory.png %s/errors.png; data: %s (trajectory.tum, steps.csv, errors.csv)\n",
      o.plots.c_str(), o.plots.c_str(), o.json_out.c_str());
  return 0;
}

void add_world_options(CLI::App* cmd, EvalOptions& o) {
  cmd->add_option("--world", o.world, "builtin, or a mesh (.dae .obj .stl .ply)")
      ->capture_default_str();
  cmd->add_option("--route", o.route, "builtin, or a CSV of x,y waypoints (the first is the start)")
      ->capture_default_str();
  cmd->add_option("--sensors", o.sensors, "2d, 3d or 2d,3d")->capture_default_str();
  cmd->add_option("--seed", o.seed, "seed of every noise")->capture_default_str();
  cmd->add_option("--speed", o.speed_mps, "robot speed, m/s")->capture_default_str();
}

void add_eval_options(CLI::App* cmd, EvalOptions& o) {
  add_world_options(cmd, o);
  cmd->add_option("--map", o.map, "auto (built from the world) or a map YAML")
      ->capture_default_str();
  cmd->add_option("--map-resolution", o.map_resolution_m, "voxel size of the auto map, m")
      ->capture_default_str();
  cmd->add_option("--backend", o.backend, "embree or octomap")
      ->check(CLI::IsMember(raycast::caster_backends()))
      ->capture_default_str();
  cmd->add_option("--init-offset", o.init_offset, "DX,DY,DYAW of the initial estimate")
      ->delimiter(',')
      ->expected(3)
      ->capture_default_str();
  cmd->add_option("--config", o.config, "localizer YAML (default: the built-in defaults)");
  cmd->add_option("--settle", o.settle_s, "seconds of convergence left out of the error statistics")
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
  loc->add_option("--run", o.run, "run folder")->required();
  loc->add_option("--config", o.config, "localizer YAML (default: built-in defaults)");
  loc->add_option("--backend", o.backend, "embree or octomap (default: the config's)")
      ->check(CLI::IsMember(raycast::caster_backends()));
  loc->add_option("--out", o.out, "folder for trajectory.tum, steps.csv, summary.json");
  loc->add_option("--json", o.json_out, "write the summary as JSON to this file");
  loc->add_flag("--quiet", o.quiet, "no progress bar");
  loc->callback([&] {
    o.backend.clear();
    exit_code = run_localize(o);
  });

  CLI::App* ev = app.add_subcommand("evaluate", "simulate, localize and score");
  add_eval_options(ev, o);
  ev->add_option("--plots", o.plots, "folder for the PNG plots, CSV and TUM files");
  ev->callback([&] { exit_code = run_evaluate(o); });

  CLI::App* demo = app.add_subcommand(
      "demo", "evaluate on the built-in world with 2D + 3D lidar and Embree, with plots");
  add_eval_options(demo, o);
  demo->add_option("--plots", o.plots, "output folder (default out/demo)");
  demo->callback([&] { exit_code = run_demo(o); });
}

}  // namespace incline::cli
