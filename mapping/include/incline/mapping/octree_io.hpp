#pragma once
/// \file
/// Loading OctoMaps safely: `.ot` (full), `.bt` (binary) and the
/// `octomap_file` of an extended_map_server YAML.

#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

namespace octomap {
class OcTree;
}

namespace incline::mapping {

/// A map file could not be used. The message starts with the file's path.
class MapError : public std::runtime_error {
 public:
  MapError(const std::filesystem::path& file, const std::string& what)
      : std::runtime_error(file.string() + ": " + what), file_(file) {}
  /// The file at fault.
  [[nodiscard]] const std::filesystem::path& file() const { return file_; }

 private:
  std::filesystem::path file_;
};

/// The map resolutions (voxel and cell sizes) this library accepts, m: a
/// millimetre to a hundred metres. Outside them a file is corrupt, not a
/// map: a 1e-300 m OctoMap put every voxel at the origin, a 1e39 m one
/// overflowed OctoMap's key arithmetic.
inline constexpr double kMinResolution_m = 1e-3;
inline constexpr double kMaxResolution_m = 100.0;

/// True when `resolution_m` is within [kMinResolution_m, kMaxResolution_m].
[[nodiscard]] inline bool plausible_resolution(double resolution_m) {
  return resolution_m >= kMinResolution_m && resolution_m <= kMaxResolution_m;
}

/// "resolution X m is outside [0.001, 100] m", X as %g.
[[nodiscard]] inline std::string implausible_resolution(double resolution_m) {
  char text[96];
  std::snprintf(text, sizeof text, "resolution %g m is outside [%g, %g] m", resolution_m,
                kMinResolution_m, kMaxResolution_m);
  return text;
}

/// Loads an OcTree from `path`: an OctoMap file (`.ot` or `.bt`, told apart by
/// its first line) or a map YAML whose `octomap_file` names one (relative to
/// the YAML's folder). The file is checked completely before OctoMap parses
/// it, so a truncated or corrupt file is an error, never a crash or a hang.
/// Throws MapError naming the file when it is missing, unreadable, not an
/// OcTree (e.g. a ColorOcTree), truncated, corrupt or holds no nodes.
std::unique_ptr<octomap::OcTree> load_octree(const std::filesystem::path& path);

/// The OctoMap file a map YAML names (`octomap_file`, resolved against the
/// YAML's folder). Throws MapError when the YAML cannot be parsed or lacks
/// the key.
std::filesystem::path octomap_path_from_yaml(const std::filesystem::path& yaml_path);

}  // namespace incline::mapping
