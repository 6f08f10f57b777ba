#include "incline/eval/evaluate.hpp"

#include "incline/core/beam_pattern.hpp"
#include "incline/core/presets.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <octomap/OcTree.h>
#include <sys/resource.h>
#include <tbb/global_control.h>
#include <yaml-cpp/yaml.h>

#include "incline/eval/auto_route.hpp"
#include "incline/eval/plots.hpp"
#include "incline/eval/report.hpp"
#include "incline/mapping/elevation_builder.hpp"
#include "incline/mapping/localizer_config.hpp"
#include "incline/mapping/map_casters.hpp"
#ifdef INCLINE_HAVE_EMBREE
#include "incline/raycast/mesh_caster.hpp"
#endif

namespace incline::eval {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

void write_steps_csv(const Replay& r, const fs::path& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path.string() + ": cannot open for writing");
  out << "t,x,y,z,roll,pitch,yaw,quality,covariance_trace,particles,rays,correct_ms,sensor,"
         "modes,return_quality,confident,odometry_scale,scan_match,turn_scale,heading_drift\n";
  out.precision(6);
  out << std::fixed;
  for (const Step& s : r.steps) {
    const Rpy a = s.pose.rpy();
    out << s.stamp_s << ',' << s.pose.x() << ',' << s.pose.y() << ',' << s.pose.z() << ','
        << a.roll_rad << ',' << a.pitch_rad << ',' << a.yaw_rad << ',' << s.quality << ','
        << s.covariance_trace << ',' << s.particles << ',' << s.rays << ',' << s.correct_ms << ','
        << s.sensor << ',' << s.modes << ',' << s.return_quality << ',' << int{s.confident} << ','
        << s.odometry_scale << ',' << s.scan_match << ',' << s.turn_scale << ','
        << s.heading_drift_rad_per_m << '\n';
  }
}

void write_errors_csv(const Metrics& m, const fs::path& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path.string() + ": cannot open for writing");
  out << "t,translation_2d_m,translation_3d_m,yaw_rad,roll_rad,pitch_rad\n";
  out.precision(6);
  out << std::fixed;
  for (const StepError& e : m.errors) {
    out << e.stamp_s << ',' << e.translation_2d_m << ',' << e.translation_3d_m << ',' << e.yaw_rad
        << ',' << e.roll_rad << ',' << e.pitch_rad << '\n';
  }
}

json stats_json(const ErrorStats& s) {
  return {{"mean", s.mean}, {"rmse", s.rmse}, {"p95", s.p95}, {"max", s.max}};
}

void report(const EvaluateCallbacks& callbacks, std::string_view stage) {
  if (callbacks.stage) callbacks.stage(stage);
}

}  // namespace

Route load_route(const std::string& route) {
  if (route == "builtin") return {builtin_route(), builtin_route_start()};
  return route_from_points(read_route(route), route);
}

Route route_from_points(std::vector<Eigen::Vector2d> points, const std::string& name) {
  Route r;
  r.waypoints = std::move(points);
  if (r.waypoints.size() < 2) {
    throw std::invalid_argument(name + ": a route needs at least two waypoints");
  }
  for (const Eigen::Vector2d& p : r.waypoints) {
    if (!p.allFinite()) throw std::invalid_argument(name + ": a waypoint is not finite");
  }
  const Eigen::Vector2d d = r.waypoints[1] - r.waypoints[0];
  r.start = {r.waypoints[0].x(), r.waypoints[0].y(), std::atan2(d.y(), d.x())};
  for (std::size_t i = 1; i < r.waypoints.size(); ++i) {
    r.length_m += (r.waypoints[i] - r.waypoints[i - 1]).norm();
  }
  r.waypoints.erase(r.waypoints.begin());
  return r;
}

void allow_time_for(const Route& route, SimulationParams& params) {
  params.max_duration_s = std::max(params.max_duration_s, 3.0 * route.length_m / params.speed_mps);
}

