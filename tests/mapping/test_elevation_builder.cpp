// The elevation flood fill on worlds built in code, with answers by hand.

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include <gtest/gtest.h>
#include <octomap/OcTree.h>
#include <unistd.h>

#include "incline/mapping/elevation_builder.hpp"
#include "incline/mapping/map_compare.hpp"
#include "incline/mapping/octree_io.hpp"
#include "incline/mapping/point_source.hpp"
#include "test_maps.hpp"
#include "test_worlds.hpp"

namespace incline::mapping {

using raycast::add_box;
using raycast::finish_tree;
namespace {

using incline::testing::tree_with;

/// Ground at (x, y), or NaN.
float z_at(const ElevationGrid& g, double x, double y) {
  const GroundHeight h = g.ground_at(x, y);
  return h.status == GroundStatus::kOffMap ? std::numeric_limits<float>::quiet_NaN() : h.z_m;
}

TEST(ElevationBuilder, ClimbsARampToAPlatformAndStopsAtWalls) {
  const auto tree = tree_with([](octomap::OcTree& t) {
    add_box(t, {-5.0, -5.0, -0.2}, {5.0, 5.0, 0.0});  // floor, top at 0
    // A ramp rising 0.1 m every 0.5 m from x = 0 to 3, then a platform at 0.6.
    for (int i = 0; i < 6; ++i) {
      add_box(t, {0.5 * i, -1.0, 0.0}, {0.5 * i + 0.5, 1.0, 0.1 * (i + 1)});
    }
    add_box(t, {3.0, -1.0, 0.0}, {4.0, 1.0, 0.6});
    add_box(t, {-3.0, -5.0, 0.0}, {-2.8, 5.0, 2.0});  // a wall across the floor, no door
  });
  ElevationBuildParams params;  // seed at the origin
  params.seed_x_m = -1.0;
  const ElevationGrid g = build_elevation(*tree, params);
  EXPECT_NEAR(z_at(g, -1.0, 0.0), 0.0, 1e-6);
  EXPECT_NEAR(z_at(g, 3.5, 0.0), 0.6, 1e-6);  // up the ramp
  EXPECT_EQ(g.ground_at(3.5, 0.0).status, GroundStatus::kTraversable);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(z_at(g, 0.5 * i + 0.25, 0.0), 0.1 * (i + 1), 1e-6);
  // The platform's side is a 0.6 m step down to the floor beside it: that
  // floor is reached round the ramp's foot, and the platform edge is an
  // obstacle for nobody (its cells are platform ground).
  EXPECT_NEAR(z_at(g, 3.5, 2.0), 0.0, 1e-6);
  // The wall: its cells are obstacles at floor height; beyond it, unknown.
  EXPECT_EQ(g.ground_at(-2.9, 0.0).status, GroundStatus::kNotTraversable);
  EXPECT_NEAR(z_at(g, -2.9, 0.0), 0.0, 1e-6);
  EXPECT_TRUE(std::isnan(z_at(g, -4.0, 0.0)));
  EXPECT_EQ(g.occupancy[g.index(5, 50)], kUnknown);  // x = -4.45
}

// The rim of a raised platform and the floor along its foot are obstacles
// (a robot cannot drive off or onto it there), at their own elevations; the
// way up, where every step is within `step_m`, stays free.
TEST(ElevationBuilder, DropOffsAreObstaclesAndRampsAreNot) {
  const auto tree = tree_with([](octomap::OcTree& t) {
    add_box(t, {-4.0, -4.0, -0.2}, {4.0, 4.0, 0.0});
    for (int i = 0; i < 4; ++i) {  // 0.1 m every 0.3 m up to a 0.4 m platform
      add_box(t, {0.3 * i, -1.0, 0.0}, {0.3 * i + 0.3, 1.0, 0.1 * (i + 1)});
    }
    add_box(t, {1.2, -1.0, 0.0}, {3.0, 1.0, 0.4});
  });
  ElevationBuildParams params;
  params.seed_x_m = -2.0;
  const ElevationGrid g = build_elevation(*tree, params);
  EXPECT_EQ(g.ground_at(2.0, 0.0).status, GroundStatus::kTraversable);      // the platform
  EXPECT_EQ(g.ground_at(0.45, 0.0).status, GroundStatus::kTraversable);     // the ramp
  EXPECT_EQ(g.ground_at(-0.5, 0.0).status, GroundStatus::kTraversable);     // its foot
  EXPECT_EQ(g.ground_at(2.0, 0.95).status, GroundStatus::kNotTraversable);  // rim, on top
  EXPECT_NEAR(z_at(g, 2.0, 0.95), 0.4, 1e-6);
  EXPECT_EQ(g.ground_at(2.0, 1.05).status, GroundStatus::kNotTraversable);  // foot, beside
  EXPECT_NEAR(z_at(g, 2.0, 1.05), 0.0, 1e-6);
  EXPECT_EQ(g.ground_at(3.05, 0.0).status, GroundStatus::kNotTraversable);  // the far end
  EXPECT_EQ(g.ground_at(2.0, 1.25).status, GroundStatus::kTraversable);     // a cell further out
  params.mark_drop_offs = false;
  const ElevationGrid open = build_elevation(*tree, params);
  EXPECT_EQ(open.ground_at(2.0, 0.95).status, GroundStatus::kTraversable);
  EXPECT_EQ(open.ground_at(2.0, 1.05).status, GroundStatus::kTraversable);
}

TEST(ElevationBuilder, ObstaclesMarkOccupancyWithoutChangingElevation) {
  const auto tree = tree_with([](octomap::OcTree& t) {
    add_box(t, {-3.0, -3.0, -0.2}, {3.0, 3.0, 0.0});
    add_box(t, {1.0, 1.0, 0.7}, {2.0, 2.0, 0.8});      // a table top (no legs)
    add_box(t, {-2.0, -2.0, 1.5}, {-1.0, -1.0, 1.6});  // a shelf above robot height
  });
  const ElevationGrid g = build_elevation(*tree, {});
  EXPECT_EQ(g.ground_at(1.5, 1.5).status, GroundStatus::kNotTraversable);
  EXPECT_NEAR(z_at(g, 1.5, 1.5), 0.0, 1e-6);
  EXPECT_EQ(g.ground_at(-1.5, -1.5).status, GroundStatus::kTraversable);  // passes under
  EXPECT_NEAR(z_at(g, -1.5, -1.5), 0.0, 1e-6);
}

TEST(ElevationBuilder, FindsTheFloorUnderARoofAndPicksLevelsBySeedZ) {
  const auto tree = tree_with([](octomap::OcTree& t) {
    add_box(t, {-4.0, -4.0, -0.2}, {4.0, 4.0, 0.0});  // ground floor
    add_box(t, {-2.0, -2.0, 2.8}, {2.0, 2.0, 3.0});   // a deck (or roof), top at 3.0
  });
  ElevationBuildParams low;
  const ElevationGrid ground = build_elevation(*tree, low);
  EXPECT_NEAR(z_at(ground, 0.0, 0.0), 0.0, 1e-6);  // under the deck, not on it
  EXPECT_EQ(ground.ground_at(0.0, 0.0).status, GroundStatus::kTraversable);
  EXPECT_NEAR(z_at(ground, 3.5, 3.5), 0.0, 1e-6);
  ElevationBuildParams high;
  high.seed_z_m = 3.5;
  const ElevationGrid deck = build_elevation(*tree, high);
  EXPECT_NEAR(z_at(deck, 0.0, 0.0), 3.0, 1e-6);
  EXPECT_NEAR(z_at(deck, 1.9, -1.9), 3.0, 1e-6);
  EXPECT_TRUE(std::isnan(z_at(deck, 3.5, 3.5)));  // a 3 m drop is not a step
}

// Several levels at one (x, y): the floor under the bridge and its deck are
// both kept, each traversable, each where a robot at its height finds it;
// with `multi_level` off the deck is cut where it crosses the floor the fill
// reached first (the old single-level grid).
TEST(ElevationBuilder, KeepsTheDeckOverTheRoadAndTheRoadUnderIt) {
  const testing::BridgeWorld world = testing::make_bridge_world(0.1);
  ElevationBuildParams p;
  p.seed_x_m = 0.0;
  p.seed_y_m = -5.0;
  const ElevationGrid g = build_elevation(*world.tree, p);
  ASSERT_FALSE(g.more_levels.empty());
  const std::vector<GroundHeight> levels = g.levels_at(0.05, 0.05);
  ASSERT_EQ(levels.size(), 2U);
  EXPECT_NEAR(levels[0].z_m, 0.0, 1e-6);
  EXPECT_NEAR(levels[1].z_m, 2.0, 1e-6);
  EXPECT_EQ(levels[0].status, GroundStatus::kTraversable);
  EXPECT_EQ(levels[1].status, GroundStatus::kTraversable);
  EXPECT_NEAR(g.ground_near(0.05, 0.05, 1.7).z_m, 2.0, 1e-6);
  EXPECT_NEAR(g.ground_near(0.05, 0.05, 0.3).z_m, 0.0, 1e-6);
  // The ramp's upper part over the floor: both; its lower part, too low
  // to pass under, the ramp.
  EXPECT_EQ(g.levels_at(5.05, 0.05).size(), 2U);
  for (const double x : {9.55, 7.05, 5.05, 3.55}) {
    const double top = testing::BridgeWorld::bridge_top(x, 0.1);
    const GroundHeight ramp = g.ground_near(x, 0.05, top);
    EXPECT_EQ(ramp.status, GroundStatus::kTraversable) << x;
    EXPECT_NEAR(ramp.z_m, top, 1e-5) << x;
  }
  // The deck's side over the road is a drop: an obstacle on that level,
  // the road under it free.
  const GroundHeight side = g.ground_near(0.05, 1.45, 2.0);
  EXPECT_NEAR(side.z_m, 2.0, 0.05);
  EXPECT_EQ(side.status, GroundStatus::kNotTraversable);
  EXPECT_EQ(g.ground_near(0.05, 1.45, 0.0).status, GroundStatus::kTraversable);
  // Interpolated along the ramp on the ramp's level, not the floor's.
  const GroundHeight on_ramp = g.surface_near(5.0, 0.0, 1.5);
  EXPECT_EQ(on_ramp.status, GroundStatus::kTraversable);
  EXPECT_NEAR(on_ramp.z_m, 1.5, 0.1);
  EXPECT_NEAR(g.surface_near(5.0, 0.0, 0.1).z_m, 0.0, 1e-6);

  ElevationBuildParams single = p;
  single.multi_level = false;
  const ElevationGrid one = build_elevation(*world.tree, single);
  EXPECT_TRUE(one.more_levels.empty());
  EXPECT_EQ(one.levels_at(0.05, 0.05).size(), 1U);
  EXPECT_NEAR(one.ground_near(0.05, 0.05, 2.0).z_m, 0.0, 1e-6);  // the deck is gone
}

TEST(ElevationBuilder, WorksForAMapFarFromTheOrigin) {
  const auto tree = tree_with([](octomap::OcTree& t) {
    add_box(t, {200.0, -80.0, 9.8}, {204.0, -77.0, 10.0});
  });
  ElevationBuildParams params;
  params.seed_x_m = 201.0;
  params.seed_y_m = -78.0;
  const ElevationGrid g = build_elevation(*tree, params);
  EXPECT_NEAR(g.geometry.origin_x_m, 200.0, 1e-9);
  EXPECT_NEAR(g.geometry.origin_y_m, -80.0, 1e-9);
  EXPECT_EQ(g.geometry.width, 40);
  EXPECT_NEAR(z_at(g, 203.9, -77.1), 10.0, 1e-5);
}

TEST(ElevationBuilder, BridgesOneCellHolesButNotWiderOnes) {
  const auto tree = tree_with([](octomap::OcTree& t) {
    add_box(t, {0.0, 0.0, -0.1}, {1.0, 1.0, 0.0});
    add_box(t, {1.1, 0.0, -0.1}, {2.0, 1.0, 0.0});  // after a one-cell hole at x 1.0..1.1
    add_box(t, {2.3, 0.0, -0.1}, {3.0, 1.0, 0.0});  // after a three-cell hole
  });
  ElevationBuildParams params;
  params.seed_x_m = 0.5;
  params.seed_y_m = 0.5;
  const ElevationGrid bridged = build_elevation(*tree, params);
  EXPECT_EQ(bridged.ground_at(1.05, 0.5).status, GroundStatus::kTraversable);
  EXPECT_EQ(bridged.ground_at(1.5, 0.5).status, GroundStatus::kTraversable);
  EXPECT_NE(bridged.ground_at(2.5, 0.5).status, GroundStatus::kTraversable);
  params.bridge_gaps = false;
  const ElevationGrid strict = build_elevation(*tree, params);
  EXPECT_NE(strict.ground_at(1.5, 0.5).status, GroundStatus::kTraversable);
}

TEST(ElevationBuilder, BadSeedsAreErrors) {
  const auto tree = tree_with([](octomap::OcTree& t) {
    add_box(t, {-2.0, -2.0, -0.2}, {2.0, 2.0, 0.0});
    add_box(t, {0.5, 0.5, 0.0}, {1.0, 1.0, 2.0});  // a pillar
  });
  ElevationBuildParams off;
  off.seed_x_m = 10.0;
  EXPECT_THROW((void)build_elevation(*tree, off), std::invalid_argument);
  try {
    (void)build_elevation(*tree, off);
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("seed (10"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("off the map"), std::string::npos);
  }
  ElevationBuildParams in_pillar;
  in_pillar.seed_x_m = 0.75;
  in_pillar.seed_y_m = 0.75;
  in_pillar.seed_z_m = 0.5;  // standing on the floor, inside the pillar
  EXPECT_THROW((void)build_elevation(*tree, in_pillar), std::invalid_argument);
  ElevationBuildParams bad;
  bad.step_m = -1.0;
  EXPECT_THROW((void)build_elevation(*tree, bad), std::invalid_argument);
}

TEST(OctreeFromPoints, VoxelisesFinitePointsAndRejectsEmptyClouds) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<Eigen::Vector3f> points{
      {0.05F, 0.05F, 0.05F}, {0.07F, 0.02F, 0.09F}, {1.23F, -0.4F, 2.0F}, {nan, 0.0F, 0.0F}};
  const auto tree = octree_from_points(points, 0.1);
  std::size_t occupied = 0;
  for (auto it = tree->begin_leafs(); it != tree->end_leafs(); ++it) {
    occupied += tree->isNodeOccupied(*it) ? 1 : 0;
  }
  EXPECT_EQ(occupied, 2U);
  const std::vector<Eigen::Vector3f> none;
  EXPECT_THROW((void)octree_from_points(none, 0.1), std::invalid_argument);
  const std::vector<Eigen::Vector3f> all_nan{{nan, nan, nan}};
  EXPECT_THROW((void)octree_from_points(all_nan, 0.1), std::invalid_argument);
}

}  // namespace
}  // namespace incline::mapping

