// The elevation flood fill on worlds built in code, with answers by hand.

#include <cmath>
#include <limits>

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include "incline/mapping/elevation_builder.hpp"
#include "test_maps.hpp"

namespace incline::mapping {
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
