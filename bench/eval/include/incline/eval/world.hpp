#pragma once
/// \file
/// Worlds for the simulator: exact geometry, a mesh file or the built-in
/// procedural world that needs no files, with a route through it; and the
/// built-in voxel site that `--map builtin` names in the ray-cast commands
/// and benchmarks.

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "incline/core/mesh.hpp"

namespace octomap {
class OcTree;
}

namespace incline::eval {

/// "builtin" (`make_builtin_world`), "outdoor:SIZE_M:SEED" (a generated
/// outdoor world, outdoor_world.hpp) or a mesh file read with Assimp
/// (mapping::load_mesh). Throws MapError naming a file it cannot read,
/// std::invalid_argument naming a malformed outdoor spec.
TriangleMesh load_world(const std::string& world);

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

/// A 40 x 40 m non-planar site at `resolution_m`: rolling terrain (a solid
/// ground layer two voxels thick following z = 0.8 sin(x/6) cos(y/7)), a
/// ramp up to a raised platform, a building with four rooms, doors and a
/// flat roofless interior, a few poles and a low wall. Deterministic.
std::unique_ptr<octomap::OcTree> make_builtin_octree(double resolution_m = 0.1);

}  // namespace incline::eval
