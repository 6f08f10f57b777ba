// The ground as triangles through the cell centres, and the voxels it stands
// in for taken out of the tree.

#include <cmath>

#include <gtest/gtest.h>
#include <octomap/OcTree.h>
#include <Eigen/Geometry>

#include "incline/mapping/builtin_map.hpp"
#include "incline/mapping/ground_surface.hpp"

namespace incline::mapping {
namespace {

/// A w x h grid at 0.1 m from (0, 0), every cell free ground on the plane
/// z = 0.2 x + 0.1 y.
ElevationGrid sloped_grid(int w, int h) {
  ElevationGrid g;
  g.geometry.resolution_m = 0.1;
  g.geometry.width = w;
  g.geometry.height = h;
  g.elevation_m.resize(g.geometry.cells());
  g.occupancy.assign(g.geometry.cells(), kFree);
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      const Eigen::Vector2d xy = g.geometry.cell_centre(c, r);
      g.elevation_m[g.index(c, r)] = static_cast<float>(0.2 * xy.x() + 0.1 * xy.y());
    }
  }
  return g;
}

TEST(GroundSurface, TrianglesLieOnTheElevationAndFaceUp) {
  const ElevationGrid g = sloped_grid(6, 4);
  const TriangleMesh m = ground_surface(g);
  EXPECT_EQ(m.vertices.size(), 24U);
  EXPECT_EQ(m.triangles.size(), 2U * 5U * 3U);  // two per 2 x 2 block
  for (const Eigen::Vector3f& v : m.vertices) {
    EXPECT_NEAR(v.z(), 0.2F * v.x() + 0.1F * v.y(), 1e-6F);
  }
  for (const auto& t : m.triangles) {
    const Eigen::Vector3f n =
        (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]);
    EXPECT_GT(n.z(), 0.0F);  // counter-clockwise seen from above
  }
}

TEST(GroundSurface, FlatGroundMergesIntoRectangles) {
  ElevationGrid g = sloped_grid(6, 4);
  for (float& z : g.elevation_m) z = 0.25F;
  EXPECT_EQ(ground_surface(g).triangles.size(), 2U);  // one rectangle
  // Raise the column c = 5: squares c = 4 turn sloped, the rest stays one rectangle.
  for (int r = 0; r < 4; ++r) g.elevation_m[g.index(5, r)] = 0.35F;
  const TriangleMesh m = ground_surface(g);
  EXPECT_EQ(m.triangles.size(), 2U + 2U * 3U);
  double area = 0.0;
  for (const auto& t : m.triangles) {
    const Eigen::Vector3f a = m.vertices[t[0]];
    area +=
        0.5 * std::abs(static_cast<double>((m.vertices[t[1]] - a).cross(m.vertices[t[2]] - a).z()));
  }
  EXPECT_NEAR(area, 0.5 * 0.3, 1e-6);  // the plan view is covered once: 5 x 3 squares
}

TEST(GroundSurface, SkipsCellsThatAreNotGround) {
  ElevationGrid g = sloped_grid(3, 3);
  g.occupancy[g.index(1, 1)] = kOccupied;  // the middle: an obstacle
  const TriangleMesh m = ground_surface(g);
  EXPECT_EQ(m.vertices.size(), 8U);
  // Each of the four 2 x 2 blocks has three ground cells: one triangle each.
  EXPECT_EQ(m.triangles.size(), 4U);
  g.elevation_m[g.index(0, 0)] = std::nanf("");  // unknown
  EXPECT_EQ(ground_surface(g).triangles.size(), 3U);
}

TEST(GroundSurface, InteriorExcludesTheRim) {
  ElevationGrid g = sloped_grid(5, 5);
  g.occupancy[g.index(4, 2)] = kOccupied;
  const std::vector<bool> inside = interior_ground(g);
  EXPECT_TRUE(inside[g.index(2, 2)]);
  EXPECT_FALSE(inside[g.index(3, 2)]);  // beside the obstacle
  EXPECT_FALSE(inside[g.index(0, 2)]);  // the map's edge
  EXPECT_FALSE(inside[g.index(4, 2)]);
  EXPECT_TRUE(inside[g.index(2, 3)]);
}

