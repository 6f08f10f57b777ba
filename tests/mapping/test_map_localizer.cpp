// MapLocalizer: a map file and a config file to a running localizer, over
// every backend a map makes (the ramp world, tests/test_worlds.hpp).

#include "incline/mapping/map_localizer.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "incline/mapping/localizer_config.hpp"
#include "incline/mapping/map_casters.hpp"
#include "incline/mapping/octree_io.hpp"
#include "test_worlds.hpp"

namespace incline::mapping {
namespace {

namespace fs = std::filesystem;

std::shared_ptr<const Map> ramp_map() {
  testing::RampWorld w = testing::make_ramp_world();
  auto m = std::make_shared<Map>();
  m->grid = std::move(w.grid);
  m->octree = std::move(w.tree);
  m->source.yaml = "ramp.yaml";
  return m;
}

LocalizerParams laser_params(const std::string& backend) {
  LocalizerParams p;
  p.backend = backend;
  p.init_pose = Pose3::from_xyz_rpy(4.0, 1.0, 1.0, 0, 0, 0.3);
  SourceParams s;
  s.name = "laser";
  p.sources.push_back(s);
  return p;
}

TEST(MapLocalizer, BuildsTheCasterTheConfigNames) {
  const auto map = ramp_map();
  for (const std::string& backend : map_backends()) {
    MapLocalizer loc(map, laser_params(backend));
    // terrain is an Embree caster over the voxels plus the ground surface.
    EXPECT_EQ(loc.caster().name(), backend == "terrain" ? "embree" : backend);
    EXPECT_EQ(loc.localizer().params().backend, backend);
    EXPECT_EQ(&loc.map(), map.get());
    // The particles stand on the map's ground: the ramp at x = 4 is 1 m up.
    EXPECT_NEAR(loc.localizer().estimate().pose.z(), 1.0, 0.15) << backend;
  }
  MapLocalizer terrain(map, laser_params("terrain"));
  EXPECT_NE(terrain.caster().build_info().representation.find("+surface"), std::string::npos);
}

TEST(MapLocalizer, RejectsWhatItCannotRun) {
  const auto map = ramp_map();
  try {
    MapLocalizer loc(map, laser_params("raytracer"));
    FAIL() << "an unknown backend was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("raytracer"), std::string::npos) << e.what();
  }
  auto no_octree = std::make_shared<Map>(*map);
  no_octree->octree.reset();
  EXPECT_THROW(MapLocalizer(no_octree, laser_params("embree")), std::invalid_argument);
  EXPECT_THROW(MapLocalizer(nullptr, laser_params("embree")), std::invalid_argument);
  LocalizerParams none = laser_params("embree");
  none.sources.clear();
  EXPECT_THROW(MapLocalizer(map, none), std::invalid_argument);
}

TEST(MapLocalizer, FromFilesNamesTheFileAtFault) {
  const fs::path dir =
      fs::temp_directory_path() / ("incline_map_localizer_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  Map map = *ramp_map();
  save_map(map, dir / "ramp.yaml");
  std::ofstream(dir / "good.yaml") << localizer_params_yaml(laser_params("embree"));
  std::ofstream(dir / "bad.yaml")
      << "correction_sources: {laser: {type: laser}}\nmax_partcles: 3\n";
  const MapLocalizer loc = MapLocalizer::from_files(dir / "ramp.yaml", dir / "good.yaml");
  EXPECT_EQ(loc.caster().name(), "embree");
  EXPECT_EQ(loc.map().grid.geometry.width, map.grid.geometry.width);
  try {
    (void)MapLocalizer::from_files(dir / "ramp.yaml", dir / "bad.yaml");
    FAIL() << "a config with an unknown key was accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), dir / "bad.yaml");
    EXPECT_NE(std::string(e.what()).find("max_partcles"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)MapLocalizer::from_files(dir / "missing.yaml", dir / "good.yaml"), MapError);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace incline::mapping
