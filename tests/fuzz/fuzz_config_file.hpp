#pragma once
// The map and the YAML seeds of the config fuzz target: the tests' walled
// yard at 0.2 m saved as a map folder, every preset's configuration as
// YAML, and the map's YAML whole and as a Nav2 map (occupancy alone).

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "../eval/test_eval_world.hpp"
#include "incline/core/presets.hpp"
#include "incline/mapping/elevation_builder.hpp"
#include "incline/mapping/localizer_config.hpp"
#include "incline/mapping/map.hpp"
#include "scratch_file.hpp"

namespace incline::fuzz {

/// The yard's map, saved in `dir` as m.yaml, m.pgm, m_ele.pgm, m_octo.ot.
inline mapping::Map base_map(const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  mapping::Map map = mapping::build_map_from_mesh(testing::small_world(), 0.2, -6.0, -5.0);
  mapping::save_map(map, dir / "m.yaml");
  return map;
}

/// The seeds, each behind its selector byte (even: a configuration, odd: a
/// map YAML); `dir` receives the map the map YAMLs name.
inline std::vector<std::vector<std::uint8_t>> config_seeds(const std::filesystem::path& dir) {
  std::vector<std::string> texts;
  std::vector<bool> is_map;
  for (const Preset& p : presets()) {
    LocalizerParams params = p.params;
    params.sources = {p.source("laser", SourceParams::Type::kLaser),
                      p.source("lidar", SourceParams::Type::kPointCloud)};
    texts.push_back(mapping::localizer_params_yaml(params));
    is_map.push_back(false);
  }
  texts.push_back(
      "preset: paper\nmax_particles: 300\ncorrection_sources:\n  lidar:\n"
      "    type: pointcloud\n    max_range: 20\n");
  is_map.push_back(false);
  (void)base_map(dir);
  std::ifstream in(dir / "m.yaml");
  const std::string yaml{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  texts.push_back(yaml);
  is_map.push_back(true);
  // A Nav2 map: the lines before the elevation layer.
  std::istringstream lines(yaml);
  std::string nav2, line;
  while (std::getline(lines, line) && line.find("elevation") == std::string::npos) {
    nav2 += line + "\n";
  }
  texts.push_back(nav2 + "wall_height: 1.5\n");
  is_map.push_back(true);
  std::vector<std::vector<std::uint8_t>> seeds;
  for (std::size_t i = 0; i < texts.size(); ++i) {
    std::vector<std::uint8_t> s{static_cast<std::uint8_t>(is_map[i] ? 1 : 0)};
    s.insert(s.end(), texts[i].begin(), texts[i].end());
    seeds.push_back(std::move(s));
  }
  return seeds;
}

}  // namespace incline::fuzz
