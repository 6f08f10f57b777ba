// The exact voxeliser: against an independent triangle-box overlap test,
// on voxel boundaries, for degenerate and bad triangles, and its
// determinism across thread counts.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <set>

#include <gtest/gtest.h>
#include <octomap/OcTree.h>
#include <tbb/global_control.h>
#include <unistd.h>
#include <Eigen/Geometry>

#include "incline/mapping/octree_io.hpp"
#include "incline/mapping/point_source.hpp"
#include "incline/mapping/voxelise.hpp"

namespace incline::mapping {
namespace {

using V = Eigen::Vector3d;
namespace fs = std::filesystem;
constexpr int kZero = 32768;

/// Separating-axis test of triangle (a, b, c) against the box [lo, hi]
/// (the 13 axes of Akenine-Moller's test): true when they overlap.
bool triangle_box_overlap(V a, V b, V c, const V& lo, const V& hi) {
  const V centre = 0.5 * (lo + hi);
  const V half = 0.5 * (hi - lo);
  a -= centre;
  b -= centre;
  c -= centre;
  const V e[3] = {b - a, c - b, a - c};
  auto separated = [&](const V& axis) {
    if (axis.squaredNorm() < 1e-30) return false;
    const double pa = a.dot(axis);
    const double pb = b.dot(axis);
    const double pc = c.dot(axis);
    const double r = half.x() * std::abs(axis.x()) + half.y() * std::abs(axis.y()) +
                     half.z() * std::abs(axis.z());
    return std::min({pa, pb, pc}) > r || std::max({pa, pb, pc}) < -r;
  };
  for (int i = 0; i < 3; ++i) {
    if (separated(V::Unit(i))) return false;
    for (int j = 0; j < 3; ++j) {
      if (separated(V(V::Unit(i)).cross(e[j]))) return false;
    }
  }
  return !separated(e[0].cross(e[1]));
}

std::set<std::uint64_t> key_set(const OccupiedVoxels& v) { return {v.keys.begin(), v.keys.end()}; }

TEST(Voxelise, MarksExactlyTheVoxelsATriangleTouches) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> coord(-1.3F, 1.3F);
  const double res = 0.1;
  for (int trial = 0; trial < 60; ++trial) {
    TriangleMesh mesh;
    const Eigen::Vector3f a(coord(rng), coord(rng), coord(rng));
    Eigen::Vector3f b(coord(rng), coord(rng), coord(rng));
    Eigen::Vector3f c(coord(rng), coord(rng), coord(rng));
    if (trial % 3 == 1) c.head<2>() = a.head<2>() + 0.37F * (b - a).head<2>();  // vertical
    if (trial % 3 == 2) c.z() = b.z() = a.z();                                  // horizontal
    mesh.add_triangle(a, b, c);
    const OccupiedVoxels got = voxelise_triangles(mesh, res);
    ASSERT_TRUE(std::is_sorted(got.keys.begin(), got.keys.end()));
    const std::set<std::uint64_t> marked = key_set(got);
    ASSERT_EQ(marked.size(), got.size()) << "duplicate keys";
    // Every voxel that overlaps the triangle with margin is marked; every
    // marked voxel overlaps it within a hair (boundaries are measure zero).
    for (int kx = -14; kx < 14; ++kx) {
      for (int ky = -14; ky < 14; ++ky) {
        for (int kz = -14; kz < 14; ++kz) {
          const V lo = res * V(kx, ky, kz);
          const V hi = lo + V::Constant(res);
          const V m = V::Constant(1e-7);
          const bool inner = triangle_box_overlap(a.cast<double>(), b.cast<double>(),
                                                  c.cast<double>(), lo + m, hi - m);
          const bool outer = triangle_box_overlap(a.cast<double>(), b.cast<double>(),
                                                  c.cast<double>(), lo - m, hi + m);
          const bool is =
              marked.count(OccupiedVoxels::pack(kx + kZero, ky + kZero, kz + kZero)) > 0;
          if (inner) {
            EXPECT_TRUE(is) << "trial " << trial << " missed " << kx << " " << ky << " " << kz;
          }
          if (!outer) {
            EXPECT_FALSE(is) << "trial " << trial << " extra " << kx << " " << ky << " " << kz;
          }
        }
      }
    }
    // The top of each voxel is the triangle's highest point inside it.
    for (std::size_t i = 0; i < got.size(); ++i) {
      const double floor_z = (static_cast<int>(OccupiedVoxels::kz(got.keys[i])) - kZero) * res;
      EXPECT_GE(got.surface_z_m[i], floor_z - 1e-5);
      EXPECT_LE(got.surface_z_m[i], floor_z + res + 1e-5);
      EXPECT_LE(got.surface_z_m[i], std::max({a.z(), b.z(), c.z()}) + 1e-5F);
    }
  }
}

TEST(Voxelise, APointOnABoundaryBelongsToTheVoxelAboveIt) {
  TriangleMesh floor;
  floor.add_quad({0.0F, 0.0F, 0.0F}, {1.0F, 0.0F, 0.0F}, {1.0F, 1.0F, 0.0F}, {0.0F, 1.0F, 0.0F});
  const OccupiedVoxels v = voxelise_triangles(floor, 0.1);
  // x and y 0 .. 1 closed: 11 columns each way; z = 0: the layer above it.
  ASSERT_EQ(v.size(), 121U);
  for (std::size_t i = 0; i < v.size(); ++i) {
    EXPECT_EQ(OccupiedVoxels::kz(v.keys[i]), static_cast<unsigned>(kZero));
    EXPECT_EQ(v.surface_z_m[i], 0.0F);
  }
  EXPECT_EQ(OccupiedVoxels::kx(v.keys.front()), static_cast<unsigned>(kZero));
  EXPECT_EQ(OccupiedVoxels::kx(v.keys.back()), static_cast<unsigned>(kZero + 10));
}

TEST(Voxelise, LargeTrianglesCostTheirVoxelsNotSamples) {
  TriangleMesh field;  // 400 x 400 m at 0.5 m: 801^2 voxels from two triangles
  field.add_quad({-200.0F, -200.0F, 0.25F}, {200.0F, -200.0F, 0.25F}, {200.0F, 200.0F, 0.25F},
                 {-200.0F, 200.0F, 0.25F});
  const OccupiedVoxels v = voxelise_triangles(field, 0.5);
  EXPECT_EQ(v.size(), 801U * 801U);
  EXPECT_TRUE(
      std::all_of(v.surface_z_m.begin(), v.surface_z_m.end(), [](float z) { return z == 0.25F; }));
}

TEST(Voxelise, SegmentsAndPointsMarkWhatTheyTouch) {
  TriangleMesh mesh;
  mesh.vertices = {{0.05F, 0.05F, 0.05F}, {0.05F, 0.05F, 0.95F}, {0.55F, 0.35F, 0.15F}};
  mesh.triangles.emplace_back(0, 1, 1);  // a vertical segment: one column, 10 voxels
  mesh.triangles.emplace_back(2, 2, 2);  // a point
  const OccupiedVoxels v = voxelise_triangles(mesh, 0.1);
  ASSERT_EQ(v.size(), 11U);
  EXPECT_NEAR(v.surface_z_m[9], 0.95F, 1e-6F);  // the segment's top voxel
  const std::uint64_t point = OccupiedVoxels::pack(kZero + 5, kZero + 3, kZero + 1);
  EXPECT_EQ(v.keys.back(), point);
}

TEST(Voxelise, BadTrianglesAreSkippedOrRefused) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  TriangleMesh mesh;
  mesh.add_triangle({0.0F, 0.0F, 0.0F}, {0.3F, 0.0F, 0.0F}, {0.0F, 0.3F, 0.0F});
  mesh.add_triangle({nan, 0.0F, 0.0F}, {0.3F, 0.0F, 0.0F}, {0.0F, 0.3F, 0.0F});
  mesh.add_triangle({1e30F, 0.0F, 0.0F}, {0.3F, 0.0F, 0.0F}, {0.0F, 0.3F, 0.0F});
  const OccupiedVoxels ok = voxelise_triangles(mesh, 0.1);
  EXPECT_EQ(ok.size(), 10U);  // the first triangle's: 4 + 3 + 2 + 1 columns
  TriangleMesh none;
  none.add_triangle({nan, 0.0F, 0.0F}, {0.3F, 0.0F, 0.0F}, {0.0F, 0.3F, 0.0F});
  EXPECT_THROW((void)voxelise_triangles(none, 0.1), std::invalid_argument);
  TriangleMesh past = mesh;
  past.triangles.emplace_back(0, 1, 99);
  try {
    (void)voxelise_triangles(past, 0.1);
    ADD_FAILURE() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("indexes past"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)voxelise_triangles(mesh, 0.0), std::invalid_argument);
  EXPECT_THROW((void)voxelise_triangles(mesh, nan), std::invalid_argument);
}