TEST(GroundSurface, WithoutGroundKeepsWallsAndTheRim) {
  // A floor slab one voxel thick (top at z = 0) over 1 x 1 m, and a wall on it.
  octomap::OcTree tree(0.1);
  add_box(tree, {0.0, 0.0, -0.1}, {1.0, 1.0, 0.0});
  add_box(tree, {0.5, 0.0, 0.0}, {0.6, 1.0, 0.5});
  finish_tree(tree);
  ElevationGrid g = sloped_grid(10, 10);
  for (int r = 0; r < 10; ++r) {
    for (int c = 0; c < 10; ++c) g.elevation_m[g.index(c, r)] = -0.02F;
    g.occupancy[g.index(5, r)] = kOccupied;  // under the wall
  }
  const auto out = without_ground(tree, g);
  const auto occupied = [&](const octomap::OcTree& t, double x, double y, double z) {
    const octomap::OcTreeNode* n = t.search(x, y, z);
    return n != nullptr && t.isNodeOccupied(n);
  };
  EXPECT_TRUE(occupied(tree, 0.25, 0.45, -0.05));
  EXPECT_FALSE(occupied(*out, 0.25, 0.45, -0.05));  // interior floor: the surface's now
  EXPECT_TRUE(occupied(*out, 0.05, 0.45, -0.05));   // the map's rim
  EXPECT_TRUE(occupied(*out, 0.45, 0.45, -0.05));   // beside the wall
  EXPECT_TRUE(occupied(*out, 0.55, 0.45, -0.05));   // under the wall
  EXPECT_TRUE(occupied(*out, 0.55, 0.45, 0.25));    // the wall
  EXPECT_FALSE(occupied(*out, 0.85, 0.45, -0.05));
  // Nothing else changed: the tree lost exactly the interior floor voxels
  // (columns 1-3 and 7-8, rows 1-8: 40 of them).
  const auto voxels = [](const octomap::OcTree& t) {
    std::size_t n = 0;
    for (auto it = t.begin_leafs(); it != t.end_leafs(); ++it) {
      if (!t.isNodeOccupied(*it)) continue;
      const std::size_t side = std::size_t{1} << (t.getTreeDepth() - it.getDepth());
      n += side * side * side;
    }
    return n;
  };
  EXPECT_EQ(voxels(tree), 150U);
  EXPECT_EQ(voxels(*out), 110U);
}

TEST(GroundSurface, WithoutGroundToleratesAQuantisedElevation) {
  // Ground at z = 0.01 fills the voxel layer [0, 0.1]; the saved elevation
  // reads 0.99 cm low (an 8-bit PGM step), below that layer's bottom. A box
  // on the ground fills [0.1, 0.2] in the middle cells.
  octomap::OcTree tree(0.1);
  add_box(tree, {0.0, 0.0, 0.0}, {1.0, 1.0, 0.1});
  add_box(tree, {0.4, 0.4, 0.1}, {0.6, 0.6, 0.2});
  finish_tree(tree);
  ElevationGrid g = sloped_grid(10, 10);
  for (float& z : g.elevation_m) z = -0.0099F;
  const auto out = without_ground(tree, g);
  const auto occupied = [&](const octomap::OcTree& t, double x, double y, double z) {
    const octomap::OcTreeNode* n = t.search(x, y, z);
    return n != nullptr && t.isNodeOccupied(n);
  };
  EXPECT_FALSE(occupied(*out, 0.25, 0.25, 0.05));  // the ground layer, though it starts above
  EXPECT_TRUE(occupied(*out, 0.05, 0.25, 0.05));   // the rim keeps its voxels
  EXPECT_TRUE(occupied(*out, 0.45, 0.45, 0.15));   // the box, a voxel up, stays
  EXPECT_TRUE(occupied(*out, 0.55, 0.55, 0.15));
  // With the elevation exact the same voxels go: the tolerance takes no more.
  for (float& z : g.elevation_m) z = 0.01F;
  const auto exact = without_ground(tree, g);
  EXPECT_FALSE(occupied(*exact, 0.25, 0.25, 0.05));
  EXPECT_TRUE(occupied(*exact, 0.45, 0.45, 0.15));
}

}  // namespace
}  // namespace incline::mapping
