// The extended_map_server format: the paper's maps decode to their known
// facts, incline's own maps round-trip, and bad files are clear errors.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <memory>

#include <gtest/gtest.h>
#include <octomap/OcTree.h>
#include <unistd.h>

#include "incline/mapping/map.hpp"
#include "incline/mapping/octree_io.hpp"
#include "incline/mapping/pgm.hpp"
#include "incline/mapping/scan_map.hpp"
#include "test_maps.hpp"

namespace incline::mapping {

using raycast::add_box;
using raycast::finish_tree;
namespace {

namespace fs = std::filesystem;

fs::path shared(const std::string& rel) { return fs::path(INCLINE_SHARED_DATA_DIR) / rel; }

std::pair<float, float> elevation_range(const Map& m) {
  const auto [lo, hi] = std::minmax_element(m.grid.elevation_m.begin(), m.grid.elevation_m.end());
  return {*lo, *hi};
}

/// The most common elevation, to 1 cm.
double dominant_elevation(const Map& m) {
  std::map<long, int> counts;
  for (const float z : m.grid.elevation_m) ++counts[std::lround(z * 100.0F)];
  const long cm = std::max_element(counts.begin(), counts.end(), [](const auto& a, const auto& b) {
                    return a.second < b.second;
                  })->first;
  return static_cast<double>(cm) / 100.0;
}

struct SharedMapFacts {
  std::string yaml;
  int width, height;
  double origin_x, origin_y;
  std::size_t octree_nodes;
};

class SharedMap : public ::testing::TestWithParam<SharedMapFacts> {};

// Facts from ../shared/reference/mh_amcl_upstream.md, section 7.
TEST_P(SharedMap, DecodesToItsKnownFacts) {
  const SharedMapFacts& f = GetParam();
  if (!fs::exists(shared(f.yaml))) GTEST_SKIP() << "shared data absent: " << shared(f.yaml);
  const Map m = load_map(shared(f.yaml));
  const GridGeometry& g = m.grid.geometry;
  EXPECT_EQ(g.width, f.width);
  EXPECT_EQ(g.height, f.height);
  EXPECT_DOUBLE_EQ(g.resolution_m, 0.1);
  EXPECT_DOUBLE_EQ(g.origin_x_m, f.origin_x);
  EXPECT_DOUBLE_EQ(g.origin_y_m, f.origin_y);
  // The elevation spans min_height..max_height within one 8-bit step.
  const double step = (m.source.max_height_m - m.source.min_height_m) / 255.0 + 1e-6;
  const auto [lo, hi] = elevation_range(m);
  EXPECT_NEAR(lo, m.source.min_height_m, step);
  EXPECT_NEAR(hi, m.source.max_height_m, step);
  // The ground floor of every shipped 3D map is at about z = 0.
  EXPECT_NEAR(dominant_elevation(m), 0.0, 0.05);
  ASSERT_NE(m.octree, nullptr);
  EXPECT_DOUBLE_EQ(m.octree->getResolution(), 0.1);
  EXPECT_EQ(m.octree->size(), f.octree_nodes);
  // The maps are centred on (0, 0): the centre cell is on the map.
  EXPECT_NE(m.grid.ground_at(0.05, 0.05).status, GroundStatus::kOffMap);
  EXPECT_EQ(m.grid.ground_at(f.origin_x - 0.05, 0.0).status, GroundStatus::kOffMap);
}

INSTANTIATE_TEST_SUITE_P(
    PaperMaps, SharedMap,
    ::testing::Values(SharedMapFacts{"maps/home.yaml", 240, 300, -12, -15, 166408},
                      SharedMapFacts{"maps/uneven_floor.yaml", 190, 170, -9.5, -8.5, 46981},
                      SharedMapFacts{"maps/house_uneven.yaml", 300, 520, -15, -26, 505743}),
    [](const ::testing::TestParamInfo<SharedMapFacts>& p) {
      return fs::path(p.param.yaml).stem().string();
    });

TEST(SharedMapHome, IsFlat) {
  if (!fs::exists(shared("maps/home.yaml"))) GTEST_SKIP() << "shared data absent";
  const Map m = load_map(shared("maps/home.yaml"));
  const auto [lo, hi] = elevation_range(m);
  EXPECT_GE(lo, -0.0101F);
  EXPECT_LE(hi, 0.0001F);
}

TEST(SharedMapSimpleUnevenHouse, LoadsWithoutItsMissingOctomap) {
  const fs::path yaml = shared("maps/simple_uneven_house.yaml");
  if (!fs::exists(yaml)) GTEST_SKIP() << "shared data absent";
  try {
    (void)load_map(yaml);
    FAIL() << "expected an error for the absent OctoMap";
  } catch (const MapError& e) {
    EXPECT_NE(std::string(e.what()).find("simple_uneven_house_octo.ot"), std::string::npos);
  }
  MapLoadOptions no_octomap;
  no_octomap.octomap = false;
  const Map m = load_map(yaml, no_octomap);
  EXPECT_EQ(m.grid.geometry.width, 780);
  EXPECT_EQ(m.grid.geometry.height, 780);
  EXPECT_EQ(m.octree, nullptr);
  const auto [lo, hi] = elevation_range(m);
  EXPECT_NEAR(lo, -2.61, 0.03);
  EXPECT_NEAR(hi, 3.09, 0.03);
}

class MapFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("incline_map_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name, std::ios::binary) << text;
    return dir_ / name;
  }
  /// A 4 x 2 PGM with the given pixels (top row first).
  fs::path pgm(const std::string& name, std::vector<std::uint16_t> px, int w = 4, int h = 2) const {
    write_pgm(dir_ / name, GrayImage{w, h, 255, std::move(px)});
    return dir_ / name;
  }
  static std::string yaml(const std::string& extra = "") {
    return "image: occ.pgm\nresolution: 0.5\norigin: [100.0, 50.0, 0.0]\nnegate: 0\n"
           "occupied_thresh: 0.65\nfree_thresh: 0.25\n" +
           extra;
  }
  void expect_error(const fs::path& p, const std::string& what) const {
    try {
      (void)load_map(p);
      ADD_FAILURE() << "expected an error loading " << p;
    } catch (const MapError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  }
  fs::path dir_;
};

TEST_F(MapFiles, DecodesTrinaryScaleRawAndNegate) {
  // Pixels: white, black, mid-grey (unknown in trinary), light grey.
  pgm("occ.pgm", {254, 0, 128, 200, 254, 254, 254, 254});
  Map m = load_map(write("t.yaml", yaml()));
  // Top image row is the highest y: grid row 1.
  const ElevationGrid& g = m.grid;
  EXPECT_EQ(g.occupancy[g.index(0, 1)], kFree);
  EXPECT_EQ(g.occupancy[g.index(1, 1)], kOccupied);
  EXPECT_EQ(g.occupancy[g.index(2, 1)], kUnknown);
  EXPECT_EQ(g.occupancy[g.index(3, 1)], kFree);  // occ = 0.216 < 0.25
  m = load_map(write("s.yaml", yaml("mode: scale\n")));
  // occ = 1 - 128/255 = 0.498: (0.498 - 0.25) / 0.4 * 100 = 62.
  EXPECT_EQ(m.grid.occupancy[m.grid.index(2, 1)], 62);
  m = load_map(write("n.yaml",
                     "image: occ.pgm\nresolution: 0.5\norigin: [0, 0, 0]\nnegate: 1\n"
                     "occupied_thresh: 0.65\nfree_thresh: 0.25\n"));
  EXPECT_EQ(m.grid.occupancy[m.grid.index(0, 1)], kOccupied);
  EXPECT_EQ(m.grid.occupancy[m.grid.index(1, 1)], kFree);
  pgm("raw.pgm", {0, 50, 100, 101, 0, 0, 0, 0});
  m = load_map(write("r.yaml",
                     "image: raw.pgm\nmode: raw\nresolution: 0.5\norigin: [0, 0, 0]\n"
                     "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.25\n"));
  EXPECT_EQ(m.grid.occupancy[m.grid.index(1, 1)], 50);
  EXPECT_EQ(m.grid.occupancy[m.grid.index(3, 1)], kUnknown);
}

TEST_F(MapFiles, ElevationDecodingAndLookupAtAnyOrigin) {
  pgm("occ.pgm", {254, 254, 254, 0, 254, 254, 128, 254});
  pgm("ele.pgm", {255, 0, 51, 0, 255, 255, 255, 255});  // darker is higher
  const Map m = load_map(
      write("e.yaml", yaml("elevation_image: ele.pgm\nmin_height: -1.0\nmax_height: 4.0\n")));
  const ElevationGrid& g = m.grid;
  // Cell (1, 1) (pixel column 1, top row) spans x 100.5..101, y 50.5..51.
  const GroundHeight top = g.ground_at(100.7, 50.9);
  EXPECT_EQ(top.status, GroundStatus::kTraversable);
  EXPECT_FLOAT_EQ(top.z_m, 4.0F);
  EXPECT_FLOAT_EQ(g.ground_at(100.2, 50.7).z_m, -1.0F);
  EXPECT_NEAR(g.ground_at(101.2, 50.7).z_m, -1.0 + 0.8 * 5.0, 1e-5);
  EXPECT_EQ(g.ground_at(101.7, 50.7).status, GroundStatus::kNotTraversable);  // occupied
  EXPECT_EQ(g.ground_at(101.2, 50.2).status, GroundStatus::kNotTraversable);  // unknown
  EXPECT_EQ(g.ground_at(0.0, 0.0).status, GroundStatus::kOffMap);  // upstream would look here
  EXPECT_EQ(g.ground_at(99.99, 50.2).status, GroundStatus::kOffMap);
  EXPECT_EQ(g.ground_at(102.01, 50.2).status, GroundStatus::kOffMap);
  EXPECT_TRUE(std::isnan(g.ground_at(102.01, 50.2).z_m));
}

TEST_F(MapFiles, RoundTripKeepsLayersWithinOneStep) {
  Map m;
  GridGeometry& geo = m.grid.geometry;
  geo = GridGeometry{0.1, -3.2, 7.5, 0.0, 40, 30};
  m.grid.elevation_m.resize(geo.cells());
  m.grid.occupancy.resize(geo.cells());
  for (int r = 0; r < geo.height; ++r) {
    for (int c = 0; c < geo.width; ++c) {
      m.grid.elevation_m[m.grid.index(c, r)] = 0.05F * static_cast<float>(c) - 0.5F;
      m.grid.occupancy[m.grid.index(c, r)] =
          (c + r) % 7 == 0 ? kOccupied : (r == 3 ? kUnknown : kFree);
    }
  }
  m.octree = incline::testing::tree_with([](octomap::OcTree& t) {
    add_box(t, {-3.0, 7.5, 0.0}, {-1.0, 9.0, 1.0});
  });
  save_map(m, dir_ / "saved.yaml");
  for (const char* f : {"saved.yaml", "saved.pgm", "saved_ele.pgm", "saved_octo.ot"}) {
    EXPECT_TRUE(fs::exists(dir_ / f)) << f;
  }
  const Map back = load_map(dir_ / "saved.yaml");
  ASSERT_EQ(back.grid.geometry.width, 40);
  ASSERT_EQ(back.grid.geometry.height, 30);
  EXPECT_DOUBLE_EQ(back.grid.geometry.origin_x_m, -3.2);
  EXPECT_DOUBLE_EQ(back.grid.geometry.origin_y_m, 7.5);
  const double step = (1.95 + 0.5) / 255.0;
  for (std::size_t i = 0; i < geo.cells(); ++i) {
    ASSERT_NEAR(back.grid.elevation_m[i], m.grid.elevation_m[i], step) << i;
    ASSERT_EQ(back.grid.occupancy[i], m.grid.occupancy[i]) << i;
  }
  ASSERT_NE(back.octree, nullptr);
  EXPECT_EQ(back.octree->size(), m.octree->size());
}

// A map that knows where its surfaces lie in the voxels (built from a mesh)
// keeps that through save and load; a bad centroids file is an error
// naming it, its size checked against its count before anything is made.
TEST_F(MapFiles, CentroidsRoundTripAndBadCentroidFilesAreErrors) {
  Map m;
  m.grid.geometry = GridGeometry{0.1, 0.0, 0.0, 0.0, 20, 20};
  m.grid.elevation_m.assign(m.grid.geometry.cells(), 0.0F);
  m.grid.occupancy.assign(m.grid.geometry.cells(), kFree);
  m.octree = incline::testing::tree_with([](octomap::OcTree& t) {
    add_box(t, {0.5, 0.5, 0.0}, {1.0, 1.0, 1.0});
  });
  using raycast::VoxelCentroids;
  m.centroids = std::make_shared<const VoxelCentroids>(std::vector<VoxelCentroids::Entry>{
      {VoxelCentroids::pack({32773, 32773, 32768}), {51, 127, 200}},
      {VoxelCentroids::pack({32774, 32773, 32768}), {0, 254, 3}}});
  save_map(m, dir_ / "c.yaml");
  EXPECT_TRUE(fs::exists(dir_ / "c_centroids.bin"));
  const Map back = load_map(dir_ / "c.yaml");
  ASSERT_NE(back.centroids, nullptr);
  ASSERT_EQ(back.centroids->size(), 2U);
  EXPECT_EQ(*back.centroids->at({32774, 32773, 32768}), (std::array<std::uint8_t, 3>{0, 254, 3}));
  // Without the OctoMap the centroids are not read either.
  MapLoadOptions no_octomap;
  no_octomap.octomap = false;
  EXPECT_EQ(load_map(dir_ / "c.yaml", no_octomap).centroids, nullptr);

  std::ifstream in(dir_ / "c_centroids.bin", std::ios::binary);
  const std::string good((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_EQ(good.size(), 24U + 2U * 11U);
  const auto with_bytes = [&](const std::string& bytes) {
    write("c_centroids.bin", bytes);
    return dir_ / "c.yaml";
  };
  expect_error(with_bytes(good.substr(0, good.size() - 1)),
               "c_centroids.bin: declares 2 voxels, but its 45 bytes hold 1");
  std::string lying = good;
  lying[16] = '\xff';  // the count's low byte: 255 voxels
  expect_error(with_bytes(lying), "declares 255 voxels");
  std::string huge = good;
  for (int i = 16; i < 24; ++i) huge[static_cast<std::size_t>(i)] = '\x7f';
  expect_error(with_bytes(huge), "(truncated or corrupt)");
  expect_error(with_bytes("INCCENT2" + good.substr(8)), "not a centroids file");
  expect_error(with_bytes("short"), "not a centroids file");
  std::string swapped = good.substr(0, 24) + good.substr(35, 11) + good.substr(24, 11);
  expect_error(with_bytes(swapped), "voxel 1 is not after the one before it");
  std::string past = good;
  past[24 + 8] = '\xff';  // a fraction of 255
  expect_error(with_bytes(past), "voxel 0 is corrupt");
  std::string other_res = good;
  const double half = 0.05;
  std::memcpy(other_res.data() + 8, &half, sizeof half);
  expect_error(with_bytes(other_res), "its resolution 0.050000 m is not the OctoMap's 0.100000 m");
  fs::remove(dir_ / "c_centroids.bin");
  expect_error(dir_ / "c.yaml", "its centroids_file");
  write("nav2.yaml", yaml("centroids_file: c_centroids.bin\n"));
  pgm("occ.pgm", {254, 254, 254, 254, 254, 254, 254, 254});
  expect_error(dir_ / "nav2.yaml", "'centroids_file' needs an octomap_file");
}

// A map of several levels saves them beside its layers and loads them back;
// a bad levels file is an error naming it and the line.
TEST_F(MapFiles, LevelsRoundTripAndBadLevelFilesAreErrors) {
  Map m;
  m.grid.geometry = GridGeometry{0.5, 0.0, 0.0, 0.0, 4, 2};
  m.grid.elevation_m.assign(m.grid.geometry.cells(), 0.0F);
  m.grid.occupancy.assign(m.grid.geometry.cells(), kFree);
  m.grid.more_levels = {{1, 2.25F, kFree}, {1, 4.5F, kOccupied}, {6, 2.0F, kFree}};
  save_map(m, dir_ / "l.yaml");
  ASSERT_TRUE(fs::exists(dir_ / "l_levels.csv"));
  const Map back = load_map(dir_ / "l.yaml");
  EXPECT_EQ(back.grid.more_levels, m.grid.more_levels);
  EXPECT_NEAR(back.grid.ground_near(0.75, 0.25, 2.0).z_m, 2.25, 1e-6);  // cell (1, 0)
  EXPECT_EQ(back.grid.ground_near(0.75, 0.25, 5.0).status, GroundStatus::kNotTraversable);
  EXPECT_NEAR(back.grid.ground_near(0.75, 0.25, 0.5).z_m, 0.0, 1e-6);
  EXPECT_EQ(back.grid.levels_at(0.75, 0.25).size(), 3U);
  EXPECT_EQ(back.grid.levels_at(0.25, 0.25).size(), 1U);

  const auto with_levels = [&](const std::string& text) {
    write("l_levels.csv", text);
    return dir_ / "l.yaml";
  };
  const std::string header = "col,row,z,occupancy\n";
  expect_error(with_levels("x,y,z\n"), "l_levels.csv: line 1: expected the header");
  expect_error(with_levels(header + "1,0,2.0\n"), "l_levels.csv: line 2: expected col,row,z");
  expect_error(with_levels(header + "1,0,abc,0\n"), "line 2: expected col,row,z");
  expect_error(with_levels(header + "1,0,2,0,7\n"), "line 2: expected col,row,z");
  expect_error(with_levels(header + "0,0,1,0\n4,0,2.0,0\n"), "line 3: cell (4, 0) is off the 4x2");
  expect_error(with_levels(header + "1,-1,2.0,0\n"), "is off the 4x2 grid");
  expect_error(with_levels(header + "1,0,1e300,0\n"), "line 2: z must be a finite height");
  expect_error(with_levels(header + "1,0,2.0,101\n"), "occupancy must be -1 (unknown) to 100");
  std::string many = header;
  for (int k = 0; k < 200; ++k) many += "1,1," + std::to_string(k) + ",0\n";
  expect_error(with_levels(many), "more levels than 16 per cell");
  fs::remove(dir_ / "l_levels.csv");
  expect_error(dir_ / "l.yaml", "l_levels.csv: levels file not found");
  write("nav2.yaml", yaml("levels_file: l_levels.csv\n"));
  pgm("occ.pgm", {254, 254, 254, 254, 254, 254, 254, 254});
  expect_error(dir_ / "nav2.yaml", "'levels_file' needs an elevation_image");
}

// A YAML whose resolution is not its OctoMap's (issue "hostile input": once
// taken silently, the grid's columns then missing the voxels'): an error
// naming both.
TEST_F(MapFiles, GridAndOctomapResolutionsMustAgree) {
  Map m;
  m.grid.geometry = GridGeometry{0.1, 0.0, 0.0, 0.0, 20, 20};
  m.grid.elevation_m.assign(m.grid.geometry.cells(), 0.0F);
  m.grid.occupancy.assign(m.grid.geometry.cells(), kFree);
  m.octree = incline::testing::tree_with(
      [](octomap::OcTree& t) {
        add_box(t, {0.5, 0.5, 0.0}, {1.0, 1.0, 1.0});
      },
      0.05);
  save_map(m, dir_ / "mixed.yaml");
  expect_error(dir_ / "mixed.yaml",
               "mixed.yaml: key 'resolution' is 0.100000 m but its "
               "octomap_file 'mixed_octo.ot' is at 0.050000 m");
}

TEST_F(MapFiles, BadYamlKeys) {
  pgm("occ.pgm", std::vector<std::uint16_t>(8, 254));
  expect_error(write("unknown.yaml", yaml("colour: red\n")), "unknown key 'colour'");
  expect_error(write("twice.yaml", yaml("resolution: 0.25\n")), "key 'resolution' is given twice");
  expect_error(write("complex_key.yaml", yaml("? [a, b]\n: 1\n")), "a key that is not a name");
  // A resolution no map has (the config fuzz target's 2.5e39 m overflowed
  // OctoMap's key arithmetic building a Nav2 map's walls).
  const std::string rest =
      "origin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.25\n";
  expect_error(write("huge_res.yaml", "image: occ.pgm\nresolution: 2.5e39\n" + rest),
               "key 'resolution': resolution 2.5e+39 m is outside [0.001, 100] m");
  expect_error(write("tiny_res.yaml", "image: occ.pgm\nresolution: 1e-9\n" + rest),
               "is outside [0.001, 100] m");
  // A Nav2 map whose occupied cells lie beyond the OctoMap's 16-bit keys
  // (+-16 km at 0.5 m): its walls would wrap around to wrong places.
  pgm("walls.pgm", std::vector<std::uint16_t>(8, 0));
  expect_error(write("far.yaml",
                     "image: walls.pgm\nresolution: 0.5\norigin: [1e7, 0, 0]\n"
                     "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.25\n"),
               "beyond the OctoMap's reach");
  // ... and farther than an int of voxels (OctoMap's own check overflowed).
  expect_error(write("farther.yaml",
                     "image: walls.pgm\nresolution: 0.5\norigin: [5e7, 0, 0]\n"
                     "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.25\n"),
               "beyond the OctoMap's reach");
  expect_error(write("farthest.yaml",
                     "image: walls.pgm\nresolution: 0.5\norigin: [-1.8e65, 0, 0]\n"
                     "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.25\n"),
               "key 'origin': x and y must be within +-1e8 m");
  // Walls of more voxels than memory allows, refused before any is made (a
  // 4 MB PGM of occupied cells at 0.05 m with 1.6 m walls took over 5.7 GB).
  pgm("tall.pgm", std::vector<std::uint16_t>(400, 0), 40, 10);
  expect_error(write("tall.yaml",
                     "image: tall.pgm\nresolution: 0.001\norigin: [0, 0, 0]\n"
                     "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.25\n"
                     "wall_height: 100\n"),
               "wall voxels, over the limit of 16777216");
  pgm("flat_ele.pgm", std::vector<std::uint16_t>(8, 128));
  expect_error(write("upside.yaml",
                     yaml("elevation_image: flat_ele.pgm\nmin_height: 4.0\nmax_height: -1.0\n")),
               "'min_height' (4.000000) is above 'max_height' (-1.000000)");
  expect_error(write("missing.yaml",
                     "image: occ.pgm\norigin: [0, 0, 0]\nnegate: 0\n"
                     "occupied_thresh: 0.65\nfree_thresh: 0.25\n"),
               "missing key 'resolution'");
  expect_error(write("type.yaml",
                     "image: occ.pgm\nresolution: fine\norigin: [0, 0, 0]\nnegate: 0\n"
                     "occupied_thresh: 0.65\nfree_thresh: 0.25\n"),
               "key 'resolution' has the wrong type");
  expect_error(write("origin.yaml",
                     "image: occ.pgm\nresolution: 0.1\norigin: [0, 0]\nnegate: 0\n"
                     "occupied_thresh: 0.65\nfree_thresh: 0.25\n"),
               "key 'origin' must be [x, y, yaw]");
  expect_error(write("mode.yaml", yaml("mode: fancy\n")),
               "key 'mode' must be trinary, scale or raw");
  expect_error(write("negate.yaml",
                     "image: occ.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 3\n"
                     "occupied_thresh: 0.65\nfree_thresh: 0.25\n"),
               "key 'negate' must be 0, 1, true or false");
  expect_error(write("heights.yaml", yaml("min_height: 0\nmax_height: 1\n")),
               "without 'elevation_image'");
  expect_error(write("noheight.yaml", yaml("elevation_image: occ.pgm\n")),
               "missing key 'min_height'");
  expect_error(dir_ / "absent.yaml", "absent.yaml");
}

TEST_F(MapFiles, BadImages) {
  pgm("occ.pgm", std::vector<std::uint16_t>(8, 254));
  pgm("small_ele.pgm", std::vector<std::uint16_t>(6, 0), 3, 2);
  expect_error(
      write("size.yaml", yaml("elevation_image: small_ele.pgm\nmin_height: 0\nmax_height: 1\n")),
      "elevation image is 3x2 but");
  write("notpgm.png", "\x89PNG\r\n\x1a\n....");
  expect_error(write("png.yaml",
                     "image: notpgm.png\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\n"
                     "occupied_thresh: 0.65\nfree_thresh: 0.25\n"),
               "notpgm.png: not a PGM image");
  write("cut.pgm", "P5\n4 2\n255\n\xfe\xfe");
  expect_error(write("cut.yaml",
                     "image: cut.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\n"
                     "occupied_thresh: 0.65\nfree_thresh: 0.25\n"),
               "cut.pgm: truncated PGM");
  // A header asking for 1.6 G pixels in 21 bytes: refused before any allocation.
  write("huge.pgm", "P2\n40000 40000\n255\n0\n");
  expect_error(write("huge.yaml",
                     "image: huge.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\n"
                     "occupied_thresh: 0.65\nfree_thresh: 0.25\n"),
               "huge.pgm: truncated PGM: the header says 40000 x 40000 pixels, the file holds "
               "at most 2");
  write("huge5.pgm", "P5\n40000 40000\n255\n\xfe\xfe");
  expect_error(write("huge5.yaml",
                     "image: huge5.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\n"
                     "occupied_thresh: 0.65\nfree_thresh: 0.25\n"),
               "huge5.pgm: truncated PGM: the header says 40000 x 40000 pixels, the file "
               "holds at most 2");
  expect_error(write("gone.yaml",
                     "image: gone.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\n"
                     "occupied_thresh: 0.65\nfree_thresh: 0.25\n"),
               "gone.pgm: file not found");
  write("bad.ot", "# Octomap OcTree file\nid OcTree\nsize 3\nres 0.1\ndata\n\x01");
  expect_error(write("octo.yaml", yaml("octomap_file: bad.ot\nbinary: false\n")),
               "bad.ot: truncated");
}

}  // namespace
}  // namespace incline::mapping

namespace incline::mapping {
namespace {

/// Occupied voxels of `tree` whose centre is within `r` of (x, y, z).
std::size_t occupied_near(const octomap::OcTree& tree, double x, double y, double z, double r) {
  std::size_t n = 0;
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const octomap::point3d c = it.getCoordinate();
    if (std::abs(c.x() - x) <= r + 0.5 * it.getSize() &&
        std::abs(c.y() - y) <= r + 0.5 * it.getSize() &&
        std::abs(c.z() - z) <= r + 0.5 * it.getSize()) {
      ++n;
    }
  }
  return n;
}

TEST_F(MapFiles, ANav2MapLoadsAsFlatGroundWithItsOccupiedCellsAsWalls) {
  // Top row: free, occupied, free, free; bottom row all free.
  pgm("occ.pgm", {254, 0, 254, 254, 254, 254, 254, 254});
  const Map m = load_map(write("nav2.yaml", yaml()));
  ASSERT_NE(m.octree, nullptr);
  EXPECT_DOUBLE_EQ(m.octree->getResolution(), 0.5);
  EXPECT_DOUBLE_EQ(m.source.wall_height_m, 2.0);
  // The occupied cell (col 1, row 1) is centred at (100.75, 50.75): a wall
  // from 0 to 2 m; its free neighbours have none.
  EXPECT_GT(occupied_near(*m.octree, 100.75, 50.75, 1.75, 0.01), 0U);
  EXPECT_GT(occupied_near(*m.octree, 100.75, 50.75, 0.25, 0.01), 0U);
  EXPECT_EQ(occupied_near(*m.octree, 100.75, 50.75, 2.25, 0.01), 0U);
  EXPECT_EQ(occupied_near(*m.octree, 100.25, 50.75, 1.0, 0.01), 0U);
  EXPECT_EQ(m.grid.ground_at(100.25, 50.25).z_m, 0.0F);
  // The YAML's wall_height wins; 0 makes none.
  const Map tall = load_map(write("tall.yaml", yaml("wall_height: 3.0\n")));
  EXPECT_GT(occupied_near(*tall.octree, 100.75, 50.75, 2.75, 0.01), 0U);
  EXPECT_EQ(load_map(write("none.yaml", yaml("wall_height: 0\n"))).octree, nullptr);
  expect_error(write("bad.yaml", yaml("wall_height: -1\n")), "'wall_height' must be in [0, 1000]");
  // A map with its own elevation or OctoMap takes no walls.
  pgm("ele.pgm", std::vector<std::uint16_t>(8, 128));
  expect_error(write("ele.yaml", yaml("elevation_image: ele.pgm\nmin_height: 0\nmax_height: 1\n"
                                      "wall_height: 2\n")),
               "'wall_height' is for Nav2 maps");
  // Saved, it is a Nav2 map again.
  save_map(m, dir_ / "saved.yaml");
  EXPECT_FALSE(fs::exists(dir_ / "saved_ele.pgm"));
  const Map back = load_map(dir_ / "saved.yaml");
  ASSERT_NE(back.octree, nullptr);
  EXPECT_EQ(back.grid.occupancy, m.grid.occupancy);
}

TEST(ScanMap, BeamsInASquareRoomMakeItsWallsAndFreeInside) {
  // A robot at the centre of a 4 m square room, a beam per degree.
  std::vector<PlanarBeam> beams;
  for (int k = 0; k < 360; ++k) {
    const double a = k * M_PI / 180.0;
    const Eigen::Vector2d d(std::cos(a), std::sin(a));
    const double t = 2.04 / std::max(std::abs(d.x()), std::abs(d.y()));  // walls at |x|, |y| = 2.04
    beams.push_back({Eigen::Vector2d::Zero(), t * d, true});
  }
  ScanMapParams p;
  p.resolution_m = 0.1;
  const Map m = scan_map(beams, p);
  int col = 0;
  int row = 0;
  ASSERT_TRUE(m.grid.geometry.cell_of(2.04, 0.05, col, row));
  EXPECT_EQ(m.grid.occupancy[m.grid.index(col, row)], kOccupied);
  ASSERT_TRUE(m.grid.geometry.cell_of(1.0, 0.05, col, row));
  EXPECT_EQ(m.grid.occupancy[m.grid.index(col, row)], kFree);
  ASSERT_TRUE(m.grid.geometry.cell_of(2.6, 0.05, col, row));
  EXPECT_EQ(m.grid.occupancy[m.grid.index(col, row)], kUnknown);  // behind the wall
  ASSERT_NE(m.octree, nullptr);
  EXPECT_GT(occupied_near(*m.octree, 2.04, 0.05, 1.0, 0.05), 0U);
  EXPECT_THROW((void)scan_map({}, p), std::invalid_argument);
  p.max_cells = 100;
  EXPECT_THROW((void)scan_map(beams, p), std::invalid_argument);
  beams[3].end.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW((void)scan_map(beams, ScanMapParams{}), std::invalid_argument);
}

}  // namespace
}  // namespace incline::mapping
