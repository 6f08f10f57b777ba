// core's terrain settling (core/terrain.hpp) on the map's ElevationGrid: the
// grid lookups the filter runs on, any origin, interpolated or not.

#include "incline/core/terrain.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include <gtest/gtest.h>

#include "incline/mapping/map.hpp"

namespace incline {
namespace {

/// A plane z = a x + b y + c on a grid whose origin is far from (0, 0).
mapping::ElevationGrid plane(double a, double b, double c) {
  mapping::ElevationGrid g;
  g.geometry.resolution_m = 0.05;
  g.geometry.origin_x_m = 103.0;
  g.geometry.origin_y_m = -57.0;
  g.geometry.width = 200;
  g.geometry.height = 160;
  g.elevation_m.resize(g.geometry.cells());
  g.occupancy.assign(g.geometry.cells(), mapping::kFree);
  for (int row = 0; row < g.geometry.height; ++row) {
    for (int col = 0; col < g.geometry.width; ++col) {
      const Eigen::Vector2d p = g.geometry.cell_centre(col, row);
      g.elevation_m[g.index(col, row)] = static_cast<float>(a * p.x() + b * p.y() + c);
    }
  }
  return g;
}

// Upstream adds the grid's position to (x, y) before the lookup, which is
// right only for maps centred on (0, 0) (reference/mh_amcl_upstream.md, B7).
TEST(Terrain, ZFromAGridWhoseOriginIsNotCentred) {
  const mapping::ElevationGrid g = plane(0.0, 0.0, 0.0);
  mapping::ElevationGrid steps = g;
  for (int row = 0; row < g.geometry.height; ++row) {
    for (int col = 0; col < g.geometry.width; ++col) {
      steps.elevation_m[steps.index(col, row)] = static_cast<float>(0.01 * col + 1.0 * row);
    }
  }
  const Pose3 p =
      Pose3::from_xyz_rpy(103.0 + 0.05 * 37 + 0.02, -57.0 + 0.05 * 12 + 0.03, 9.0, 0, 0, 0.4);
  TerrainParams nearest;
  nearest.interpolate = false;
  const Pose3 s = settle_on_terrain(p, steps, nearest, std::nullopt);
  EXPECT_NEAR(s.z(), 0.01 * 37 + 12.0, 1e-5);
  EXPECT_NEAR(s.x(), p.x(), 1e-12);
  EXPECT_NEAR(s.yaw(), 0.4, 1e-12);
}

TEST(Terrain, InterpolatedZFollowsTheSlopeBetweenCells) {
  // Nearest cell: z steps once per cell; interpolated: on the plane anywhere.
  const mapping::ElevationGrid g = plane(0.2, -0.1, 1.0);
  TerrainParams interpolate;
  interpolate.interpolate = true;
  TerrainParams nearest;
  nearest.interpolate = false;
  double worst_nearest = 0.0;
  for (int i = 0; i < 20; ++i) {
    const double x = 104.0 + 0.0137 * i;
    const double y = -55.0 + 0.0071 * i;
    const double want = 0.2 * x - 0.1 * y + 1.0;
    const Pose3 p = Pose3::from_xyz_rpy(x, y, 0, 0, 0, 0.2);
    EXPECT_NEAR(settle_on_terrain(p, g, interpolate, std::nullopt).z(), want, 1e-5);
    worst_nearest = std::max(worst_nearest,
                             std::abs(settle_on_terrain(p, g, nearest, std::nullopt).z() - want));
  }
  EXPECT_GT(worst_nearest, 0.004);  // 0.2 x 0.025 m at the most
}

TEST(Terrain, RollPitchFromTheSlope) {
  // 10 % up along +x: heading +x pitches nose-up (negative pitch in ROS),
  // heading +y rolls right side down (negative roll, the left side is lower).
  const mapping::ElevationGrid g = plane(0.1, 0.0, 2.0);
  const double x = 106.0;
  const double y = -54.0;
  const Pose3 fwd = settle_on_terrain(Pose3::from_xyz_rpy(x, y, 0, 0, 0, 0), g, {}, std::nullopt);
  EXPECT_NEAR(fwd.z(), 0.1 * x + 2.0, 0.01);
  EXPECT_NEAR(fwd.rpy().pitch_rad, -std::atan(0.1), 1e-4);
  EXPECT_NEAR(fwd.rpy().roll_rad, 0.0, 1e-4);
  const Pose3 side = settle_on_terrain(Pose3::from_xyz_rpy(x, y, 0, 0, 0, std::numbers::pi / 2), g,
                                       {}, std::nullopt);
  EXPECT_NEAR(side.rpy().roll_rad, -std::asin(0.1 / std::sqrt(1.01)), 1e-4);
  EXPECT_NEAR(side.rpy().pitch_rad, 0.0, 1e-4);
  // The body z axis is the plane's normal whatever the heading.
  for (const double yaw : {0.3, 1.9, -2.5}) {
    const Pose3 p = settle_on_terrain(Pose3::from_xyz_rpy(x, y, 0, 0, 0, yaw), g, {}, std::nullopt);
    const Eigen::Vector3d up = p.rotation() * Eigen::Vector3d::UnitZ();
    EXPECT_TRUE(up.isApprox(Eigen::Vector3d(-0.1, 0, 1).normalized(), 1e-4)) << yaw;
    EXPECT_NEAR(p.yaw(), yaw, 1e-9);
  }
}

TEST(Terrain, InclinationInputWinsOverTheSlope) {
  const mapping::ElevationGrid g = plane(0.1, 0.0, 0.0);
  const Pose3 p =
      settle_on_terrain(Pose3::from_xyz_rpy(106, -54, 0, 0, 0, 0), g, {}, Rpy{0.02, -0.03, 0.0});
  EXPECT_NEAR(p.rpy().roll_rad, 0.02, 1e-9);
  EXPECT_NEAR(p.rpy().pitch_rad, -0.03, 1e-9);
}

TEST(Terrain, OffTheMapKeepsThePose) {
  const mapping::ElevationGrid g = plane(0.1, 0.0, 0.0);
  const Pose3 p = Pose3::from_xyz_rpy(0, 0, 1.5, 0.01, 0.02, 0.3);
  const Pose3 s = settle_on_terrain(p, g, {}, std::nullopt);
  EXPECT_TRUE(s.matrix().isApprox(p.matrix(), 1e-12));
}

// What the slope term (LocalizerParams::slope_sigma_rad) compares with the
// inclination: the map's attitude at a heading, the same as settling gives;
// nothing where there is no slope to read.
TEST(Terrain, AttitudeFromTheMapIsTheSettledOneOrNothing) {
  mapping::ElevationGrid g = plane(0.1, 0.05, 1.0);
  for (const double yaw : {0.0, 0.7, -2.2}) {
    const std::optional<Rpy> a = attitude_from_map(g, 106.0, -54.0, yaw, {});
    ASSERT_TRUE(a.has_value()) << yaw;
    const Pose3 settled =
        settle_on_terrain(Pose3::from_xyz_rpy(106.0, -54.0, 0, 0, 0, yaw), g, {}, std::nullopt);
    EXPECT_NEAR(a->roll_rad, settled.rpy().roll_rad, 1e-9) << yaw;
    EXPECT_NEAR(a->pitch_rad, settled.rpy().pitch_rad, 1e-9) << yaw;
  }
  EXPECT_FALSE(attitude_from_map(g, 0.0, 0.0, 0.0, {}).has_value());  // off the map
  // A cell whose x neighbours (0.25 m either way) are both walls: no x slope.
  const auto col = static_cast<int>((106.0 - g.geometry.origin_x_m) / g.geometry.resolution_m);
  const auto row = static_cast<int>((-54.0 - g.geometry.origin_y_m) / g.geometry.resolution_m);
  for (const int dc : {-5, 5}) g.occupancy[g.index(col + dc, row)] = mapping::kOccupied;
  EXPECT_FALSE(attitude_from_map(g, 106.0 + 0.025, -54.0 + 0.025, 0.0, {}).has_value());
  EXPECT_TRUE(attitude_from_map(g, 106.0 + 0.025, -54.0 + 0.125, 0.0, {}).has_value());
}

TEST(Terrain, PlanarModeFlattens) {
  const mapping::ElevationGrid g = plane(0.1, 0.0, 0.0);
  TerrainParams planar;
  planar.planar = true;
  const Pose3 s = settle_on_terrain(Pose3::from_xyz_rpy(106, -54, 0.25, 0.1, 0.1, 0.3), g, planar,
                                    std::nullopt);
  EXPECT_NEAR(s.z(), 0.25, 1e-12);
  EXPECT_NEAR(s.rpy().roll_rad, 0.0, 1e-12);
  EXPECT_NEAR(s.rpy().pitch_rad, 0.0, 1e-12);
}

}  // namespace
}  // namespace incline