// One triangle 30 km across (an OBJ of 60 bytes, issue "hostile input":
// 1.2 GB before it failed): refused from its area before any voxel is
// allocated, with the count and the limit in the message.
TEST(Voxelise, AHugeTriangleIsRefusedBeforeAllocating) {
  TriangleMesh huge;
  huge.add_triangle({-15000.0F, -15000.0F, 0.0F}, {15000.0F, -15000.0F, 0.0F},
                    {0.0F, 15000.0F, 0.0F});
  try {
    (void)voxelise_triangles(huge, 1.0);
    ADD_FAILURE() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("voxels at 1.000000 m, more than the limit of 134217728"),
              std::string::npos)
        << e.what();
  }
  // The same triangle at 1 km is fine; and a small limit refuses a small mesh.
  EXPECT_GT(voxelise_triangles(huge, 1000.0).size(), 0U);
  TriangleMesh small;
  small.add_triangle({0.0F, 0.0F, 0.0F}, {3.0F, 0.0F, 0.0F}, {0.0F, 3.0F, 0.0F});
  EXPECT_THROW((void)voxelise_triangles(small, 0.1, 100), std::invalid_argument);
  EXPECT_GT(voxelise_triangles(small, 0.1, 1000).size(), 0U);
}

TEST(Voxelise, SameVoxelsOnOneThreadOrMany) {
  TriangleMesh hills;  // a rolling 60 x 60 m sheet, 1 m triangles
  const int n = 60;
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; j <= n; ++j) {
      hills.vertices.emplace_back(static_cast<float>(i), static_cast<float>(j),
                                  static_cast<float>(2.0 * std::sin(0.2 * i) * std::cos(0.15 * j)));
    }
  }
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const auto v = static_cast<std::uint32_t>(i * (n + 1) + j);
      hills.triangles.emplace_back(v, v + n + 1, v + n + 2);
      hills.triangles.emplace_back(v, v + n + 2, v + 1);
    }
  }
  const OccupiedVoxels many = voxelise_triangles(hills, 0.1);
  OccupiedVoxels one;
  {
    const tbb::global_control single(tbb::global_control::max_allowed_parallelism, 1);
    one = voxelise_triangles(hills, 0.1);
  }
  EXPECT_EQ(one.keys, many.keys);
  EXPECT_EQ(one.surface_z_m, many.surface_z_m);
  // A continuous sheet: every column of the 60 m square is covered.
  std::set<std::pair<unsigned, unsigned>> columns;
  for (const std::uint64_t k : many.keys)
    columns.emplace(OccupiedVoxels::kx(k), OccupiedVoxels::ky(k));
  EXPECT_EQ(columns.size(), 601U * 601U);
}

