// save_mesh_ply writes what load_mesh reads back; bad output paths and empty
// meshes are errors naming the file.

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "incline/mapping/octree_io.hpp"
#include "incline/mapping/point_source.hpp"

namespace incline::mapping {
namespace {

TEST(MeshIo, PlyRoundTrip) {
  TriangleMesh m;
  m.add_box({-1.5F, -2.0F, 0.0F}, {2.25F, 1.0F, 3.5F});
  m.add_triangle({10, 0, 0}, {11, 0, 0}, {10, 1, 0.5F});
  const auto path = std::filesystem::temp_directory_path() / "incline_mesh_io.ply";
  save_mesh_ply(m, path);
  const TriangleMesh back = load_mesh(path);
  ASSERT_EQ(back.triangles.size(), m.triangles.size());
  // The same corners, whatever order the reader keeps them in.
  Eigen::Vector3f lo = back.vertices.front(), hi = back.vertices.front();
  for (const Eigen::Vector3f& v : back.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  EXPECT_EQ(lo, Eigen::Vector3f(-1.5F, -2.0F, 0.0F));
  EXPECT_EQ(hi, Eigen::Vector3f(11.0F, 1.0F, 3.5F));
  std::filesystem::remove(path);
}

TEST(MeshIo, ErrorsNameTheFile) {
  TriangleMesh m;
  m.add_triangle({0, 0, 0}, {1, 0, 0}, {0, 1, 0});
  try {
    save_mesh_ply(m, "/nonexistent-dir/out.ply");
    FAIL();
  } catch (const MapError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/out.ply"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(save_mesh_ply(TriangleMesh{}, std::filesystem::temp_directory_path() / "e.ply"),
               MapError);
}

}  // namespace
}  // namespace incline::mapping
