// The ground as triangles through the cell centres, and the voxels it stands
// in for taken out of the tree.

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>
#include <octomap/OcTree.h>
#include <Eigen/Geometry>

#include "incline/mapping/ground_surface.hpp"
#include "incline/raycast/octree_boxes.hpp"

namespace incline::mapping {

using raycast::add_box;
using raycast::finish_tree;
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
  EXPECT_EQ(m.triangles.size(), 2U * 5U * 3U);  // two per 2 x 2 block
  // A plane: either cut gives it, so the caster gets it as one grid patch.
  const raycast::Surface s = terrain_surface(g);
  EXPECT_TRUE(s.triangles.triangles.empty());
  ASSERT_EQ(s.patches.size(), 1U);
  EXPECT_EQ(s.patches[0].width, 6U);
  EXPECT_EQ(s.patches[0].height, 4U);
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
  // Each of the four 2 x 2 blocks has three ground cells: one triangle each.
  EXPECT_EQ(m.triangles.size(), 4U);
  g.elevation_m[g.index(0, 0)] = std::nanf("");  // unknown
  EXPECT_EQ(ground_surface(g).triangles.size(), 3U);
}

TEST(GroundSurface, TwistedSquaresAreTrianglesCutAlongTheFlatterDiagonal) {
  ElevationGrid g = sloped_grid(4, 3);
  for (float& z : g.elevation_m) z = 0.0F;
  // Square (1, 0): a at (1, 0) and e at (2, 1) level at 0, b at 0.2 and d
  // at 0.3: a-e is flatter and the cuts differ, so it is two triangles cut
  // along a-e; so is square (0, 1) (a, e at 0, b at 0.3). Square (2, 1) is
  // flat: a merged rectangle. Squares (0, 0), (2, 0), (1, 1) rise along
  // a-e: cut along b-d, grid patches.
  g.elevation_m[g.index(2, 0)] = 0.2F;
  g.elevation_m[g.index(1, 1)] = 0.3F;
  const raycast::Surface s = terrain_surface(g);
  std::size_t patch_squares = 0;
  for (const auto& p : s.patches) patch_squares += (p.width - 1U) * (p.height - 1U);
  EXPECT_EQ(patch_squares, 3U);
  EXPECT_EQ(s.triangles.triangles.size(), 2U + 2U + 2U);
  const TriangleMesh m = ground_surface(g);
  EXPECT_EQ(m.triangles.size(), 2U * 6U);
  // The a-e cut: the middle of square (1, 0) is at a and e's height.
  const Eigen::Vector2d mid = g.geometry.cell_centre(1, 0) + Eigen::Vector2d(0.05, 0.05);
  EXPECT_NEAR(g.surface_at(mid.x(), mid.y()).z_m, 0.0F, 1e-6F);
}