Route route_for(const std::string& route, const TriangleMesh& world, const std::string& world_name,
                std::uint64_t seed, bool start_anywhere) {
  const std::optional<double> length = parse_auto_route(route);
  if (!length && start_anywhere) {
    throw std::invalid_argument(
        "start: a random start needs an auto route (--route auto:LENGTH_M)");
  }
  if (!length) return load_route(route);
  AutoRouteParams p;
  p.length_m = *length;
  p.seed = seed;
  p.start_anywhere = start_anywhere;
  std::optional<Eigen::Vector2d> hint;
  if (world_name == "builtin") hint = builtin_route_start().head<2>();
  try {
    const AutoRoute a = make_auto_route(world, p, hint);
    Route r = route_from_points(a.points, route);
    r.covered_m = a.covered_m;
    if (a.start_yaw_rad) r.start.z() = *a.start_yaw_rad;
    return r;
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("route " + route + " on " + world_name + ": " + e.what());
  }
}

namespace {

bool is_3d_pattern(const std::string& name) {
  for (const std::string& n : known_beam_patterns()) {
    if (n == name) return beam_pattern(n).rings > 1;
  }
  return false;
}

std::string lidar_names() {
  std::string out;
  for (const std::string& n : known_beam_patterns()) {
    if (is_3d_pattern(n)) out += (out.empty() ? "" : ", ") + n;
  }
  return out;
}

/// The route as a CSV `--route` reads back: the start, then the waypoints.
void write_route_csv(const Route& route, const fs::path& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path.string() + ": cannot open for writing");
  out.precision(10);
  out << "x,y\n" << route.start.x() << "," << route.start.y() << "\n";
  for (const Eigen::Vector2d& p : route.waypoints) out << p.x() << "," << p.y() << "\n";
  if (!out) throw std::runtime_error(path.string() + ": write failed");
}

/// The process's peak resident memory so far, MB (Linux reports kB).
double peak_rss_mb() {
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) != 0) return 0.0;
  return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

json caster_json(const Outcome& r) {
  return {{"setup_s", r.caster_setup_s},
          {"build_s", r.caster.build_s},
          {"memory_mb", static_cast<double>(r.caster.memory_bytes) / 1e6},
          {"primitives", r.caster.primitives},
          {"representation", r.caster.representation}};
}

}  // namespace

SimulationParams simulation_params(const std::string& sensors, double speed_mps, std::uint64_t seed,
                                   double imu_noise_rad, double odometry_error) {
  SimulationParams p;
  p.seed = seed;
  p.speed_mps = speed_mps;
  if (!(speed_mps > 0.0) || speed_mps > 5.0) {
    throw std::invalid_argument("speed must be in (0, 5] m/s");
  }
  if (!(imu_noise_rad >= 0.0 && imu_noise_rad <= 0.5)) {
    throw std::invalid_argument("imu noise must be in [0, 0.5] rad");
  }
  p.imu_noise_rad = imu_noise_rad;
  if (!(odometry_error >= 0.0 && odometry_error <= 0.5)) {
    throw std::invalid_argument("odometry error must be in [0, 0.5]");
  }
  const SimulationParams defaults;
  p.odometry_heading_drift_rad_per_m *= odometry_error / defaults.odometry_distance_error;
  p.odometry_distance_error = odometry_error;
  p.odometry_rotation_error = odometry_error;
  p.laser = p.lidar = false;
  std::string rest = sensors;
  while (!rest.empty()) {
    const std::size_t comma = rest.find(',');
    const std::string s = rest.substr(0, comma);
    rest = comma == std::string::npos ? "" : rest.substr(comma + 1);
    if (s == "2d" || s == "hokuyo-ut") {  // the simulator's one planar scanner
      p.laser = true;
    } else if (s == "3d") {
      p.lidar = true;
    } else if (is_3d_pattern(s)) {
      if (p.lidar) throw std::invalid_argument("sensors: name one 3D lidar");
      p.lidar = true;
      p.lidar_pattern = s;
    } else {
      throw std::invalid_argument("sensors: unknown sensor '" + s +
                                  "' (2d or hokuyo-ut, 3d, or a 3D lidar: " + lidar_names() + ")");
    }
  }
  if (!p.laser && !p.lidar) throw std::invalid_argument("sensors: name 2d, 3d or both");
  return p;
}

