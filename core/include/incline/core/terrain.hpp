#pragma once
/// \file
/// Keeping particles on the ground: z from the elevation grid at (x, y), and
/// roll and pitch from the robot's inclination or from the local slope.

#include <limits>
#include <optional>

#include "incline/core/elevation_map.hpp"
#include "incline/core/pose.hpp"

namespace incline {

/// How a pose is put on the terrain.
struct TerrainParams {
  /// m, half the baseline of the slope's central differences (about half a
  /// wheelbase); choice
  double slope_half_baseline_m{0.25};
  /// z stays the initial pose's, roll = pitch = 0: the paper's planar (Nav2 AMCL) baseline
  bool planar{false};
  /// z from the ground interpolated between cell centres (ElevationMap::surface_at)
  bool interpolate{true};
};

/// The roll and pitch (rad) that align a robot heading `yaw_rad` with the
/// ground plane of slope (dz/dx, dz/dy).
Rpy attitude_on_slope(double dz_dx, double dz_dy, double yaw_rad);

/// The roll and pitch the map's ground gives a robot at (x, y) heading
/// `yaw_rad`: the slopes of `settle_on_terrain` (central differences over
/// `params.slope_half_baseline_m`), or nothing where (x, y) is not
/// traversable or an axis has neither neighbour (no slope to compare with).
/// On a map of several levels, the level nearest in height to `z_m` (NaN:
/// the first).
std::optional<Rpy> attitude_from_map(const ElevationMap& map, double x, double y, double yaw_rad,
                                     const TerrainParams& params,
                                     double z_m = std::numeric_limits<double>::quiet_NaN());

/// Puts `pose` on the ground: z = elevation at (x, y) (the nearest cell's,
/// or interpolated with `params.interpolate`; of the level nearest to the
/// pose's own z where the map has several) when the cell has a finite
/// height (B7 of reference/mh_amcl_upstream.md: any map origin
/// works); roll/pitch = `inclination` when given, else from the slope
/// around (x, y) when all four neighbours have a height. What cannot be
/// looked up keeps the pose's own value. x, y and yaw never change.
Pose3 settle_on_terrain(const Pose3& pose, const ElevationMap& map, const TerrainParams& params,
                        const std::optional<Rpy>& inclination);

}  // namespace incline
