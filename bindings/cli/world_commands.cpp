#include "world_commands.hpp"

#include <charconv>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "checks.hpp"
#include "incline/eval/outdoor_world.hpp"
#include "incline/mapping/point_source.hpp"

namespace incline::cli {
namespace {

int run_generate(const WorldOptions& o) {
  if (o.out.size() < 5 || o.out.substr(o.out.size() - 4) != ".ply") {
    throw std::invalid_argument("--out must name a .ply file");
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::cerr << "generating a " << o.size_m << " m outdoor world, seed " << o.seed << " ...\n";
  eval::OutdoorWorldParams p;
  p.size_m = o.size_m;
  p.seed = o.seed;
  p.ground_step_m = o.ground_step_m;
  const eval::OutdoorWorld world(p);
  const double gen_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cerr << "writing " << o.out << " ...\n";
  mapping::save_mesh_ply(world.mesh(), o.out);
  const eval::OutdoorWorld::Counts& c = world.counts();
  // The spec that makes this world again: the size in its shortest exact form.
  char size[32];
  const auto end = std::to_chars(size, size + sizeof size, p.size_m).ptr;
  const std::string spec = "outdoor:" + std::string(size, end) + ":" + std::to_string(p.seed);
  nlohmann::json roads = nlohmann::json::array();
  for (const eval::OutdoorWorld::RoadLine& r : world.roads()) {
    roads.push_back({{"along", r.along_x ? "x" : "y"}, {"at_m", r.at}});
  }
  const nlohmann::json j = {{"size_m", p.size_m},
                            {"seed", p.seed},
                            {"ground_step_m", p.ground_step_m},
                            {"spec", spec},
                            {"vertices", world.mesh().vertices.size()},
                            {"triangles", world.mesh().triangles.size()},
                            {"buildings", c.buildings},
                            {"two_level_buildings", c.two_level_buildings},
                            {"roads", c.roads},
                            {"road_lines", roads},
                            {"trees", c.trees},
                            {"poles", c.poles},
                            {"fences", c.fences},
                            {"walls", c.walls},
                            {"vehicles", c.vehicles},
                            {"generate_s", gen_s},
                            {"out", o.out}};
  if (!o.json_out.empty()) {
    std::ofstream f(o.json_out);
    if (!(f << j.dump(2) << "\n")) throw std::runtime_error(o.json_out + ": cannot write");
  }
  std::printf(
      "wrote %s: %zu triangles; %d buildings (%d of two levels), %d roads, %d trees, "
      "%d poles, %d fences, %d walls, %d vehicles (%.1f s)\n",
      o.out.c_str(), world.mesh().triangles.size(), c.buildings, c.two_level_buildings, c.roads,
      c.trees, c.poles, c.fences, c.walls, c.vehicles, gen_s);
  return 0;
}

}  // namespace

void add_world_commands(CLI::App& app, WorldOptions& o, int& exit_code) {
  CLI::App* world = app.add_subcommand("world", "procedural worlds for the simulator");
  world->require_subcommand(1);
  CLI::App* gen = world->add_subcommand(
      "generate",
      "an outdoor world (hills, roads, buildings, trees, poles, fences, vehicles) as a PLY mesh; "
      "the same world is outdoor:SIZE:SEED wherever a world is read");
  gen->add_option("--size-m", o.size_m, "side of the square world, m (20-2000)")
      ->capture_default_str();
  gen->add_option("--seed", o.seed, "seed of the hills and every placement")
      ->check(seed_check())
      ->capture_default_str();
  gen->add_option("--ground-step", o.ground_step_m, "terrain triangle size, m")
      ->capture_default_str();
  gen->add_option("--out", o.out, "PATH.ply")->required();
  gen->add_option("--json", o.json_out, "write the world's facts as JSON to this file");
  gen->callback([&] { exit_code = run_generate(o); });
}

}  // namespace incline::cli
