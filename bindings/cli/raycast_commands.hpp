#pragma once
// `incline raycast verify` and `incline raycast bench`.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace octomap {
class OcTree;
}

namespace incline::cli {

/// The OcTree a `--map` argument names: a map YAML (its `octomap_file`), an
/// .ot/.bt file, or "builtin" (eval::make_builtin_octree).
std::unique_ptr<octomap::OcTree> load_octree_arg(const std::string& map);

/// Options both raycast commands take.
struct RaycastOptions {
  std::string map;  ///< map YAML, .ot/.bt, or "builtin"
  std::string sensor{"vlp16"};
  std::size_t particles{200};
  float max_range_m{10.0F};
  std::uint64_t seed{1};
  int threads{0};
  std::string json_out;
  // verify
  double min_agreement{0.9999};
  // bench
  std::vector<std::string> backends{"embree", "octomap"};
  int repeats{3};
  /// "spread": poses over the whole map; "converged": around one pose
  /// (0.2 m, 0.05 rad), as a converged particle cloud
  std::string poses{"spread"};
  /// "particle-major": each pose's beams together (what the correction
  /// casts); "beam-major": the same beam of consecutive poses together
  std::string order{"particle-major"};
};

/// Adds the `raycast` command group to `app`; the chosen command runs through
/// the callbacks and sets `exit_code`.
void add_raycast_commands(CLI::App& app, RaycastOptions& options, int& exit_code);

}  // namespace incline::cli