TEST(VoxelisePoints, KeepsTheMeanHeightOfEachVoxelAcrossChunks) {
  // More points than one chunk (2^21), all in 1000 voxels.
  std::vector<Eigen::Vector3f> points;
  const std::size_t n = (std::size_t{1} << 22U) + 123456U;
  points.reserve(n + 1);
  std::vector<double> sum(1000, 0.0);
  std::vector<double> count(1000, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t v = i % 1000U;
    const float z = 0.005F + 0.09F * static_cast<float>(i % 7919U) / 7919.0F;
    points.emplace_back(0.1F * static_cast<float>(v) + 0.005F, 0.005F, z);
    sum[v] += z;
    count[v] += 1.0;
  }
  points.emplace_back(std::numeric_limits<float>::quiet_NaN(), 0.0F, 0.0F);
  const OccupiedVoxels v = voxelise_points(points, 0.1);
  ASSERT_EQ(v.size(), 1000U);
  EXPECT_TRUE(std::is_sorted(v.keys.begin(), v.keys.end()));
  for (std::size_t i = 0; i < v.size(); ++i) {
    EXPECT_EQ(OccupiedVoxels::kx(v.keys[i]), static_cast<unsigned>(kZero) + i);
    EXPECT_NEAR(v.surface_z_m[i], sum[i] / count[i], 1e-5);
  }
  const std::vector<Eigen::Vector3f> none{{std::numeric_limits<float>::infinity(), 0.0F, 0.0F}};
  EXPECT_THROW((void)voxelise_points(none, 0.1), std::invalid_argument);
}

