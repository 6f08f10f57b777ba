#pragma once
// `incline simulate`, `incline localize`, `incline evaluate`, `incline demo`.

#include <cstdint>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace incline::cli {

struct EvalOptions {
  std::string world{"builtin"};  ///< builtin or a mesh file
  std::string route{"builtin"};  ///< builtin or a CSV of x,y
  std::string map{"auto"};       ///< auto (built from the world) or a map YAML
  std::string sensors{"2d,3d"};
  std::string backend;  ///< evaluate/demo: empty = the config's
  std::vector<double> init_offset{0.3 * 0.7071067811865476, 0.3 * 0.7071067811865476, 0.1};
  std::string config;                  ///< localizer YAML; default: built-in defaults
  std::string preset{"default"};       ///< without --config: the preset to start from
  std::vector<std::string> overrides;  // --set KEY=VALUE
  std::string run;                     ///< localize: run folder
  std::string run_backend;             ///< localize: backend; empty = the config's
  std::string bag;                     ///< localize: a ROS 2 bag instead of --run
  std::string base_frame, odom_frame, odom_topic, imu_topic;  ///< localize --bag: TF and topics
  std::uint64_t seed{1};
  double speed_mps{1.0};
  double imu_noise_rad{0.01};        ///< simulated IMU roll/pitch std (SimulationParams)
  double odometry_error{0.05};       ///< simulated odometry scale error std (simulation_params)
  double settle_s{5.0};              ///< estimates before this are left out of the error statistics
  std::vector<std::string> kidnaps;  ///< evaluate: --kidnap T:DX,DY,DYAW, repeatable
  std::string start{"route"};        ///< evaluate: --start route|random
  bool global{false};                ///< evaluate, localize: --global
  double map_resolution_m{0.1};      ///< of the map `--map auto` builds
  std::string out;                   ///< simulate / localize: output folder
  std::string json_out;
  std::string plots;   ///< evaluate: folder for PNGs, CSV and TUM
  std::string report;  ///< evaluate, localize: folder for report.html
  bool quiet{false};
};

/// Adds the evaluation commands to `app`.
void add_eval_commands(CLI::App& app, EvalOptions& options, int& exit_code);

}  // namespace incline::cli