namespace {

/// The preset `name`, checked against `config` (a file names its own).
const Preset& checked_preset(const std::string& name, const std::string& config) {
  const Preset* base = nullptr;
  try {
    base = &preset(name);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("preset: ") + e.what());
  }
  if (!config.empty() && base->name != "default") {
    throw std::invalid_argument(
        "preset: give a preset or a config file (which may name one, "
        "'preset: " +
        base->name + "'), not both");
  }
  return *base;
}

}  // namespace

LocalizerParams localizer_params_for(const Run& run, const std::string& config,
                                     std::optional<std::uint64_t> seed,
                                     const std::string& preset_name,
                                     const std::vector<std::string>& overrides) {
  const Preset* base = &checked_preset(preset_name, config);
  LocalizerParams p;
  if (!config.empty()) {
    p = mapping::load_localizer_params(config);
  } else {
    p = base->params;
    if (base->name == "default") {  // cover the evaluation's start offset
      p.init_error_x = p.init_error_y = 0.3;
      p.init_error_yaw = 0.1;
    }
    for (const SensorSpec& s : run.sensors) p.sources.push_back(base->source(s.name, s.type));
  }
  if (seed) p.seed = *seed;
  if (!overrides.empty()) mapping::apply_localizer_overrides(p, overrides, "--set");
  return p;
}

Outcome localize_and_score(const Run& run, const ScanSource& scans, const mapping::Map& map,
                           const LocalizerParams& params, const std::string& backend,
                           double settle_s, const std::function<void(double)>& progress) {
  if (!map.octree) {
    throw std::invalid_argument(map.source.yaml.string() + ": the map has no octomap_file");
  }
  raycast::CasterParams cp;
  cp.threads = params.threads;
  Outcome out;
  const auto t0 = Clock::now();
  const auto caster = mapping::make_map_caster(backend.empty() ? params.backend : backend, map, cp);
  out.caster_setup_s = std::chrono::duration<double>(Clock::now() - t0).count();
  out.caster = caster->build_info();
  out.replay = replay(run, scans, *caster, map.grid, params, progress);
  if (!run.ground_truth.empty()) {
    out.metrics = score(out.replay, run.ground_truth, settle_s);
    out.scored = true;
  }
  return out;
}

std::vector<StampedPose> trajectory(const Replay& replay) {
  std::vector<StampedPose> out;
  out.reserve(replay.steps.size());
  for (const Step& s : replay.steps) out.push_back({s.stamp_s, s.pose});
  return out;
}

void write_outputs(const Outcome& outcome, const Run& run, const mapping::Map& map,
                   const fs::path& dir, bool plots) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir.string() + ": cannot create: " + ec.message());
  write_tum(trajectory(outcome.replay), dir / "trajectory.tum");
  write_steps_csv(outcome.replay, dir / "steps.csv");
  if (outcome.scored) {
    write_errors_csv(outcome.metrics, dir / "errors.csv");
    write_tum(run.ground_truth, dir / "ground_truth.tum");
  }
  if (plots) {
    plot_trajectories(map.grid, run.ground_truth, outcome.replay, dir / "trajectory.png");
    if (outcome.scored) plot_errors(outcome.metrics, outcome.replay, dir / "errors.png");
  }
}

/// Per sensor, the mean of rays cast per particle by its corrections: the
/// readings a scan kept after reduction (and the tilt search's extra casts).
json rays_per_particle_json(const Replay& r) {
  std::map<std::string, std::pair<double, std::size_t>> sums;
  for (const Step& s : r.steps) {
    if (s.particles == 0) continue;
    auto& [sum, n] = sums[s.sensor];
    sum += static_cast<double>(s.rays) / static_cast<double>(s.particles);
    ++n;
  }
  json j = json::object();
  for (const auto& [sensor, sum_n] : sums)
    j[sensor] = sum_n.first / static_cast<double>(sum_n.second);
  return j;
}

