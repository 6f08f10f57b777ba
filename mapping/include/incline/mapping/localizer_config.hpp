#pragma once
/// \file
/// The localizer's YAML configuration (core is Eigen-only, so the file
/// format lives here beside the map YAML reader).
///
/// One flat YAML map; every key is optional and defaults to the value of
/// the preset the file names (`preset: paper`; core/presets.hpp), else to
/// `incline::LocalizerParams{}` (the `default` preset). A source named with
/// only its type gets the preset's settings for that type. Names follow
/// mh_amcl / Nav2 AMCL:
///
/// ```yaml
/// preset: default            # or paper
/// seed: 1
/// backend: embree            # or octomap
/// max_particles: 200
/// min_particles: 60
/// init_pose: {x: 0.0, y: 0.0, z: 0.0, roll: 0.0, pitch: 0.0, yaw: 0.0}
/// init_error_x: 0.1
/// translation_noise: 0.05
/// reseed_percentage_losers: 0.9
/// correct_rate: 10.0
/// correction_sources:
///   front_laser: {type: laser, distance_perception_error: 0.1}
///   pc_0: {type: pointcloud, max_perception_distance: 10.0, point_step: 4}
/// ```

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "incline/core/localizer.hpp"
#include "incline/mapping/octree_io.hpp"

namespace incline::mapping {

/// A configuration that cannot be used: the file (or the text's name) and
/// the key at fault are in the message. A MapError, as every file at fault
/// in this layer is, so that one handler can catch a map's and a config's.
class ConfigError : public MapError {
 public:
  using MapError::MapError;
};

/// Reads a configuration file. Throws ConfigError naming the file and the
/// key for unknown keys, wrong types and out-of-range values.
LocalizerParams load_localizer_params(const std::filesystem::path& path);

/// The same from YAML text; `origin` names it in error messages.
LocalizerParams parse_localizer_params(const std::string& yaml, const std::string& origin);

/// Sets keys of `params` from `KEY=VALUE` assignments (the CLI's `--set`):
/// KEY is a key of the configuration (`max_particles`) or
/// `correction_sources.NAME.KEY` for a key of the source NAME; VALUE is YAML
/// (`0.05`, `true`, `terrain`, `{type: laser}`). Read and checked as a file's
/// keys are, in order, then the whole is validated; ConfigError names
/// `origin` and the key. `correction_sources` given whole starts each source
/// from the default preset's settings for its type.
void apply_localizer_overrides(LocalizerParams& params, const std::vector<std::string>& assignments,
                               const std::string& origin);

/// `params` as YAML that `parse_localizer_params` reads back to the same values.
std::string localizer_params_yaml(const LocalizerParams& params);

}  // namespace incline::mapping
