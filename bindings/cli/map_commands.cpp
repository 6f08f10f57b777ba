#include "map_commands.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include <octomap/OcTree.h>
#include <nlohmann/json.hpp>

#include "incline/eval/evaluate.hpp"
#include "incline/eval/outdoor_world.hpp"
#include "incline/eval/render.hpp"
#include "incline/eval/world.hpp"
#include "incline/mapping/elevation_builder.hpp"
#include "incline/mapping/map.hpp"
#include "incline/mapping/map_compare.hpp"
#include "incline/mapping/octree_io.hpp"
#include "incline/mapping/point_source.hpp"
#include "json_report.hpp"

namespace incline::cli {
namespace {

using nlohmann::json;

int run_info(const MapOptions& o) {
  const mapping::Map m = mapping::load_map(o.map);
  const mapping::MapInfo info = mapping::map_info(m);
  const mapping::GridGeometry& g = info.geometry;
  json j{{"map", o.map}};
  j.update(eval::map_info_json(info));
  std::printf("%s\n  grid      %d x %d cells at %.3f m, origin (%.3f, %.3f, %.3f), %.1f x %.1f m\n",
              o.map.c_str(), g.width, g.height, g.resolution_m, g.origin_x_m, g.origin_y_m,
              g.origin_yaw_rad, g.width * g.resolution_m, g.height * g.resolution_m);
  std::printf(
      "  elevation %.3f .. %.3f m\n  traversable %.1f m2, %zu occupied cells, %zu unknown\n",
      static_cast<double>(info.elevation_min_m), static_cast<double>(info.elevation_max_m),
      info.traversable_area_m2, info.occupied_cells, info.unknown_cells);
  if (info.more_levels > 0) {
    std::printf("  levels    %zu more beside the cells' first (%zu traversable)\n",
                info.more_levels, info.more_levels_traversable);
  }
  if (info.has_octomap) {
    std::printf("  octomap   %.3f m, %zu nodes, %zu occupied leaves, %.1f MB\n",
                info.octomap_resolution_m, info.octomap_nodes, info.octomap_occupied_leaves,
                static_cast<double>(info.octomap_memory_bytes) / 1e6);
    std::printf("  centroids %zu voxels (%s)\n", info.centroids,
                info.centroids > 0 ? "faces where the surface is" : "faces at mid-plane");
  }
  write_json(o.json_out, j);
  return 0;
}

int run_build(const MapOptions& o) {
  using Clock = std::chrono::steady_clock;
  std::vector<double> seed = o.seed;
  if (seed.empty() && o.input == "builtin") {  // the built-in route's start
    const Eigen::Vector3d start = eval::builtin_route_start();
    seed = {start.x(), start.y()};
  }
  if (seed.empty()) throw std::invalid_argument("--seed: give X,Y (required but for builtin)");
  if (seed.size() != 2 && seed.size() != 3) {
    throw std::invalid_argument("--seed must be X,Y or X,Y,Z");
  }
  if (!mapping::plausible_resolution(o.resolution_m)) {
    throw std::invalid_argument("--resolution must be in [0.001, 100] m");
  }
  if (o.out.size() < 6 || o.out.substr(o.out.size() - 5) != ".yaml") {
    throw std::invalid_argument("--out must name a .yaml file");
  }
  const auto t0 = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  std::cerr << "[1/4] reading and voxelising " << o.input << " at " << o.resolution_m << " m ...\n";
  const bool generated = o.input == "builtin" || eval::parse_outdoor_spec(o.input).has_value();
  mapping::OccupiedVoxels voxels =
      generated ? mapping::voxelise_mesh(eval::load_world(o.input), o.resolution_m)
                : mapping::voxelise_file(o.input, o.resolution_m);
  std::cerr << "      " << voxels.size() << " occupied voxels (" << elapsed() << " s)\n";
  std::cerr << "[2/4] flood-filling the elevation from the seed ...\n";
  mapping::ElevationBuildParams params;
  params.seed_x_m = seed[0];
  params.seed_y_m = seed[1];
  if (seed.size() == 3) params.seed_z_m = seed[2];
  params.step_m = o.step_m;
  params.clearance_m = o.clearance_m;
  params.robot_height_m = o.robot_height_m;
  mapping::Map map;
  map.grid = mapping::build_elevation(voxels, params);
  map.source.has_elevation = true;
  std::cerr << "      " << map.grid.geometry.width << " x " << map.grid.geometry.height
            << " cells (" << elapsed() << " s)\n";
  std::cerr << "[3/4] building the octree ...\n";
  map.octree = mapping::octree_from_voxels(voxels);
  map.centroids = voxels.centroids;
  voxels = {};
  std::cerr << "      " << map.octree->size() << " octree nodes (" << elapsed() << " s)\n";
  std::cerr << "[4/4] writing " << o.out << " ...\n";
  if (const auto parent = std::filesystem::path(o.out).parent_path(); !parent.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(parent, ec);  // save_map names the file if this failed
  }
  mapping::save_map(map, o.out);
  std::printf("built %s in %.1f s\n", o.out.c_str(), elapsed());
  return 0;
}

int run_compare(const MapOptions& o) {
  mapping::MapLoadOptions no_octomap;
  no_octomap.octomap = false;
  const mapping::Map built = mapping::load_map(o.map, no_octomap);
  const mapping::Map reference = mapping::load_map(o.reference, no_octomap);
  if (o.ignore_border < 0) throw std::invalid_argument("--ignore-border must be >= 0");
  mapping::CompareOptions options;
  options.reference_border_cells = o.ignore_border;
  const mapping::MapComparison c = mapping::compare_maps(built.grid, reference.grid, options);
  if (!o.png.empty()) {
    eval::render_comparison(built.grid, reference.grid, o.png, options);
    std::cerr << "wrote " << o.png << "\n";
  }
  const json j{{"map", o.map},
               {"reference", o.reference},
               {"ignore_border_cells", o.ignore_border},
               {"common_traversable_cells", c.common_traversable},
               {"elevation_diff_median_m", c.elevation_diff_median_m},
               {"elevation_diff_p95_m", c.elevation_diff_p95_m},
               {"traversable_iou", c.traversable_iou},
               {"occupied_f1", c.occupied_f1},
               {"occupied_precision", c.occupied_precision},
               {"occupied_recall", c.occupied_recall}};
  std::printf(
      "elevation |dz|  median %.3f m, p95 %.3f m over %zu common traversable cells\n"
      "traversable IoU %.3f\noccupied F1     %.3f (precision %.3f, recall %.3f; one-cell "
      "tolerance)\n",
      c.elevation_diff_median_m, c.elevation_diff_p95_m, c.common_traversable, c.traversable_iou,
      c.occupied_f1, c.occupied_precision, c.occupied_recall);
  write_json(o.json_out, j);
  return 0;
}

int run_render(const MapOptions& o) {
  if (o.out.size() < 5 || o.out.substr(o.out.size() - 4) != ".png") {
    throw std::invalid_argument("--out must name a .png file");
  }
  mapping::MapLoadOptions no_octomap;
  no_octomap.octomap = false;
  const mapping::Map m = mapping::load_map(o.map, no_octomap);
  eval::RenderOptions options;
  options.pixels_per_cell = o.pixels_per_cell;
  eval::render_map(m.grid, o.out, options);
  std::printf("wrote %s\n", o.out.c_str());
  return 0;
}

}  // namespace

void add_map_commands(CLI::App& app, MapOptions& o, int& exit_code) {
  CLI::App* map = app.add_subcommand("map", "maps: inspect, build, compare, render");
  map->require_subcommand(1);
  CLI::App* info = map->add_subcommand("info", "sizes, extent, elevation range, OctoMap of a map");
  info->add_option("map", o.map, "map YAML")->required();
  info->add_option("--json", o.json_out, "write the facts as JSON to this file");
  info->callback([&] { exit_code = run_info(o); });

  CLI::App* build = map->add_subcommand("build", "build OctoMap + elevation map from a mesh");
  build
      ->add_option("--input", o.input,
                   "mesh (.dae .obj .stl .ply), PCD, builtin, or outdoor:SIZE:SEED")
      ->required();
  build->add_option("--resolution", o.resolution_m, "voxel and cell size, metres")
      ->capture_default_str();
  build
      ->add_option("--seed", o.seed,
                   "where the flood fill starts: X,Y[,Z] (for builtin, default: its route's "
                   "start)")
      ->delimiter(',');
  build->add_option("--step", o.step_m, "largest climbable height change between cells, m")
      ->capture_default_str();
  build->add_option("--clearance", o.clearance_m, "obstacles start this high above the ground, m")
      ->capture_default_str();
  build->add_option("--robot-height", o.robot_height_m, "... and end this high, m")
      ->capture_default_str();
  build->add_option("--out", o.out, "PATH.yaml (also PATH.pgm, PATH_ele.pgm, PATH_octo.ot)")
      ->required();
  build->callback([&] { exit_code = run_build(o); });

  CLI::App* compare = map->add_subcommand(
      "compare", "elevation, traversability and obstacles against a reference map");
  compare->add_option("map", o.map, "map YAML to judge")->required();
  compare
      ->add_option("--ignore-border", o.ignore_border,
                   "leave occupied cells within N cells of the reference's edge out of the F1")
      ->capture_default_str();
  compare->add_option("--png", o.png, "draw where the occupied cells agree and differ");
  compare->add_option("reference", o.reference, "reference map YAML")->required();
  compare->add_option("--json", o.json_out, "write the figures as JSON to this file");
  compare->callback([&] { exit_code = run_compare(o); });

  CLI::App* render = map->add_subcommand("render", "elevation, obstacles and unknown as a PNG");
  render->add_option("map", o.map, "map YAML")->required();
  render->add_option("--out", o.out, "FILE.png")->required();
  render->add_option("--pixels-per-cell", o.pixels_per_cell, "1..16")->capture_default_str();
  render->callback([&] { exit_code = run_render(o); });
}

}  // namespace incline::cli