namespace incline::mapping {
namespace {

namespace fs = std::filesystem;

// A plane z = 0.2 x + 0.1 y: a cell's highest point is 0.015 m above its
// centre (half of 0.02 + 0.01 m of rise); the grid holds the centre's height.
TEST(VoxelTops, SlopedGroundStandsAtTheCellCentres) {
  TriangleMesh plane;
  const auto at = [](float x, float y) { return Eigen::Vector3f(x, y, 0.2F * x + 0.1F * y); };
  plane.add_quad(at(-3, -3), at(3, -3), at(3, 3), at(-3, 3));
  const OccupiedVoxels voxels = voxelise_triangles(plane, 0.1);
  ElevationBuildParams params;
  const ElevationGrid centred = build_elevation(voxels, params);
  params.centre_heights = false;
  const ElevationGrid highest = build_elevation(voxels, params);
  int checked = 0;
  for (int r = 5; r + 5 < centred.geometry.height; ++r) {
    for (int c = 5; c + 5 < centred.geometry.width; ++c) {
      const Eigen::Vector2d xy = centred.geometry.cell_centre(c, r);
      const double truth = 0.2 * xy.x() + 0.1 * xy.y();
      ASSERT_EQ(centred.occupancy[centred.index(c, r)], kFree);
      EXPECT_NEAR(centred.elevation_m[centred.index(c, r)], truth, 1e-3) << c << " " << r;
      EXPECT_NEAR(highest.elevation_m[highest.index(c, r)], truth + 0.015, 1e-3) << c << " " << r;
      ++checked;
    }
  }
  EXPECT_GT(checked, 2000);
}

TEST(VoxelTops, PlaceTheGroundInsideItsTopVoxel) {
  // A floor sampled at z = 0.03: voxel top is 0.1, the surface 0.03.
  std::vector<Eigen::Vector3f> points;
  for (float x = -1.0F; x < 1.0F; x += 0.03F) {
    for (float y = -1.0F; y < 1.0F; y += 0.03F) points.emplace_back(x, y, 0.03F);
  }
  const auto tree = octree_from_points(points, 0.1);
  const ElevationGrid coarse = build_elevation(*tree, {});
  const ElevationGrid fine = build_elevation(voxelise_points(points, 0.1), {});
  EXPECT_NEAR(coarse.ground_at(0.25, 0.25).z_m, 0.1, 1e-6);
  EXPECT_NEAR(fine.ground_at(0.25, 0.25).z_m, 0.03, 1e-6);
}

TEST(MeshSampling, ObjFloorAndBlockBecomeAMap) {
  const fs::path dir = fs::temp_directory_path() / ("incline_mesh_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  // A 4 x 4 m floor at z = 0 and a 1 m cube standing on it at (1..2, 1..2).
  std::ofstream(dir / "world.obj")
      << "v -2 -2 0\nv 2 -2 0\nv 2 2 0\nv -2 2 0\n"
         "v 1 1 0\nv 2 1 0\nv 2 2 0\nv 1 2 0\n"
         "v 1 1 1\nv 2 1 1\nv 2 2 1\nv 1 2 1\n"
         "f 1 2 3 4\n"
         "f 5 6 10 9\nf 6 7 11 10\nf 7 8 12 11\nf 8 5 9 12\nf 9 10 11 12\n";
  const OccupiedVoxels voxels = voxelise_file(dir / "world.obj", 0.1);
  // A point on a voxel boundary is in the voxel above it, so the closed
  // 4 m floor covers 41 x 41 columns and the 1 m cube's faces the shell of
  // 11 x 11 x 11 voxels: its top 11 x 11 one layer up (z = 1 is that
  // layer's floor), its sides 40 columns round in the 9 layers between the
  // floor's and the top's.
  EXPECT_EQ(voxels.size(), 41U * 41U + 11U * 11U + 40U * 9U);
  for (const float top : voxels.surface_z_m) {
    ASSERT_GE(top, -1e-4F);
    ASSERT_LE(top, 1.0F + 1e-4F);
  }
  ElevationBuildParams params;
  params.seed_x_m = -1.0;
  params.seed_y_m = -1.0;
  const ElevationGrid g = build_elevation(voxels, params);
  EXPECT_EQ(g.ground_at(-1.0, 0.5).status, GroundStatus::kTraversable);
  EXPECT_NEAR(g.ground_at(-1.0, 0.5).z_m, 0.0, 1e-4);
  EXPECT_EQ(g.ground_at(1.05, 1.5).status, GroundStatus::kNotTraversable);  // the cube's side
  EXPECT_THROW((void)voxelise_file(dir / "absent.obj", 0.1), MapError);
  std::ofstream(dir / "junk.stl") << "this is not a mesh";
  EXPECT_THROW((void)voxelise_file(dir / "junk.stl", 0.1), MapError);
  EXPECT_THROW((void)voxelise_file(dir / "cloud.xyz", 0.1), MapError);
  fs::remove_all(dir);
}

TEST(PointClouds, PcdLoadsAndBadCloudsAreErrors) {
  const fs::path dir = fs::temp_directory_path() / ("incline_pcd_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  auto pcd = [&](const std::string& name, const std::string& points, int n) {
    std::ofstream(dir / name) << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
                                 "COUNT 1 1 1\nWIDTH "
                              << n << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << n
                              << "\nDATA ascii\n"
                              << points;
    return dir / name;
  };
  std::string floor;
  int n = 0;
  for (int i = 0; i < 20; ++i) {
    for (int j = 0; j < 20; ++j, ++n)
      floor += std::to_string(0.1 * i + 0.05) + " " + std::to_string(0.1 * j + 0.05) + " 0.02\n";
  }
  const OccupiedVoxels voxels = voxelise_file(pcd("floor.pcd", floor, n), 0.1);
  ASSERT_EQ(voxels.size(), 400U);  // one point per voxel
  ElevationBuildParams params;
  params.seed_x_m = 1.0;
  params.seed_y_m = 1.0;
  const ElevationGrid g = build_elevation(voxels, params);
  EXPECT_NEAR(g.ground_at(0.55, 1.85).z_m, 0.02, 1e-5);
  EXPECT_EQ(g.ground_at(0.55, 1.85).status, GroundStatus::kTraversable);
  try {
    (void)voxelise_file(pcd("nan.pcd", "nan nan nan\nnan nan nan\n", 2), 0.1);
    ADD_FAILURE() << "expected an error";
  } catch (const MapError& e) {
    EXPECT_NE(std::string(e.what()).find("no finite points"), std::string::npos);
  }
  EXPECT_THROW((void)voxelise_file(pcd("short.pcd", "1 2 3\n", 5), 0.1), MapError);
  std::ofstream(dir / "cut.pcd")
      << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
         "WIDTH 1000\nHEIGHT 1\nPOINTS 1000\nDATA binary\nabcdefgh";
  EXPECT_THROW((void)voxelise_file(dir / "cut.pcd", 0.1), MapError);
  std::ofstream(dir / "junk.pcd") << "hello";  // PCL's own reader crashes on this one
  EXPECT_THROW((void)voxelise_file(dir / "junk.pcd", 0.1), MapError);
  EXPECT_THROW((void)voxelise_file(dir / "absent.pcd", 0.1), MapError);
  fs::remove_all(dir);
}

// Headers that lie about their size fail at once with a message, before
// PCL sizes a buffer by them (they took 11.7 GB / 58 s and 7.1 GB / 23 s),
// and an empty cloud never reaches PCL (undefined behaviour there).
TEST(PointClouds, AHeaderThatLiesAboutItsSizeIsAnErrorBeforeAnyBuffer) {
  const fs::path dir =
      fs::temp_directory_path() / ("incline_pcd_lie_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const auto header = [](std::uint64_t n, const char* data) {
    return "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " +
           std::to_string(n) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(n) +
           "\nDATA " + data + "\n";
  };
  const auto message = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name, std::ios::binary) << text;
    try {
      (void)voxelise_file(dir / name, 0.1);
    } catch (const MapError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  std::string e = message("empty.pcd", header(0, "ascii"));
  EXPECT_NE(e.find("empty.pcd: the PCD holds no points"), std::string::npos) << e;
  e = message("ascii.pcd", header(1000000000, "ascii") + "1 2 3\n");
  EXPECT_NE(e.find("ascii.pcd: the header says 1000000000 points, but the file's 6 bytes"),
            std::string::npos)
      << e;
  // binary_compressed: 10 bytes said to unpack to 300 M points.
  std::string body(8, '\0');
  const std::uint32_t sizes[2] = {10U, 300000000U * 12U};
  std::memcpy(body.data(), sizes, sizeof sizes);
  e = message("lzf.pcd", header(300000000, "binary_compressed") + body + std::string(10, 'x'));
  EXPECT_NE(e.find("lzf.pcd: the header says 300000000 points, but 10 compressed bytes"),
            std::string::npos)
      << e;
  e = message("cut_lzf.pcd", header(10, "binary_compressed") + body);  // says 10 bytes, has 0
  EXPECT_NE(e.find("the body says 10 compressed bytes and the file holds 0"), std::string::npos)
      << e;
  // A header key among the ascii rows, which PCL reads as one: 2.4 GB
  // asked for by 168 bytes, and std::length_error out of PCL (fuzz_cloud_file).
  e = message("key_row.pcd", header(3, "ascii") + "POINTS 200000000\n1 2 3\n1 2 3\n");
  EXPECT_NE(e.find("key_row.pcd: row 1 of the ascii data starts with 'POINTS', a header key"),
            std::string::npos)
      << e;
  e = message("key_prefix.pcd", header(2, "ascii") + "1 2 3\nPOINTS993 -8.38 -0.09\n");
  EXPECT_NE(e.find("key_prefix.pcd: row 2 of the ascii data starts with 'POINTS993'"),
            std::string::npos)
      << e;
  // A truthful small cloud still loads.
  std::ofstream(dir / "two.pcd") << header(2, "ascii") << "0.05 0.05 0.05\n1.05 0.05 0.05\n";
  EXPECT_EQ(voxelise_file(dir / "two.pcd", 0.1).size(), 2U);
  fs::remove_all(dir);
}

// The paper's world, built at 0.1 m from the origin, against the paper's own
// map. Occupied-cell F1 over the whole map stays below the 0.8 bar because the
// paper's map draws what its mesh lacks: 1-3 cell lines along the map's own
// borders, three trees and a patch (bench/reports/2026-12-13-maps-vs-paper/).
// Ramp sides and ledges both maps mark (`mark_drop_offs`).
// Leaving the 3-cell border frame out, the bar holds.
TEST(PaperWorld, BuildsCloseToThePapersMap) {
  const fs::path dae = fs::path(INCLINE_SHARED_DATA_DIR) / "worlds/simple_uneven_house.dae";
  const fs::path yaml = fs::path(INCLINE_SHARED_DATA_DIR) / "maps/simple_uneven_house.yaml";
  if (!fs::exists(dae) || !fs::exists(yaml)) GTEST_SKIP() << "shared data absent: " << dae;
  const ElevationGrid built = build_elevation(voxelise_file(dae, 0.1), {});
  MapLoadOptions no_octomap;
  no_octomap.octomap = false;
  const ElevationGrid reference = load_map(yaml, no_octomap).grid;
  const MapComparison c = compare_maps(built, reference);
  EXPECT_LE(c.elevation_diff_median_m, 0.06);
  EXPECT_LE(c.elevation_diff_p95_m, 0.15);
  EXPECT_GE(c.traversable_iou, 0.90);
  EXPECT_GE(c.occupied_precision, 0.95);
  EXPECT_GE(c.occupied_f1, 0.75);  // measured 0.765 (see above)
  CompareOptions frame;
  frame.reference_border_cells = 3;
  const MapComparison inner = compare_maps(built, reference, frame);
  EXPECT_GE(inner.occupied_f1, 0.85);  // measured 0.887
  EXPECT_GE(inner.occupied_precision, 0.95);
}

// The border frame leaves out exactly the cells near the reference's edge.
TEST(CompareMaps, BorderFrameLeavesOutTheEdgeCells) {
  ElevationGrid ref;
  ref.geometry.resolution_m = 1.0;
  ref.geometry.width = ref.geometry.height = 10;
  ref.elevation_m.assign(100, 0.0F);
  ref.occupancy.assign(100, kFree);
  ElevationGrid built = ref;
  for (int k = 0; k < 10; ++k) {  // a frame only the reference draws
    ref.occupancy[ref.index(k, 0)] = ref.occupancy[ref.index(0, k)] = kOccupied;
  }
  ref.occupancy[ref.index(5, 5)] = built.occupancy[built.index(5, 6)] = kOccupied;  // a match
  built.occupancy[built.index(8, 8)] = kOccupied;  // only in built, inside
  const MapComparison all = compare_maps(built, ref);
  EXPECT_NEAR(all.occupied_recall, 1.0 / 20.0, 1e-9);
  EXPECT_NEAR(all.occupied_precision, 0.5, 1e-9);
  CompareOptions frame;
  frame.reference_border_cells = 1;
  const MapComparison inner = compare_maps(built, ref, frame);
  EXPECT_NEAR(inner.occupied_recall, 1.0, 1e-9);
  EXPECT_NEAR(inner.occupied_precision, 0.5, 1e-9);
  EXPECT_NEAR(inner.occupied_f1, 2.0 / 3.0, 1e-9);
}

}  // namespace
}  // namespace incline::mapping