/// The height of `mesh` at (x, y): the triangle whose plan view holds the
/// point; NaN where none does.
double mesh_height(const TriangleMesh& mesh, double x, double y) {
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[t[1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[t[2]].cast<double>();
    const double det = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
    const double l1 = ((x - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (y - a.y())) / det;
    const double l2 = ((b.x() - a.x()) * (y - a.y()) - (x - a.x()) * (b.y() - a.y())) / det;
    constexpr double kEps = 1e-9;
    if (l1 >= -kEps && l2 >= -kEps && l1 + l2 <= 1.0 + kEps) {
      return a.z() + l1 * (b.z() - a.z()) + l2 * (c.z() - a.z());
    }
  }
  return std::nan("");
}

TEST(GroundSurface, SurfaceLookupIsTheTriangulatedSurface) {
  // Rough ground (heights hashed from the cell) on a rotated, offset grid,
  // with an obstacle: wherever the four cells around a point are ground, the
  // interpolated lookup is the height of the triangles the terrain caster
  // traces, diagonal included.
  ElevationGrid g = sloped_grid(9, 7);
  g.geometry.origin_x_m = 12.3;
  g.geometry.origin_y_m = -4.1;
  g.geometry.origin_yaw_rad = 0.3;
  for (int r = 0; r < 7; ++r) {
    for (int c = 0; c < 9; ++c) {
      g.elevation_m[g.index(c, r)] = 0.01F * static_cast<float>((c * 7 + r * 13) % 11);
    }
  }
  g.occupancy[g.index(4, 3)] = kOccupied;
  const TriangleMesh m = ground_surface(g);
  int interpolated = 0;
  int stepped = 0;
  for (int i = 0; i < 400; ++i) {
    // Points spread over the grid, in the grid's own frame.
    const double gx = 0.9 * ((i * 37) % 400) / 400.0;
    const double gy = 0.7 * ((i * 91) % 400) / 400.0;
    const double c = std::cos(0.3);
    const double s = std::sin(0.3);
    const double x = 12.3 + c * gx - s * gy;
    const double y = -4.1 + s * gx + c * gy;
    const GroundHeight nearest = g.ground_at(x, y);
    const GroundHeight surface = g.surface_at(x, y);
    ASSERT_EQ(surface.status, nearest.status) << gx << " " << gy;
    if (surface.status != GroundStatus::kTraversable) continue;
    const int c0 = static_cast<int>(std::floor(gx / 0.1 - 0.5));
    const int r0 = static_cast<int>(std::floor(gy / 0.1 - 0.5));
    const bool inside = c0 >= 0 && c0 + 1 < 9 && r0 >= 0 && r0 + 1 < 7;
    const bool all_ground = inside && !(c0 <= 4 && 4 <= c0 + 1 && r0 <= 3 && 3 <= r0 + 1);
    if (all_ground) {
      EXPECT_NEAR(surface.z_m, mesh_height(m, x, y), 2e-6) << gx << " " << gy;
      ++interpolated;
    } else {
      EXPECT_EQ(surface.z_m, nearest.z_m) << gx << " " << gy;  // falls back to the cell
      ++stepped;
    }
  }
  EXPECT_GT(interpolated, 200);
  EXPECT_GT(stepped, 20);
}

TEST(GroundSurface, SurfaceLookupFollowsASlopeBetweenCells) {
  // On a plane the interpolated height is the plane; the nearest cell's is
  // up to half a cell's rise off.
  const ElevationGrid g = sloped_grid(10, 10);
  double worst_nearest = 0.0;
  for (const double x : {0.27, 0.31, 0.44, 0.5, 0.73}) {
    const double y = 0.62;
    EXPECT_NEAR(g.surface_at(x, y).z_m, 0.2 * x + 0.1 * y, 1e-6);
    worst_nearest = std::max(worst_nearest, std::abs(g.ground_at(x, y).z_m - (0.2 * x + 0.1 * y)));
  }
  EXPECT_GT(worst_nearest, 0.005);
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

// Where the ground has two levels (a deck over the floor) the surface is of
// neither: the cell and its neighbours keep their voxels, and no triangle
// stands in the floor's place under the deck.
TEST(GroundSurface, CellsOfSeveralLevelsKeepTheirVoxels) {
  ElevationGrid g = sloped_grid(7, 7);
  g.more_levels = {{g.index(3, 3), 2.0F, kFree}};
  const std::vector<bool> inside = interior_ground(g);
  EXPECT_TRUE(inside[g.index(1, 1)]);
  EXPECT_FALSE(inside[g.index(3, 3)]);
  EXPECT_FALSE(inside[g.index(2, 2)]);  // beside it
  EXPECT_TRUE(inside[g.index(5, 5)]);
  const TriangleMesh m = ground_surface(g);
  const Eigen::Vector2d centre = g.geometry.cell_centre(3, 3);
  ASSERT_FALSE(m.triangles.empty());
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3f& p = m.vertices[m.triangles[t][k]];
      EXPECT_FALSE(std::abs(p.x() - centre.x()) < 1e-4 && std::abs(p.y() - centre.y()) < 1e-4)
          << "triangle " << t << " uses the two-level cell";
    }
  }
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
