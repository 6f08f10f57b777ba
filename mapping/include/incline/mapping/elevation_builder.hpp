#pragma once
/// \file
/// Building maps from what users have: a point set voxelised into an OcTree,
/// and the elevation grid flood-filled over that OcTree from a seed (paper,
/// section "Map representation").

#include <memory>
#include <optional>
#include <span>

#include <Eigen/Core>

#include "incline/core/mesh.hpp"
#include "incline/mapping/map.hpp"
#include "incline/mapping/voxelise.hpp"

namespace octomap {
class OcTree;
}

namespace incline::mapping {

/// Marks occupied, at `resolution_m`, every voxel holding a finite point
/// (NaN and inf points are skipped), then prunes. Throws
/// std::invalid_argument when no point is finite or the resolution is not > 0.
std::unique_ptr<octomap::OcTree> octree_from_points(std::span<const Eigen::Vector3f> points,
                                                    double resolution_m);

/// Parameters of the elevation flood fill (map frame, metres). The fill
/// starts at (seed_x_m, seed_y_m): without seed_z_m on the lowest ground there
/// with `robot_height_m` of headroom, with it on the highest ground at or
/// below seed_z_m (to pick the level in multi-level places).
struct ElevationBuildParams {
  double seed_x_m{0.0};            ///< m, start of the fill
  double seed_y_m{0.0};            ///< m
  std::optional<double> seed_z_m;  ///< m, picks the level; none = the lowest ground
  /// m, largest ground step between neighbouring cells the robot climbs: a
  /// 0.1 m voxel plus margin (ramps climbed, kerbs and walls not)
  double step_m{0.15};
  double clearance_m{0.1};     ///< m, obstacles rise above the ground from here ...
  double robot_height_m{1.0};  ///< m, ... to here (the robot passes under higher things)
  /// Cross a cell with no voxel when the next has ground within a step (the
  /// one-cell holes of sparse real scans; the hole gets the mean height)
  bool bridge_gaps{true};
  /// Mark as obstacles the cells beside ground more than `step_m` higher or
  /// lower (ramp sides, ledges; the paper's maps mark them so), on every
  /// level
  bool mark_drop_offs{true};
  /// Keep every level the fill reaches at one (x, y) (a deck over a road, a
  /// ramp over a passage: ElevationGrid::more_levels); off: the first level
  /// it reaches, the others cut out
  bool multi_level{true};
  /// Where ground heights are highest points (a mesh voxelised, not an
  /// OcTree's voxel tops nor a cloud's mean heights): move each free cell
  /// with free neighbours on both axes from its highest point to its
  /// centre, by half the rise the neighbours give (a cell of a 15 degree
  /// slope at 0.1 m: 1.3 cm). A cloud's mean heights are left: centred too,
  /// a lidar survey of the paper world read p95 |dz| 0.029 m against the
  /// map from its mesh, 0.023 m left (bench/reports/2026-12-23-survey-maps/).
  bool centre_heights{true};
};

/// Flood-fills the ground of `voxels` from the seed. Grid cells are the
/// voxel columns over the bounding box of the occupied voxels. A neighbour
/// cell is accepted when it has a ground surface (the top of an occupied
/// voxel with free space above) within `step_m` of the current cell's; it is
/// an obstacle (occupied, with the elevation of its ground, and the fill goes
/// on under it) when something occupied rises into [ground + clearance,
/// ground + robot height]; a column that is solid at the current level (a
/// wall) is an obstacle at the current elevation where the fill stops.
/// Obstacles never change elevation. Where the fill reaches a settled cell
/// on ground more than `step_m` from its first level, that ground is
/// another level of the cell (`multi_level`), which the fill walks on too;
/// the heights are centred (`centre_heights`) on first levels only. Cells the fill does
/// not reach are unknown (NaN elevation, occupancy kUnknown). Throws
/// std::invalid_argument naming the seed when it is off the map, has no
/// ground, or stands inside an obstacle. A ground voxel's height is the
/// surface height in it (`OccupiedVoxels::surface_z_m`: a mesh's highest point, a cloud's mean), or
/// its top face where that is unknown. Memory: the grid and one index per cell, beside `voxels`.
ElevationGrid build_elevation(const OccupiedVoxels& voxels, const ElevationBuildParams& params);

/// The same over the occupied voxels of `tree`, the ground at voxel tops.
ElevationGrid build_elevation(const octomap::OcTree& tree, const ElevationBuildParams& params);

/// A whole map, as `incline map build` makes it: the elevation flood-filled
/// over `voxels` with `params`, and the OcTree of the same voxels. Throws
/// what `build_elevation` and `octree_from_voxels` throw.
Map build_map(OccupiedVoxels voxels, const ElevationBuildParams& params);

/// The same from a point set voxelised at `resolution_m` (voxelise_points).
Map build_map(std::span<const Eigen::Vector3f> points, double resolution_m,
              const ElevationBuildParams& params);

/// Builds a map (OctoMap + elevation grid) from `mesh` as `incline map build`
/// does: triangles voxelised exactly at `resolution_m` (voxelise_triangles),
/// the elevation flood-filled from (seed_x, seed_y). Throws
/// std::invalid_argument as those steps do.
Map build_map_from_mesh(const TriangleMesh& mesh, double resolution_m, double seed_x_m,
                        double seed_y_m);

}  // namespace incline::mapping
