#pragma once
/// \file
/// What users have, read: point clouds (PCD via PCL) and triangle meshes
/// (DAE, OBJ, STL, PLY via Assimp), voxelised or as triangles.

#include <filesystem>
#include <vector>

#include <Eigen/Core>

#include "incline/core/mesh.hpp"
#include "incline/mapping/voxelise.hpp"

namespace incline::mapping {

/// The occupied voxels at `resolution_m` of what `path` holds: a mesh (DAE,
/// OBJ, STL, PLY via Assimp; node transforms applied, COLLADA's Z up kept)
/// voxelised exactly, its lines and points included, with the surface's
/// centroid in each voxel (voxelise_mesh);
/// a point cloud (PCD via PCL, or a PLY without faces) point by point, with
/// the mean point in each voxel (voxelise_points). No points are sampled: memory follows the
/// voxels. Throws MapError naming the file for an unsupported type, a file it cannot read, or one
/// with no usable geometry (no finite point).
OccupiedVoxels voxelise_file(const std::filesystem::path& path, double resolution_m);

/// The triangles of the mesh in `path` (DAE, OBJ, STL, PLY; node transforms
/// applied, COLLADA's Z up kept). Throws MapError naming the file when it is
/// missing, unreadable, or holds no triangle.
TriangleMesh load_mesh(const std::filesystem::path& path);

/// Writes `mesh` as a binary little-endian PLY (vertices, then triangles),
/// which load_mesh reads back. Throws MapError naming the file when it
/// cannot be written or the mesh has no triangle.
void save_mesh_ply(const TriangleMesh& mesh, const std::filesystem::path& path);

}  // namespace incline::mapping
