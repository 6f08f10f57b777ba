#pragma once
/// \file
/// Points from the files users have: point clouds (PCD via PCL) and triangle
/// meshes (DAE, OBJ, STL, PLY via Assimp) sampled densely enough to mark every
/// voxel their surface crosses.

#include <filesystem>
#include <vector>

#include <Eigen/Core>

#include "incline/core/mesh.hpp"

namespace incline::mapping {

/// Points on the surface of the mesh in `path`, no farther than `spacing_m`
/// apart along any triangle edge (node transforms applied; COLLADA files keep
/// their Z-up axes). Point and line primitives are kept as they are. Throws
/// MapError naming the file when Assimp cannot read it or it has no geometry.
std::vector<Eigen::Vector3f> sample_mesh(const std::filesystem::path& path, double spacing_m);

/// The points to voxelise at `resolution_m` from `path`: a PCD point cloud
/// (via PCL) as it is, a mesh (or a PLY point cloud) through Assimp, meshes
/// sampled at a third of the resolution. Throws MapError naming the file for
/// an unsupported type, a file it cannot read, or a cloud with no finite point.
std::vector<Eigen::Vector3f> load_points(const std::filesystem::path& path, double resolution_m);

/// The triangles of the mesh in `path` (DAE, OBJ, STL, PLY; node transforms
/// applied, COLLADA's Z up kept). Throws MapError naming the file when it is
/// missing, unreadable, or holds no triangle.
TriangleMesh load_mesh(const std::filesystem::path& path);

/// Writes `mesh` as a binary little-endian PLY (vertices, then triangles),
/// which load_mesh reads back. Throws MapError naming the file when it
/// cannot be written or the mesh has no triangle.
void save_mesh_ply(const TriangleMesh& mesh, const std::filesystem::path& path);

/// Points on the triangles of `mesh`, no farther than `spacing_m` apart along
/// any edge.
std::vector<Eigen::Vector3f> sample_triangles(const TriangleMesh& mesh, double spacing_m);

}  // namespace incline::mapping
