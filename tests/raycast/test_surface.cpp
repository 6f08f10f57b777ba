// The Embree caster with extra triangles (the ground's smooth surface) and
// with faces inset into their voxels: what the "terrain" map caster is made of.

#ifdef INCLINE_HAVE_EMBREE

#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include "incline/raycast/embree_caster.hpp"
#include "incline/raycast/mesh_caster.hpp"
#include "incline/raycast/voxel_centroids.hpp"
#include "test_maps.hpp"

namespace incline::raycast {
namespace {

using incline::testing::empty_tree;
using incline::testing::tree_with;
using raycast::add_box;
using V = Eigen::Vector3f;

/// The plane z = 0.1 x over [-5, 5]^2 as two triangles.
TriangleMesh tilted_plane() {
  TriangleMesh m;
  const auto p = [](float x, float y) { return V(x, y, 0.1F * x); };
  m.add_quad(p(-5, -5), p(5, -5), p(5, 5), p(-5, 5));
  return m;
}

RayResult cast_one(const EmbreeCaster& caster, const Ray& ray) {
  RayResult r;
  caster.cast(std::span<const Ray>(&ray, 1), std::span<RayResult>(&r, 1));
  return r;
}

TEST(EmbreeSurface, RangeToTheTriangles) {
  const auto tree = empty_tree();
  const EmbreeCaster caster(*tree, tilted_plane());
  const RayResult down = cast_one(caster, {V(0, 0, 1), V(0, 0, -1), 10.0F});
  ASSERT_EQ(down.status, RayStatus::kHit);
  EXPECT_NEAR(down.range_m, 1.0F, 1e-5F);
  // Slanted: 1 - s = 0.1 s with s = t / sqrt(2).
  const RayResult slant = cast_one(caster, {V(0, 0, 1), V(1, 0, -1), 10.0F});
  ASSERT_EQ(slant.status, RayStatus::kHit);
  EXPECT_NEAR(slant.range_m, std::sqrt(2.0F) / 1.1F, 1e-5F);
  // The voxel the hit point lies in: x = 1/1.1 = 0.909, z = 0.0909.
  EXPECT_NEAR(slant.voxel_centre.x(), 0.95F, 1e-5F);
  EXPECT_NEAR(slant.voxel_centre.z(), 0.05F, 1e-5F);
  // Incidence against the plane's normal (-0.1, 0, 1) / sqrt(1.01).
  EXPECT_NEAR(down.incidence_cos, 1.0F / std::sqrt(1.01F), 1e-5F);
  EXPECT_NEAR(slant.incidence_cos, 1.1F / (std::sqrt(2.0F) * std::sqrt(1.01F)), 1e-5F);
  EXPECT_EQ(caster.build_info().primitives, 2U);
  EXPECT_NE(caster.build_info().representation.find("+surface"), std::string::npos);
}

TEST(MeshCaster, RangeAndIncidenceOnATiltedPlane) {
  const MeshCaster caster(tilted_plane(), 1);
  const Ray rays[] = {{V(0, 0, 1), V(1, 0, -1), 10.0F}, {V(0, 0, 1), V(0, 0, 1), 10.0F}};
  RayResult r[2];
  caster.cast(rays, r);
  ASSERT_EQ(r[0].status, RayStatus::kHit);
  EXPECT_NEAR(r[0].range_m, std::sqrt(2.0F) / 1.1F, 1e-5F);
  EXPECT_NEAR(r[0].incidence_cos, 1.1F / (std::sqrt(2.0F) * std::sqrt(1.01F)), 1e-5F);
  EXPECT_EQ(r[1].status, RayStatus::kNoHit);
  EXPECT_TRUE(std::isnan(r[1].incidence_cos));
}

TEST(EmbreeSurface, TheNearerOfVoxelAndTriangleWins) {
  // A voxel block above the plane at x in [1, 1.2].
  const auto tree = tree_with([](octomap::OcTree& t) {
    add_box(t, {1.0, -0.1, 0.3}, {1.2, 0.1, 0.5});
  });
  const EmbreeCaster with(*tree, tilted_plane());
  const EmbreeCaster voxels_only(*tree);
  const Ray level{V(0, 0.05F, 0.45F), V(1, 0, 0), 10.0F};
  const RayResult a = cast_one(with, level);
  const RayResult b = cast_one(voxels_only, level);
  ASSERT_EQ(a.status, RayStatus::kHit);
  EXPECT_EQ(a.range_m, b.range_m);  // the voxel's exact entry, as without triangles
  EXPECT_EQ(a.voxel_centre, b.voxel_centre);
  EXPECT_NEAR(a.range_m, 1.0F, 1e-6F);
  // Under the block, the plane.
  const RayResult c = cast_one(with, {V(1.1F, 0.0F, 0.2F), V(0, 0, -1), 10.0F});
  ASSERT_EQ(c.status, RayStatus::kHit);
  EXPECT_NEAR(c.range_m, 0.2F - 0.11F, 1e-5F);
}

TEST(EmbreeSurface, MaxRangeAppliesToTheTriangleRange) {
  const auto tree = empty_tree();
  const EmbreeCaster caster(*tree, tilted_plane());
  EXPECT_EQ(cast_one(caster, {V(0, 0, 1), V(0, 0, -1), 0.99F}).status, RayStatus::kNoHit);
  EXPECT_EQ(cast_one(caster, {V(0, 0, 1), V(0, 0, -1), 1.01F}).status, RayStatus::kHit);
  EXPECT_EQ(cast_one(caster, {V(0, 0, 1), V(0, 0, 1), 10.0F}).status, RayStatus::kNoHit);
}

TEST(EmbreeSurface, RejectsABadMesh) {
  const auto tree = empty_tree();
  TriangleMesh past = tilted_plane();
  past.triangles[0][2] = 7;
  EXPECT_THROW(EmbreeCaster(*tree, past), std::invalid_argument);
  TriangleMesh nan = tilted_plane();
  nan.vertices[1].x() = std::nanf("");
  EXPECT_THROW(EmbreeCaster(*tree, nan), std::invalid_argument);
}

TEST(EmbreeSurface, GridPatchesTraceAsTheirTriangles) {
  // A rolling 40 x 30 heightfield at 0.25 m in three patches (one column
  // and one row of vertices shared), against the same surface as triangles.
  Surface grid;
  grid.grid_width = 40;
  for (int r = 0; r < 30; ++r) {
    for (int c = 0; c < 40; ++c) {
      const float x = 0.25F * static_cast<float>(c) - 5.0F;
      const float y = 0.25F * static_cast<float>(r) - 3.75F;
      grid.grid_vertices.emplace_back(x, y, 0.3F * std::sin(x) * std::cos(0.7F * y));
    }
  }
  grid.patches = {{0, 0, 21, 30}, {20, 0, 20, 16}, {20, 15, 20, 15}};
  EXPECT_EQ(grid.triangle_count(), 2U * (20U * 29U + 19U * 15U + 19U * 14U));
  const auto tree = empty_tree();
  const EmbreeCaster patches(*tree, grid);
  const EmbreeCaster triangles(*tree, to_triangles(grid));
  EXPECT_EQ(patches.build_info().primitives, triangles.build_info().primitives);
  std::vector<Ray> rays;
  for (int i = 0; i < 400; ++i) {
    const float a = 0.0157F * static_cast<float>(i);
    const float el = -0.25F - 0.004F * static_cast<float>(i % 97);
    rays.push_back({V(0.1F * std::cos(3.0F * a), 0.1F * std::sin(5.0F * a), 1.0F),
                    V(std::cos(a) * std::cos(el), std::sin(a) * std::cos(el), std::sin(el)),
                    30.0F});
  }
  std::vector<RayResult> a(rays.size());
  std::vector<RayResult> b(rays.size());
  patches.cast(rays, a);
  triangles.cast(rays, b);
  int hits = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    ASSERT_EQ(a[i].status, b[i].status) << "ray " << i;
    if (a[i].status != RayStatus::kHit) continue;
    ++hits;
    EXPECT_NEAR(a[i].range_m, b[i].range_m, 1e-4F) << "ray " << i;
    EXPECT_NEAR(a[i].incidence_cos, b[i].incidence_cos, 1e-4F) << "ray " << i;
  }
  EXPECT_GT(hits, 300);
  Surface outside = grid;
  outside.patches.push_back({30, 20, 11, 2});  // past the grid's 40 columns
  EXPECT_THROW(EmbreeCaster(*tree, outside), std::invalid_argument);
  Surface tiny = grid;
  tiny.patches.push_back({0, 0, 1, 5});
  EXPECT_THROW(EmbreeCaster(*tree, tiny), std::invalid_argument);
}

TEST(EmbreeInset, FacesMoveIntoTheirVoxels) {
  // A wall one voxel thick at x in [1.0, 1.1].
  const auto tree = tree_with([](octomap::OcTree& t) {
    add_box(t, {1.0, -0.5, 0.0}, {1.1, 0.5, 1.0});
  });
  CasterParams half;
  half.face_inset_voxels = 0.5;
  const EmbreeCaster inset(*tree, half);
  const EmbreeCaster exact(*tree);
  const Ray towards{V(0, 0.05F, 0.45F), V(1, 0, 0), 10.0F};
  const RayResult a = cast_one(inset, towards);
  const RayResult b = cast_one(exact, towards);
  ASSERT_EQ(a.status, RayStatus::kHit);
  EXPECT_NEAR(b.range_m, 1.0F, 1e-6F);
  EXPECT_NEAR(a.range_m, 1.05F, 1e-5F);  // the voxel's mid-plane
  EXPECT_EQ(a.voxel_centre, b.voxel_centre);
  // From the other side too.
  const RayResult back = cast_one(inset, {V(2.0F, 0.05F, 0.45F), V(-1, 0, 0), 10.0F});
  ASSERT_EQ(back.status, RayStatus::kHit);
  EXPECT_NEAR(back.range_m, 0.95F, 1e-5F);
}

/// The voxels of the wall of FacesMoveIntoTheirVoxels, each with its
/// surface's centroid at `x_fraction` of the voxel in x (mid-voxel in y, z).
VoxelCentroids wall_centroids(double x_fraction, double res = 0.1) {
  const KeySpace keys{res};
  std::vector<VoxelCentroids::Entry> entries;
  for (double y = -0.45; y < 0.5; y += res) {
    for (double z = 0.05; z < 1.0; z += res) {
      VoxelKey k{0, 0, 0};
      EXPECT_TRUE(keys.key_of(Eigen::Vector3d(1.05, y, z), k));
      entries.push_back({VoxelCentroids::pack(k),
                         {VoxelCentroids::quantise(x_fraction), VoxelCentroids::quantise(0.5),
                          VoxelCentroids::quantise(0.5)}});
    }
  }
  return VoxelCentroids(std::move(entries));
}

// A map built from a mesh knows where in each voxel the surface is: the
// faces go there (the wall's surface at x = 1.02, not the mid-plane 1.05),
// from both sides, and a wall whose voxels agree still merges into as few
// quads as before. Voxels the table does not list stay at the mid-plane.
TEST(EmbreeInset, FacesSitAtTheirVoxelsCentroids) {
  const auto tree = tree_with([](octomap::OcTree& t) {
    add_box(t, {1.0, -0.5, 0.0}, {1.1, 0.5, 1.0});
  });
  const VoxelCentroids at_02 = wall_centroids(0.2);
  CasterParams p;
  p.face_inset_voxels = 0.5;
  p.geometry = CasterParams::Geometry::kMergedQuads;
  const EmbreeCaster mid(*tree, p);
  p.centroids = &at_02;
  const EmbreeCaster placed(*tree, p);
  const Ray towards{V(0, 0.05F, 0.45F), V(1, 0, 0), 10.0F};
  const RayResult a = cast_one(placed, towards);
  ASSERT_EQ(a.status, RayStatus::kHit);
  EXPECT_NEAR(a.range_m, 1.02F, 0.1F / 254.0F + 1e-5F);
  EXPECT_NEAR(cast_one(mid, towards).range_m, 1.05F, 1e-5F);
  const RayResult back = cast_one(placed, {V(2.0F, 0.05F, 0.45F), V(-1, 0, 0), 10.0F});
  ASSERT_EQ(back.status, RayStatus::kHit);
  EXPECT_NEAR(back.range_m, 0.98F, 0.1F / 254.0F + 1e-5F);
  EXPECT_EQ(placed.build_info().primitives, mid.build_info().primitives);
  // The top face (the centroid is mid-voxel in z): where it was.
  const RayResult down = cast_one(placed, {V(1.05F, 0.05F, 3.0F), V(0, 0, -1), 10.0F});
  ASSERT_EQ(down.status, RayStatus::kHit);
  EXPECT_NEAR(down.range_m, 3.0F - 0.95F, 1e-5F);
  // A table of other voxels changes nothing.
  const VoxelCentroids elsewhere(
      std::vector<VoxelCentroids::Entry>{{VoxelCentroids::pack({1, 2, 3}), {0, 0, 0}}});
  p.centroids = &elsewhere;
  EXPECT_NEAR(cast_one(EmbreeCaster(*tree, p), towards).range_m, 1.05F, 1e-5F);
}

TEST(VoxelCentroids, LooksUpQuantisesAndKeepsTheFirstOfATwice) {
  const VoxelCentroids c(
      std::vector<VoxelCentroids::Entry>{{VoxelCentroids::pack({5, 6, 7}), {1, 2, 3}},
                                         {VoxelCentroids::pack({1, 1, 1}), {9, 9, 9}},
                                         {VoxelCentroids::pack({5, 6, 7}), {4, 4, 4}}});
  EXPECT_EQ(c.size(), 2U);
  ASSERT_TRUE(c.at({5, 6, 7}).has_value());
  EXPECT_EQ(*c.at({5, 6, 7}), (std::array<std::uint8_t, 3>{1, 2, 3}));
  EXPECT_FALSE(c.at({7, 6, 5}).has_value());
  EXPECT_EQ(VoxelCentroids::quantise(0.0), 0);
  EXPECT_EQ(VoxelCentroids::quantise(1.0), 254);
  EXPECT_EQ(VoxelCentroids::quantise(0.5), 127);
  EXPECT_EQ(VoxelCentroids::quantise(-3.0), 0);
  EXPECT_EQ(VoxelCentroids::quantise(7.0), 254);
  EXPECT_EQ(VoxelCentroids::quantise(std::nan("")), 127);
}

TEST(EmbreeInset, RejectsBadValues) {
  const auto tree = empty_tree();
  CasterParams p;
  p.face_inset_voxels = 0.6;
  EXPECT_THROW(EmbreeCaster(*tree, p), std::invalid_argument);
  p.face_inset_voxels = std::nan("");
  EXPECT_THROW(EmbreeCaster(*tree, p), std::invalid_argument);
  p.face_inset_voxels = 0.5;
  p.geometry = CasterParams::Geometry::kLeafBoxes;
  EXPECT_THROW(EmbreeCaster(*tree, p), std::invalid_argument);
  // Faces at centroids need the inset path.
  const VoxelCentroids none;
  p.geometry = CasterParams::Geometry::kMergedQuads;
  p.face_inset_voxels = 0.0;
  p.centroids = &none;
  EXPECT_THROW(EmbreeCaster(*tree, p), std::invalid_argument);
}

}  // namespace
}  // namespace incline::raycast

#endif  // INCLINE_HAVE_EMBREE
