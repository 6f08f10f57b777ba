#include "map_commands.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>

#include <octomap/OcTree.h>
#include <nlohmann/json.hpp>

#include "incline/mapping/map.hpp"

namespace incline::cli {
namespace {

using nlohmann::json;

int run_info(const MapOptions& o) {
  const mapping::Map m = mapping::load_map(o.map);
  const mapping::GridGeometry& g = m.grid.geometry;
  std::size_t traversable = 0;
  std::size_t occupied = 0;
  std::size_t unknown = 0;
  float zmin = INFINITY;
  float zmax = -INFINITY;
  for (std::size_t i = 0; i < g.cells(); ++i) {
    traversable += m.grid.traversable(i) ? 1 : 0;
    occupied += m.grid.occupancy[i] >= 50 ? 1 : 0;
    unknown += m.grid.occupancy[i] == mapping::kUnknown ? 1 : 0;
    if (std::isfinite(m.grid.elevation_m[i])) {
      zmin = std::min(zmin, m.grid.elevation_m[i]);
      zmax = std::max(zmax, m.grid.elevation_m[i]);
    }
  }
  const double cell_area = g.resolution_m * g.resolution_m;
  json j{{"map", o.map},
         {"width", g.width},
         {"height", g.height},
         {"resolution_m", g.resolution_m},
         {"origin", {g.origin_x_m, g.origin_y_m, g.origin_yaw_rad}},
         {"extent_m", {g.width * g.resolution_m, g.height * g.resolution_m}},
         {"elevation_min_m", zmin},
         {"elevation_max_m", zmax},
         {"traversable_area_m2", static_cast<double>(traversable) * cell_area},
         {"occupied_cells", occupied},
         {"unknown_cells", unknown},
         {"grid_memory_mb",
          static_cast<double>(g.cells() * (sizeof(float) + sizeof(std::int8_t))) / 1e6}};
  if (m.octree) {
    std::size_t leaves = 0;
    std::size_t occupied_leaves = 0;
    for (auto it = m.octree->begin_leafs(); it != m.octree->end_leafs(); ++it) {
      ++leaves;
      occupied_leaves += m.octree->isNodeOccupied(*it) ? 1 : 0;
    }
    j["octomap"] = {{"resolution_m", m.octree->getResolution()},
                    {"nodes", m.octree->size()},
                    {"leaves", leaves},
                    {"occupied_leaves", occupied_leaves},
                    {"memory_mb", static_cast<double>(m.octree->memoryUsage()) / 1e6}};
  }
  std::printf("%s\n  grid      %d x %d cells at %.3f m, origin (%.3f, %.3f, %.3f), %.1f x %.1f m\n",
              o.map.c_str(), g.width, g.height, g.resolution_m, g.origin_x_m, g.origin_y_m,
              g.origin_yaw_rad, g.width * g.resolution_m, g.height * g.resolution_m);
  std::printf(
      "  elevation %.3f .. %.3f m\n  traversable %.1f m2, %zu occupied cells, %zu unknown\n",
      static_cast<double>(zmin), static_cast<double>(zmax),
      static_cast<double>(traversable) * cell_area, occupied, unknown);
  if (m.octree) {
    std::printf("  octomap   %.3f m, %zu nodes, %zu occupied leaves, %.1f MB\n",
                m.octree->getResolution(), m.octree->size(),
                j["octomap"]["occupied_leaves"].get<std::size_t>(),
                j["octomap"]["memory_mb"].get<double>());
  }
  if (!o.json_out.empty()) {
    std::ofstream out(o.json_out);
    if (!out) throw std::runtime_error(o.json_out + ": cannot open for writing");
    out << j.dump(2) << "\n";
  }
  return 0;
}

}  // namespace

void add_map_commands(CLI::App& app, MapOptions& o, int& exit_code) {
  CLI::App* map = app.add_subcommand("map", "maps: inspect (build and render are coming)");
  map->require_subcommand(1);
  CLI::App* info = map->add_subcommand("info", "sizes, extent, elevation range, OctoMap of a map");
  info->add_option("map", o.map, "map YAML")->required();
  info->add_option("--json", o.json_out, "write the facts as JSON to this file");
  info->callback([&] { exit_code = run_info(o); });
}

}  // namespace incline::cli
