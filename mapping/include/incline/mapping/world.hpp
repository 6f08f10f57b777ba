#pragma once
/// \file
/// Worlds: exact geometry for the simulator. A mesh file read with Assimp,
/// or the built-in procedural world that needs no files; and the map built
/// from a world with the mapping pipeline (`--map auto`).

#include <filesystem>
#include <vector>

#include <Eigen/Core>

#include "incline/core/mesh.hpp"
#include "incline/mapping/map.hpp"

namespace incline::mapping {

/// The triangles of the mesh in `path` (DAE, OBJ, STL, PLY; node transforms
/// applied, COLLADA's Z up kept). Throws MapError naming the file when it is
/// missing, unreadable, or holds no triangle.
TriangleMesh load_mesh(const std::filesystem::path& path);

/// Points on the triangles of `mesh`, no farther than `spacing_m` apart along
/// any edge.
std::vector<Eigen::Vector3f> sample_triangles(const TriangleMesh& mesh, double spacing_m);

/// The built-in world, about 60 x 60 m: rolling terrain with a hill and a
/// hollow, a building (two rooms, doors, inner and outer walls, a raised
/// floor reached by a ramp), an outdoor ramp up to a platform, poles and
/// trees. Deterministic. See `builtin_route` for a route through it.
TriangleMesh make_builtin_world();

/// Waypoints (x, y) of a route through the built-in world: in at the south
/// door, through both rooms, up the indoor ramp onto the raised floor and
/// back, out at the east door, over the hill and up the outdoor ramp.
std::vector<Eigen::Vector2d> builtin_route();

/// The robot's start for `builtin_route` (x, y, yaw).
Eigen::Vector3d builtin_route_start();

/// Builds a map (OctoMap + elevation grid) from `mesh` as `incline map build`
/// does: triangles sampled at a third of `resolution_m`, voxelised, the
/// elevation flood-filled from (seed_x, seed_y). Throws MapError /
/// std::invalid_argument as those steps do.
Map build_map_from_mesh(const TriangleMesh& mesh, double resolution_m, double seed_x_m,
                        double seed_y_m);

}  // namespace incline::mapping