namespace {

/// The hypotheses as [{weight, pose [x, y, z, roll, pitch, yaw], quality,
/// particles}].
json modes_json(const std::vector<Mode>& modes) {
  json out = json::array();
  for (const Mode& m : modes) {
    const Pose3& p = m.estimate.pose;
    const Rpy a = p.rpy();
    out.push_back({{"weight", m.weight},
                   {"pose", {p.x(), p.y(), p.z(), a.roll_rad, a.pitch_rad, a.yaw_rad}},
                   {"quality", m.estimate.quality},
                   {"particles", m.particles}});
  }
  return out;
}

}  // namespace

json replay_json(const Replay& r) {
  return {{"corrections", r.steps.size()},
          {"rays_per_particle", rays_per_particle_json(r)},
          {"duration_s", r.duration_s},
          {"wall_s", r.wall_s},
          {"realtime_factor", r.wall_s > 0 ? r.duration_s / r.wall_s : 0.0},
          {"correct_ms_mean", r.timings.correct.mean_ms()},
          {"predict_ms_mean", r.timings.predict.mean_ms()},
          {"reseed_ms_mean", r.timings.reseed.mean_ms()},
          {"recoveries", r.recoveries_s.size()},
          {"recovery_searches", r.recovery_searches},
          {"recover_ms_mean", r.timings.recover.mean_ms()},
          {"first_search_ms", r.recover_ms.empty() ? json() : json(r.recover_ms.front())},
          {"final_modes", modes_json(r.final_modes)},
          {"odometry_scale", r.odometry_scale},
          {"turn_scale", r.turn_scale},
          {"heading_drift_rad_per_m", r.heading_drift_rad_per_m},
          {"rejected_inputs", r.rejected},
          {"rejections", r.rejections},
          {"ignored_sensors", r.ignored_sensors}};
}

