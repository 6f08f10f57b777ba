// save_mesh_ply writes what load_mesh reads back; bad output paths and empty
// meshes are errors naming the file.

#include <filesystem>
#include <fstream>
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

/// A COLLADA file of one triangle whose index list is `indices`.
std::filesystem::path write_collada(const std::string& name, const std::string& indices) {
  const auto path = std::filesystem::temp_directory_path() / name;
  std::ofstream out(path, std::ios::binary);
  out << R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><up_axis>Z_UP</up_axis></asset>
  <library_geometries>
    <geometry id="g"><mesh>
      <source id="g-pos"><float_array id="g-pos-array" count="9">0 0 0 2 0 0 0 2 1</float_array>
        <technique_common><accessor source="#g-pos-array" count="3" stride="3">
          <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
        </accessor></technique_common></source>
      <vertices id="g-vtx"><input semantic="POSITION" source="#g-pos"/></vertices>
      <triangles count="1"><input semantic="VERTEX" source="#g-vtx" offset="0"/><p>)"
      << indices << R"(</p></triangles>
    </mesh></geometry>
  </library_geometries>
  <library_visual_scenes><visual_scene id="s"><node id="n">
    <instance_geometry url="#g"/></node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
)";
  return path;
}

// Debian's Assimp (5.2) reads a COLLADA index list until its end and appends
// a zero for every byte it cannot parse without moving past it: one 0xFF in
// a <p> list took 7 GB and 45 s before std::bad_alloc (the mesh fuzz target
// found it). The lists are checked before Assimp sees them.
TEST(MeshIo, ColladaIndexListOfGarbageIsRefusedBeforeAssimp) {
  const auto good = write_collada("incline_good.dae", "0 1 2");
  EXPECT_EQ(load_mesh(good).triangles.size(), 1U);
  const auto bad = write_collada("incline_garbage_index.dae", "0 1 \xff\xff\xff\xff 2");
  try {
    (void)load_mesh(bad);
    FAIL() << "a garbage index list was read";
  } catch (const MapError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("incline_garbage_index.dae"), std::string::npos) << what;
    EXPECT_NE(what.find("<p> list"), std::string::npos) << what;
    EXPECT_NE(what.find("0xFF"), std::string::npos) << what;
  }
  EXPECT_THROW((void)voxelise_file(bad, 0.5), MapError);
  // A form feed between the numbers (C's isspace() takes it, XML does not):
  // 16.9 GB and 195 s inside Assimp on a mutated paper world.
  const auto feed = write_collada("incline_form_feed_index.dae", "0 1\f\f2");
  try {
    (void)load_mesh(feed);
    FAIL() << "a form feed in an index list was read";
  } catch (const MapError& e) {
    EXPECT_NE(std::string(e.what()).find("0x0C"), std::string::npos) << e.what();
  }
  std::filesystem::remove(good);
  std::filesystem::remove(bad);
  std::filesystem::remove(feed);
}

// Debian's Assimp corrupted its heap on a PLY header of malformed lines
// (ASan stopped inside its reader; the mesh fuzz target): every header line
// is checked first, and a Blender-style header still reads.
TEST(MeshIo, AMalformedPlyHeaderIsRefusedBeforeAssimp) {
  const auto ply = [](const std::string& name, const std::string& header) {
    const auto path = std::filesystem::temp_directory_path() / name;
    std::ofstream(path, std::ios::binary) << "ply\nformat ascii 1.0\ncomment made by hand\n"
                                          << header << "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    return path;
  };
  const auto good = ply("incline_good.ply",
                        "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                        "element face 1\nproperty list uchar int vertex_indices\n");
  EXPECT_EQ(load_mesh(good).triangles.size(), 1U);
  const auto bad = ply("incline_bad_header.ply",
                       "element vertei 1.0\nelement vertex 3\nproperty float x\n"
                       "property float;y\nproperty float z\nelemen! face 1\n"
                       "property daet uchar int vertex_indices\n");
  try {
    (void)load_mesh(bad);
    FAIL() << "a malformed PLY header was read";
  } catch (const MapError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("incline_bad_header.ply: PLY header line 4 'element vertei 1.0' is not a "
                        "PLY header line"),
              std::string::npos)
        << what;
  }
  std::filesystem::remove(good);
  std::filesystem::remove(bad);
}

}  // namespace
}  // namespace incline::mapping