// A point cloud's voxels keep the mean of their points: a wall sampled at
// x = 1.02 sits at 0.2 of its voxels in x; a voxel holding points at 0.31
// and 0.33 in z, one in each of two chunks, at 0.2 of its height; the same
// centroids on one thread as on many.
TEST(VoxelisePoints, KeepsTheMeanPointOfEachVoxelAsItsCentroid) {
  std::vector<Eigen::Vector3f> points;
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-0.5F, 0.5F);
  for (int i = 0; i < 20000; ++i) points.emplace_back(1.02F, u(rng), 0.5F + u(rng));
  points.emplace_back(-2.05F, -2.05F, 0.31F);
  // Past one chunk (2^21 entries), so that the two points of the last voxel
  // are summed across a merge.
  points.resize(std::size_t{1} << 22U, Eigen::Vector3f(5.05F, 5.05F, 0.05F));
  points.emplace_back(-2.05F, -2.05F, 0.33F);
  const OccupiedVoxels v = voxelise_points(points, 0.1);
  ASSERT_NE(v.centroids, nullptr);
  EXPECT_EQ(v.centroids->size(), v.size());
  const raycast::KeySpace keys{0.1};
  std::size_t wall = 0;
  for (const auto& e : v.centroids->entries()) {
    const raycast::VoxelKey k = raycast::VoxelCentroids::unpack(e.key);
    if (k[0] != static_cast<int>(kZero) + 10) continue;  // the column x in [1.0, 1.1)
    ++wall;
    EXPECT_NEAR(e.fraction[0], 0.2 * 254, 1.0);
  }
  EXPECT_EQ(wall, 100U);
  raycast::VoxelKey corner{0, 0, 0};
  ASSERT_TRUE(keys.key_of(Eigen::Vector3d(-2.05, -2.05, 0.32), corner));
  ASSERT_TRUE(v.centroids->at(corner).has_value());
  EXPECT_NEAR((*v.centroids->at(corner))[2], 0.2 * 254, 1.0);
  EXPECT_NEAR((*v.centroids->at(corner))[0], 0.5 * 254, 1.0);
  OccupiedVoxels single;
  {
    const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    single = voxelise_points(points, 0.1);
  }
  ASSERT_NE(single.centroids, nullptr);
  ASSERT_EQ(single.centroids->size(), v.centroids->size());
  for (std::size_t i = 0; i < v.centroids->size(); ++i) {
    EXPECT_EQ(single.centroids->entries()[i].key, v.centroids->entries()[i].key);
    EXPECT_EQ(single.centroids->entries()[i].fraction, v.centroids->entries()[i].fraction);
  }
}

/// Writes a binary PCD of `points` with an intensity field first and x, y,
/// z as floats or doubles; `claimed` points in the header (0: the truth).
fs::path write_binary_pcd(const fs::path& path, const std::vector<Eigen::Vector3f>& points,
                          bool doubles, std::size_t claimed = 0) {
  std::ofstream out(path, std::ios::binary);
  const int size = doubles ? 8 : 4;
  out << "VERSION 0.7\nFIELDS intensity x y z\nSIZE 4 " << size << " " << size << " " << size
      << "\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH " << points.size() << "\nHEIGHT 1\nPOINTS "
      << (claimed > 0 ? claimed : points.size()) << "\nDATA binary\n";
  for (const Eigen::Vector3f& p : points) {
    const float intensity = 7.0F;
    out.write(reinterpret_cast<const char*>(&intensity), 4);
    for (int a = 0; a < 3; ++a) {
      if (doubles) {
        const double v = p[a];
        out.write(reinterpret_cast<const char*>(&v), 8);
      } else {
        out.write(reinterpret_cast<const char*>(&p[a]), 4);
      }
    }
  }
  return path;
}