json metrics_json(const Metrics& m) {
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

json map_info_json(const mapping::MapInfo& info) {
  const mapping::GridGeometry& g = info.geometry;
  json j{{"width", g.width},
         {"height", g.height},
         {"resolution_m", g.resolution_m},
         {"origin", {g.origin_x_m, g.origin_y_m, g.origin_yaw_rad}},
         {"extent_m", {g.width * g.resolution_m, g.height * g.resolution_m}},
         {"elevation_min_m", info.elevation_min_m},
         {"elevation_max_m", info.elevation_max_m},
         {"traversable_area_m2", info.traversable_area_m2},
         {"occupied_cells", info.occupied_cells},
         {"unknown_cells", info.unknown_cells},
         {"more_levels", info.more_levels},
         {"more_levels_traversable", info.more_levels_traversable},
         {"grid_memory_mb", static_cast<double>(info.grid_memory_bytes) / 1e6}};
  if (info.has_octomap) {
    j["octomap"] = {{"resolution_m", info.octomap_resolution_m},
                    {"nodes", info.octomap_nodes},
                    {"leaves", info.octomap_leaves},
                    {"occupied_leaves", info.octomap_occupied_leaves},
                    {"memory_mb", static_cast<double>(info.octomap_memory_bytes) / 1e6},
                    {"centroids", info.centroids}};
  }
  return j;
}

Kidnap parse_kidnap(const std::string& text) {
  const auto bad = [&](const std::string& why) {
    return std::invalid_argument("kidnap '" + text + "': " + why);
  };
  const std::size_t colon = text.find(':');
  if (colon == std::string::npos) throw bad("expected T:DX,DY,DYAW");
  std::vector<double> v;
  std::string rest = text.substr(0, colon) + "," + text.substr(colon + 1);
  std::istringstream in(rest);
  std::string cell;
  while (std::getline(in, cell, ',')) {
    std::size_t used = 0;
    double x = 0.0;
    try {
      x = std::stod(cell, &used);
    } catch (const std::exception&) {
      throw bad("'" + cell + "' is not a number");
    }
    if (used != cell.size()) throw bad("'" + cell + "' is not a number");
    if (!std::isfinite(x)) throw bad("values must be finite");
    v.push_back(x);
  }
  if (v.size() != 4)
    throw bad("expected T:DX,DY,DYAW (4 numbers), got " + std::to_string(v.size()));
  return {v[0], v[1], v[2], v[3]};
}

std::vector<std::string> evaluate_backends() {
  std::vector<std::string> backends = mapping::map_backends();
#ifdef INCLINE_HAVE_EMBREE
  backends.emplace_back("mesh");
#endif
  return backends;
}

json evaluate(const EvaluateOptions& o, const EvaluateCallbacks& callbacks, Outcome* kept) {
  const auto t0 = Clock::now();
  const std::vector<std::string> backends = evaluate_backends();
  if (!o.backend.empty() &&
      std::find(backends.begin(), backends.end(), o.backend) == backends.end()) {
    std::string known;
    for (const std::string& b : backends) known += (known.empty() ? "" : ", ") + b;
    throw std::invalid_argument("backend: unknown backend '" + o.backend + "' (known: " + known +
                                ")");
  }
  (void)checked_preset(o.preset, o.config);  // before the long work
  const TriangleMesh world = load_world(o.world);
  if (parse_auto_route(o.route)) report(callbacks, "planning the route " + o.route + " ...");
  if (o.start != "route" && o.start != "random") {
    throw std::invalid_argument("start: expected route or random, got '" + o.start + "'");
  }
  if (o.start == "random" && !o.waypoints.empty()) {
    throw std::invalid_argument("start: a random start needs an auto route, not waypoints");
  }
  const Route route = o.waypoints.empty()
                          ? route_for(o.route, world, o.world, o.seed, o.start == "random")
                          : route_from_points(o.waypoints, o.route);
  report(callbacks, "simulating " + o.sensors + " on " + o.world + " ...");
  const auto t_sim = Clock::now();
  SimulationParams sp =
      simulation_params(o.sensors, o.speed_mps, o.seed, o.imu_noise_rad, o.odometry_error);
  allow_time_for(route, sp);
  sp.kidnaps = o.kidnaps;
  Simulation sim(world, route.waypoints, route.start, sp);
  sim.run().world = o.world;
  std::vector<double> kidnap_stamps;
  for (const Kidnap& k : o.kidnaps) {
    if (!(k.stamp_s > o.settle_s) || !(k.stamp_s < sim.run().duration_s())) {
      throw std::invalid_argument("kidnap at " + std::to_string(k.stamp_s) +
                                  " s: must be after the settle time (" +
                                  std::to_string(o.settle_s) + " s) and before the run ends (" +
                                  std::to_string(sim.run().duration_s()) + " s)");
    }
    kidnap_stamps.push_back(k.stamp_s);
  }
  std::sort(kidnap_stamps.begin(), kidnap_stamps.end());
  const double simulate_s = std::chrono::duration<double>(Clock::now() - t_sim).count();
  const auto t_map = Clock::now();
  mapping::Map map;
  if (o.map == "auto") {
    if (!(o.map_resolution_m >= 0.01 && o.map_resolution_m <= 1.0)) {
      throw std::invalid_argument("map resolution must be in [0.01, 1] m");
    }
    report(callbacks,
           "building the map from the world (" + std::to_string(o.map_resolution_m) + " m) ...");
    map = mapping::build_map_from_mesh(world, o.map_resolution_m, route.start.x(), route.start.y());
  } else {
    map = mapping::load_map(o.map);
  }
  const double map_s = std::chrono::duration<double>(Clock::now() - t_map).count();
  LocalizerParams params = localizer_params_for(sim.run(), o.config, o.seed, o.preset, o.overrides);
  for (double v : o.init_offset) {
    if (!std::isfinite(v)) throw std::invalid_argument("init offset must be finite");
  }
  const Pose3& start = sim.run().ground_truth.front().pose;
  const Rpy r0 = start.rpy();
  params.init_pose =
      Pose3::from_xyz_rpy(start.x() + o.init_offset[0], start.y() + o.init_offset[1], start.z(),
                          r0.roll_rad, r0.pitch_rad, r0.yaw_rad + o.init_offset[2]);
  if (o.global) params.init = LocalizerParams::Init::kGlobal;
  const std::string backend = o.backend.empty() ? params.backend : o.backend;
  Outcome r;
  if (backend == "mesh") {
    // The oracle: the filter casts against the world's exact geometry, as
    // the simulator does; what is left of the error is the filter's own.
#ifdef INCLINE_HAVE_EMBREE
    const raycast::MeshCaster exact(world, params.threads);
    r.replay = replay(sim.run(), sim, exact, map.grid, params, callbacks.progress);
    r.metrics = score(r.replay, sim.run().ground_truth, o.settle_s);
    r.scored = true;
#else
    throw std::invalid_argument("backend mesh needs incline built with Embree");
#endif
  } else {
    r = localize_and_score(sim.run(), sim, map, params, backend, o.settle_s, callbacks.progress);
  }
  json j{
      {"world", o.world},
      {"route", o.route},
      {"map", o.map},
      {"sensors", o.sensors},
      {"backend", backend},
      {"seed", o.seed},
      {"init_offset", o.init_offset},
      {"config", o.config},
      {"preset", o.preset},
      {"set", o.overrides},
      {"speed_mps", o.speed_mps},
      {"imu_noise_rad", o.imu_noise_rad},
      {"odometry_error", o.odometry_error},
      {"settle_s", o.settle_s},
      {"route_length_m", route.length_m},
      {"replay", replay_json(r.replay)},
      {"simulate_s", simulate_s},
      {"map_s", map_s},
      {"caster", caster_json(r)},
      {"peak_rss_mb", peak_rss_mb()},
      // The most threads the run could use (incline --threads, else the cores).
      {"threads", tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism)},
      {"total_s", std::chrono::duration<double>(Clock::now() - t0).count()}};
  const json m = metrics_json(r.metrics);
  for (auto it = m.begin(); it != m.end(); ++it) j[it.key()] = it.value();
  if (parse_auto_route(o.route)) j["route_covered_m"] = route.covered_m;
  // The odometry's error this run drew (Simulation::drift), to compare with
  // the calibration's: the odometry reads 1 + distance times the true wheel
  // travel, turns 1 + turn times the true turn, plus the drift per metre.
  j["simulated_odometry_error"] = {{"distance", sim.drift().x()},
                                   {"turn", sim.drift().y()},
                                   {"heading_drift_rad_per_m", sim.drift().z()}};
  j["false_confidence"] = false_confidence(r.replay, sim.run().ground_truth);
  j["false_good_quality"] =
      false_good_quality(r.replay, sim.run().ground_truth, params.reseed.good_quality_threshold);
  // How often it claims at all: a claim never made is never false.
  j["confident_fraction"] =
      static_cast<double>(std::count_if(r.replay.steps.begin(), r.replay.steps.end(),
                                        [](const Step& s) { return s.confident; })) /
      static_cast<double>(std::max<std::size_t>(1, r.replay.steps.size()));
  j["start"] = o.start;
  j["start_pose"] = {route.start.x(), route.start.y(), route.start.z()};
  if (params.init == LocalizerParams::Init::kGlobal) {
    const std::optional<double> t = converged_after(r.replay, sim.run().ground_truth);
    j["init"] = "global";
    j["global_converged_s"] = t ? json(*t) : json();
  }
  KidnapRules rules;
  rules.low_quality = params.reseed.low_quality_threshold;
  const std::vector<KidnapOutcome> kidnaps =
      score_kidnaps(r.replay, sim.run().ground_truth, kidnap_stamps, rules);
  if (!kidnaps.empty()) {
    j["kidnap_rules"] = {{"low_quality_threshold", rules.low_quality},
                         {"trace_factor", rules.trace_factor},
                         {"trace_window_s", rules.trace_window_s},
                         {"recovered_m", rules.recovered_m},
                         {"recovered_hold_s", rules.recovered_hold_s}};
    json list = json::array();
    const auto or_null = [](const std::optional<double>& v) { return v ? json(*v) : json(); };
    for (const KidnapOutcome& k : kidnaps) {
      list.push_back({{"t", k.stamp_s},
                      {"detect_quality_s", or_null(k.detect_quality_s)},
                      {"detect_trace_s", or_null(k.detect_trace_s)},
                      {"recovery_s", or_null(k.recovery_s)},
                      {"error_after_m", k.error_after_m}});
    }
    j["kidnaps"] = list;
  }
  if (!o.plots.empty()) {
    write_outputs(r, sim.run(), map, o.plots, true);
    if (!kidnaps.empty()) {
      plot_kidnaps(r.metrics, r.replay, kidnaps, rules, fs::path(o.plots) / "kidnaps.png");
    }
    write_route_csv(route, fs::path(o.plots) / "route.csv");
    write_json(fs::path(o.plots) / "summary.json", j);
  }
  if (!o.report.empty()) {
    write_report(o.report, "incline evaluate: " + o.world + ", route " + o.route + ", " + o.sensors,
                 j, r, sim.run(), map, params);
  }
  if (kept != nullptr) *kept = std::move(r);
  return j;
}

