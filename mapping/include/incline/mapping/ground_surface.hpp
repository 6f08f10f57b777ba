#pragma once
/// \file
/// The ground as a smooth surface. A voxel map turns a smooth hill into
/// 0.1 m steps, and a beam meeting a step at a grazing angle reads a range
/// the real slope does not give (the paper experiment's report measured that
/// about half of the filter's error is this). The elevation grid already
/// knows the ground's height to within a voxel, finer than the steps: these
/// functions hand that surface to the ray caster in place of the voxels it
/// replaces (`incline evaluate --backend terrain`).

#include <memory>

#include "incline/core/mesh.hpp"
#include "incline/mapping/map.hpp"
#include "incline/raycast/surface.hpp"

namespace incline::mapping {

/// Which cells the surface covers: traversable cells of one level whose
/// eight neighbours are the same (at the rim of the ground, beside walls,
/// ledges and unknown space, and where the ground has several levels, the
/// voxels stay).
[[nodiscard]] std::vector<bool> interior_ground(const ElevationGrid& grid);

/// The ground as the terrain caster traces it: triangles through the
/// centres of the traversable cells of one level at their elevation, two per 2 x 2 block
/// of traversable cells, cut as `splits_along_ae` says, one where three of
/// the four are; flat blocks of one height merged into rectangles of two
/// triangles. Blocks cut along b-d are grid patches (raycast::Surface), the
/// rest triangles: a square kilometre at 0.2 m costs about 1 GB, not 4.
/// Map frame.
[[nodiscard]] raycast::Surface terrain_surface(const ElevationGrid& grid);

/// The same surface as one triangle mesh (raycast::to_triangles).
[[nodiscard]] TriangleMesh ground_surface(const ElevationGrid& grid);

/// A copy of `tree` without the occupied voxels the surface stands for: in
/// the columns of interior ground cells (`interior_ground`), every voxel
/// whose bottom is at most half a voxel above the cell's elevation (a saved
/// elevation is quantised). Voxels above the ground (tables, roofs, walls)
/// stay. The grid and the tree must share the frame.
[[nodiscard]] std::unique_ptr<octomap::OcTree> without_ground(const octomap::OcTree& tree,
                                                              const ElevationGrid& grid);

}  // namespace incline::mapping