TEST(VoxeliseFile, BinaryPcdIsStreamedAndMatchesTheSamePointsInMemory) {
  const fs::path dir = fs::temp_directory_path() / ("incline_vox_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::vector<Eigen::Vector3f> points;  // more than one read chunk of 2^20
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-20.0F, 20.0F);
  for (int i = 0; i < 1200000; ++i) points.emplace_back(u(rng), u(rng), 0.05F * u(rng));
  const OccupiedVoxels expected = voxelise_points(points, 0.25);
  for (const bool doubles : {false, true}) {
    const OccupiedVoxels got =
        voxelise_file(write_binary_pcd(dir / "cloud.pcd", points, doubles), 0.25);
    EXPECT_EQ(got.keys, expected.keys) << (doubles ? "doubles" : "floats");
    EXPECT_EQ(got.surface_z_m, expected.surface_z_m);
    ASSERT_NE(got.centroids, nullptr);
    ASSERT_EQ(got.centroids->size(), expected.centroids->size());
    for (std::size_t i = 0; i < got.centroids->size(); ++i) {
      EXPECT_EQ(got.centroids->entries()[i].fraction, expected.centroids->entries()[i].fraction);
    }
  }
  // A header that claims more points than the file holds is refused before
  // anything is allocated for them.
  try {
    (void)voxelise_file(write_binary_pcd(dir / "lies.pcd", points, false, 4000000000ULL), 0.25);
    ADD_FAILURE() << "expected an error";
  } catch (const MapError& e) {
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("lies.pcd"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

// The surface's centroid in each voxel: a wall at x = 1.02 (1 x 1 m, two
// triangles) sits at 0.2 of its voxels in x (to a quantisation step) and
// mid-voxel in y and z; a sliver 100 m long costs its area, not its
// length squared; past `max_samples` nothing is returned.
TEST(SurfaceCentroids, AWallSitsWhereItIsInItsVoxels) {
  TriangleMesh wall;
  wall.add_quad(Eigen::Vector3f(1.02F, -0.5F, 0.0F), Eigen::Vector3f(1.02F, 0.5F, 0.0F),
                Eigen::Vector3f(1.02F, 0.5F, 1.0F), Eigen::Vector3f(1.02F, -0.5F, 1.0F));
  const raycast::VoxelCentroids c = surface_centroids(wall, 0.1);
  EXPECT_EQ(c.size(), 100U);  // 10 x 10 voxels of the column x in [1.0, 1.1)
  const raycast::KeySpace keys{0.1};
  for (double y = -0.45; y < 0.5; y += 0.1) {
    for (double z = 0.05; z < 1.0; z += 0.1) {
      raycast::VoxelKey k{0, 0, 0};
      ASSERT_TRUE(keys.key_of(Eigen::Vector3d(1.05, y, z), k));
      const auto f = c.at(k);
      ASSERT_TRUE(f.has_value()) << y << " " << z;
      EXPECT_NEAR((*f)[0], 0.2 * 254, 1.0);
      // In the wall's plane the samples lie on the triangles' own lattice
      // (along the diagonal), not the voxels': mid-voxel to a tenth.
      EXPECT_NEAR((*f)[1], 127, 25.4);
      EXPECT_NEAR((*f)[2], 127, 25.4);
    }
  }
  TriangleMesh sliver;
  sliver.vertices = {Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(100, 0, 0),
                     Eigen::Vector3f(50, 0.001F, 0)};
  sliver.triangles.emplace_back(0, 1, 2);
  // 4000 samples in one row at mid-height, which spans the sliver's middle
  // half (its tips are thinner than a sample's cell: those voxels are left
  // out, at the mid-plane).
  const raycast::VoxelCentroids thin = surface_centroids(sliver, 0.1, 5000);
  EXPECT_EQ(thin.size(), 500U);
  raycast::VoxelKey mid{0, 0, 0};
  ASSERT_TRUE(keys.key_of(Eigen::Vector3d(50.05, 0.0005, 0.0), mid));
  ASSERT_TRUE(thin.at(mid).has_value());
  EXPECT_LE((*thin.at(mid))[1], 1);  // y = 0.0005 m: the bottom of its voxel
  EXPECT_TRUE(surface_centroids(sliver, 0.1, 3000).empty());
  // A sliver 2 x 10^9 m long: 8 x 10^10 samples along it, past a 32-bit
  // count (a float-to-int overflow before; the mesh fuzz target): beyond
  // the bound, so no centroids, whatever the bound's type.
  TriangleMesh far;
  far.vertices = {Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(2e9F, 0, 0),
                  Eigen::Vector3f(1e9F, 1.0F, 0)};
  far.triangles.emplace_back(0, 1, 2);
  EXPECT_TRUE(surface_centroids(far, 0.1, std::size_t{1} << 40U).empty());
  EXPECT_TRUE(surface_centroids(TriangleMesh{}, 0.1).empty());
  EXPECT_THROW((void)surface_centroids(wall, 0.0), std::invalid_argument);
}

TEST(OctreeFromVoxels, HoldsExactlyTheVoxels) {
  TriangleMesh mesh;
  mesh.add_box({-0.5F, -0.5F, 0.0F}, {0.5F, 0.5F, 0.8F});
  const OccupiedVoxels v = voxelise_triangles(mesh, 0.1);
  const auto tree = octree_from_voxels(v);
  EXPECT_EQ(voxels_of(*tree).keys, v.keys);
  EXPECT_THROW((void)octree_from_voxels(OccupiedVoxels{}), std::invalid_argument);
}

}  // namespace
}  // namespace incline::mapping