namespace {

/// True when the YAML file `path` has the top-level key `key`.
bool names_key(const std::string& path, const std::string& key) {
  try {
    const YAML::Node root = YAML::LoadFile(path);
    return root.IsMap() && static_cast<bool>(root[key]);
  } catch (const YAML::Exception&) {
    return false;  // the config's own reader says what is wrong with it
  }
}

}  // namespace

json localize(const LocalizeOptions& o, const std::function<void(double)>& progress,
              Outcome* kept) {
  if (o.run.empty() == o.bag.empty()) {
    throw std::invalid_argument("run: name a run folder or a bag (one of them)");
  }
  if (o.map.empty() || o.map == "auto") throw std::invalid_argument("map: name a map YAML");
  if (!o.bag.empty()) {
    const ros::Bag bag = ros::Bag::open(o.bag);
    // The config names the frames and, per source, the topic it reads.
    const ros::BagRunOptions bo =
        o.config.empty()
            ? o.bag_options
            : ros::with_config(o.bag_options, mapping::load_localizer_params(o.config));
    const ros::BagRun br = ros::bag_to_run(bag, bo);
    const mapping::Map map = mapping::load_map(o.map);
    LocalizeOptions lo = o;
    // A bag has no truth to start at: where its odometry starts, unless
    // the config says where (init_pose) or to search (init: global).
    lo.init_at_odometry = o.config.empty() || !names_key(o.config, "init_pose");
    lo.extra = {{"bag", ros::bag_run_json(br)}};
    return localize(map, br.run, *br.scans, lo, progress, kept);
  }
  const Run run = read_run(o.run);
  const DiskScans scans(run, o.run);
  const mapping::Map map = mapping::load_map(o.map);
  return localize(map, run, scans, o, progress, kept);
}

