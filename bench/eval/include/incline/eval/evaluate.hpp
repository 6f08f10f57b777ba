#pragma once
/// \file
/// The evaluation pipeline behind `incline localize`, `incline evaluate` and
/// `incline demo` (and their Python twins): worlds and routes by name,
/// replay + score, the files a run's results are written to, and the JSON
/// summaries. The CLI adds argument parsing, a progress bar and printing.

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "incline/core/localizer.hpp"
#include "incline/core/mesh.hpp"
#include "incline/eval/bag_run.hpp"
#include "incline/eval/replay.hpp"
#include "incline/eval/run.hpp"
#include "incline/eval/simulator.hpp"
#include "incline/eval/world.hpp"
#include "incline/mapping/map.hpp"
#include "incline/raycast/octree_ray_caster.hpp"

namespace incline::eval {

/// Waypoints and the robot's start (x, y, yaw).
struct Route {
  std::vector<Eigen::Vector2d> waypoints;
  Eigen::Vector3d start{Eigen::Vector3d::Zero()};
  double length_m{0.0};   ///< along the waypoints from the start
  double covered_m{0.0};  ///< of it under a roof (generated routes only)
};

/// "builtin", or a CSV of x,y waypoints whose first row is the start (facing
/// the second). Throws RunError / std::invalid_argument naming the file.
Route load_route(const std::string& route);
/// `route` for a run on `world`: "auto:LENGTH_M" made for the world and
/// `seed` (auto_route.hpp), anything else as load_route reads it. With
/// `start_anywhere` (an auto route only, else std::invalid_argument), it
/// starts on any usable ground at a random heading.
Route route_for(const std::string& route, const TriangleMesh& world, const std::string& world_name,
                std::uint64_t seed, bool start_anywhere = false);
/// Gives `params` time to drive `route`: at least three times its length at
/// the cruise speed (long generated routes outlast the default hour).
void allow_time_for(const Route& route, SimulationParams& params);
/// A route from its points (the first is the start, facing the second).
/// Throws std::invalid_argument for fewer than two points.
Route route_from_points(std::vector<Eigen::Vector2d> points, const std::string& name);

/// Simulation parameters for `sensors` ("2d", "3d" or "2d,3d"; "3d" is the
/// VLP-16, another 3D beam pattern such as "os1-64" replaces it), `speed_mps`
/// in (0, 5], `seed`, the IMU's roll/pitch noise std in [0, 0.5] rad and the
/// odometry's error in [0, 0.5] (the std of its distance and turn scale
/// errors; the heading drift scales with it, 0.5 deg/m at 0.05); the rest at
/// their defaults. Throws std::invalid_argument naming `sensors`, `speed`,
/// `imu noise` or `odometry error`.
SimulationParams simulation_params(
    const std::string& sensors, double speed_mps, std::uint64_t seed,
    double imu_noise_rad = SimulationParams{}.imu_noise_rad,
    double odometry_error = SimulationParams{}.odometry_distance_error);

/// The localizer's configuration for `run`: the YAML file `config` when not
/// empty, else the preset `preset` with one source per sensor of the run
/// (for `default`, with init errors of 0.3 m and 0.1 rad that cover the
/// evaluation's initial offset; another preset keeps its own). `seed`, when
/// given, replaces the file's or the preset's seed. Throws
/// std::invalid_argument for an unknown preset, or a preset other than
/// `default` together with a config (the file names its own). Last, the
/// `overrides` (`KEY=VALUE`, mapping::apply_localizer_overrides) set keys
/// over all of that; a wrong one throws mapping::ConfigError naming it.
LocalizerParams localizer_params_for(const Run& run, const std::string& config,
                                     std::optional<std::uint64_t> seed,
                                     const std::string& preset = "default",
                                     const std::vector<std::string>& overrides = {});

/// A replay and, when the run has ground truth, its score.
struct Outcome {
  Replay replay;
  Metrics metrics;
  bool scored{false};
  /// What the caster cost to set up: wall time of making it from the map
  /// (for terrain, the ground surface too), and its BVH's own figures.
  double caster_setup_s{0.0};
  raycast::BuildInfo caster;
};

/// Replays `run` on `map` with the backend `backend` (empty: the params'),
/// then scores it, leaving out the first `settle_s` seconds. Throws
/// std::invalid_argument when the map has no OctoMap.
Outcome localize_and_score(const Run& run, const ScanSource& scans, const mapping::Map& map,
                           const LocalizerParams& params, const std::string& backend,
                           double settle_s, const std::function<void(double)>& progress = {});

/// Writes into `dir` (created): trajectory.tum, steps.csv, and when scored
/// errors.csv and ground_truth.tum; with `plots`, trajectory.png and
/// errors.png too. Throws std::runtime_error naming a file it cannot write.
void write_outputs(const Outcome& outcome, const Run& run, const mapping::Map& map,
                   const std::filesystem::path& dir, bool plots);

/// The estimates of a replay as a trajectory.
std::vector<StampedPose> trajectory(const Replay& replay);

/// JSON summaries, as the CLI writes them.
nlohmann::json replay_json(const Replay& replay);
nlohmann::json metrics_json(const Metrics& metrics);
/// `incline map info --json` without the "map" key.
nlohmann::json map_info_json(const mapping::MapInfo& info);

/// What `incline evaluate` is asked.
struct EvaluateOptions {
  std::string world{"builtin"};
  std::string route{"builtin"};  ///< builtin or a CSV of x,y (ignored with `waypoints`)
  /// When not empty, the route itself (the first point is the start, facing
  /// the second); `route` then only labels the summary.
  std::vector<Eigen::Vector2d> waypoints;
  std::string map{"auto"};  ///< auto: built from the world; else a map YAML
  double map_resolution_m{0.1};
  std::string sensors{"2d,3d"};
  /// Empty: the configuration's (LocalizerParams::backend). Else one of
  /// mapping::map_backends(), or mesh: the oracle that casts against the
  /// world's exact triangles, as the simulator does, so the error left is
  /// the filter's own and not the map's.
  std::string backend;
  /// DX, DY (m), DYAW (rad) of the initial estimate from the true start:
  /// 0.3 m diagonally and 0.1 rad, the paper's offset.
  std::array<double, 3> init_offset{0.3 * 0.7071067811865476, 0.3 * 0.7071067811865476, 0.1};
  std::string config;                  ///< localizer YAML; empty: `localizer_params_for` defaults
  std::string preset{"default"};       ///< without `config`: the preset to start from
  std::vector<std::string> overrides;  ///< `KEY=VALUE` keys set over the config (`--set`)
  std::uint64_t seed{1};
  double speed_mps{1.0};
  double imu_noise_rad{SimulationParams{}.imu_noise_rad};  ///< simulated IMU roll/pitch std
  /// simulated odometry's scale error std (simulation_params)
  double odometry_error{SimulationParams{}.odometry_distance_error};
  double settle_s{5.0};
  /// The robot carried while the odometry sees nothing (`--kidnap`); the
  /// JSON's `kidnaps` then says how fast the filter noticed and recovered.
  std::vector<Kidnap> kidnaps;
  /// "route": the route's start; "random": a seeded random pose on the
  /// ground with room for the robot (auto routes only: the route is planned
  /// from there).
  std::string start{"route"};
  /// Global localization whatever the configuration says (`init: global`):
  /// the filter is not told where the robot starts.
  bool global{false};
  std::string plots;   ///< folder for the outputs and summary.json; empty: none
  std::string report;  ///< folder for report.html (the page, report.hpp); empty: none
};

/// A kidnap from `--kidnap T:DX,DY,DYAW` (s, m, m, rad). Throws
/// std::invalid_argument naming the text when it is malformed or not finite.
Kidnap parse_kidnap(const std::string& text);

/// The backends `evaluate` takes: mapping::map_backends() and "mesh".
std::vector<std::string> evaluate_backends();

/// Progress reports of a long evaluation.
struct EvaluateCallbacks {
  std::function<void(std::string_view)> stage;  ///< "simulating ...", "building the map ..."
  std::function<void(double)> progress;         ///< replay fraction in [0, 1]
};

/// Simulates, localizes and scores as `incline evaluate`; returns its JSON
/// (the options, "replay", "total_s" and the metrics at the top level).
/// `kept`, when given, receives the replay and metrics.
nlohmann::json evaluate(const EvaluateOptions& options, const EvaluateCallbacks& callbacks = {},
                        Outcome* kept = nullptr);

/// What `incline localize` is asked.
struct LocalizeOptions {
  std::string map;  ///< map YAML
  std::string run;  ///< run folder (or `bag`)
  /// A ROS 2 bag (folder or .db3/.mcap file) instead of a run folder: its
  /// topics chosen by `bag_options`, completed from the config's
  /// `base_frame`, `odom_frame` and the sources' `topic`s
  std::string bag;
  ros::BagRunOptions bag_options;
  /// Start at the run's first odometry pose (set for a bag whose config
  /// names no init_pose)
  bool init_at_odometry{false};
  std::string report;             ///< folder for report.html (the page); empty: none
  nlohmann::json extra;           ///< keys merged into the summary before it is written (a bag's)
  std::string config;             ///< localizer YAML; empty: defaults, starting at the truth if any
  std::string preset{"default"};  ///< without `config`: the preset to start from
  std::vector<std::string> overrides;  ///< `KEY=VALUE` keys set over the config (`--set`)
  std::string backend;                 ///< empty: the config's
  std::string out;                     ///< folder for the outputs and summary.json; empty: none
  double settle_s{5.0};
  bool global{false};  ///< global localization (`init: global`) whatever the config says
};

/// Replays a run folder or a bag through the localizer as `incline
/// localize`. Returns the summary JSON ("run", "map", "backend", "replay",
/// "metrics" when the run has ground truth, "bag" (bag_run_json) for a bag).
/// Without a config, a run with ground truth starts at the truth and a bag
/// at its first odometry pose (the map in the odometry frame).
nlohmann::json localize(const LocalizeOptions& options,
                        const std::function<void(double)>& progress = {}, Outcome* kept = nullptr);
/// The same on a map and a run already in memory; `options.map` and
/// `options.run` only label the summary.
nlohmann::json localize(const mapping::Map& map, const Run& run, const ScanSource& scans,
                        const LocalizeOptions& options,
                        const std::function<void(double)>& progress = {}, Outcome* kept = nullptr);

/// Writes `report` to `path`, indented. Throws std::runtime_error naming it.
void write_json(const std::filesystem::path& path, const nlohmann::json& report);

}  // namespace incline::eval