json localize(const mapping::Map& map, const Run& run, const ScanSource& scans,
              const LocalizeOptions& o, const std::function<void(double)>& progress,
              Outcome* kept) {
  LocalizerParams params = localizer_params_for(run, o.config, std::nullopt, o.preset, o.overrides);
  if (o.config.empty() && !run.ground_truth.empty()) {
    params.init_pose = run.ground_truth.front().pose;  // no config: start at the truth
  } else if (o.init_at_odometry && !run.odometry.empty()) {
    params.init_pose = run.odometry.front().odom_to_base;
  }
  if (o.global) params.init = LocalizerParams::Init::kGlobal;
  const std::string backend = o.backend.empty() ? params.backend : o.backend;
  Outcome r = localize_and_score(run, scans, map, params, backend, o.settle_s, progress);
  json j{{"run", o.bag.empty() ? o.run : o.bag},
         {"map", o.map},
         {"backend", backend},
         {"replay", replay_json(r.replay)},
         {"caster", caster_json(r)},
         {"peak_rss_mb", peak_rss_mb()}};
  if (r.scored) j["metrics"] = metrics_json(r.metrics);
  if (o.extra.is_object()) j.update(o.extra);
  if (!o.out.empty()) {
    write_outputs(r, run, map, o.out, true);
    write_json(fs::path(o.out) / "summary.json", j);
  }
  if (!o.report.empty()) {
    write_report(o.report, "incline localize: " + (o.bag.empty() ? o.run : o.bag), j, r, run, map,
                 params);
  }
  if (kept != nullptr) *kept = std::move(r);
  return j;
}

void write_json(const fs::path& path, const json& report) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path.string() + ": cannot open for writing");
  out << report.dump(2) << "\n";
  if (!out) throw std::runtime_error(path.string() + ": write failed");
}

}  // namespace incline::eval
