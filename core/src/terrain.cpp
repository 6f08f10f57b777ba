#include "incline/core/terrain.hpp"

#include <cmath>

namespace incline {
namespace {

/// dz per metre along (dx, dy) around (x, y): a central difference over the
/// traversable neighbours, one-sided when only one is, 0 when neither is
/// (walls and unknown cells say nothing about the ground's slope).
/// The ground at (x, y) on the level nearest in height to z.
GroundHeight lookup(const ElevationMap& map, double x, double y, double z, bool interpolate) {
  return interpolate ? map.surface_near(x, y, z) : map.ground_near(x, y, z);
}

std::optional<double> known_slope_along(const ElevationMap& map, double x, double y, double dx,
                                        double dy, float z_here, bool interpolate) {
  const GroundHeight ahead = lookup(map, x + dx, y + dy, z_here, interpolate);
  const GroundHeight behind = lookup(map, x - dx, y - dy, z_here, interpolate);
  const bool a = ahead.status == GroundStatus::kTraversable;
  const bool b = behind.status == GroundStatus::kTraversable;
  const double h = std::hypot(dx, dy);
  if (a && b) return static_cast<double>(ahead.z_m - behind.z_m) / (2.0 * h);
  if (a) return static_cast<double>(ahead.z_m - z_here) / h;
  if (b) return static_cast<double>(z_here - behind.z_m) / h;
  return std::nullopt;
}

double slope_along(const ElevationMap& map, double x, double y, double dx, double dy, float z_here,
                   bool interpolate) {
  return known_slope_along(map, x, y, dx, dy, z_here, interpolate).value_or(0.0);
}

}  // namespace

Rpy attitude_on_slope(double dz_dx, double dz_dy, double yaw_rad) {
  // The body z axis is the ground normal n ~ (-gx, -gy, 1). In the yawed
  // frame, Ry(pitch) Rx(roll) e_z = (cos r sin p, -sin r, cos r cos p).
  const double c = std::cos(yaw_rad);
  const double s = std::sin(yaw_rad);
  const double norm = std::sqrt(dz_dx * dz_dx + dz_dy * dz_dy + 1.0);
  const double forward = -(dz_dx * c + dz_dy * s);  // n . forward * norm
  const double left = -dz_dx * s + dz_dy * c;       // -(n . left) * norm
  Rpy out;
  out.pitch_rad = std::atan(forward);
  out.roll_rad = std::asin(left / norm);
  out.yaw_rad = yaw_rad;
  return out;
}

std::optional<Rpy> attitude_from_map(const ElevationMap& map, double x, double y, double yaw_rad,
                                     const TerrainParams& params, double z_m) {
  const GroundHeight here = lookup(map, x, y, z_m, params.interpolate);
  if (here.status != GroundStatus::kTraversable) return std::nullopt;
  const double h = params.slope_half_baseline_m;
  const auto gx = known_slope_along(map, x, y, h, 0.0, here.z_m, params.interpolate);
  const auto gy = known_slope_along(map, x, y, 0.0, h, here.z_m, params.interpolate);
  if (!gx || !gy) return std::nullopt;
  return attitude_on_slope(*gx, *gy, yaw_rad);
}

Pose3 settle_on_terrain(const Pose3& pose, const ElevationMap& map, const TerrainParams& params,
                        const std::optional<Rpy>& inclination) {
  const double x = pose.x();
  const double y = pose.y();
  const Rpy rpy = pose.rpy();
  if (params.planar) return Pose3::from_xyz_rpy(x, y, pose.z(), 0.0, 0.0, rpy.yaw_rad);
  const GroundHeight here = lookup(map, x, y, pose.z(), params.interpolate);
  const double z = std::isfinite(here.z_m) ? static_cast<double>(here.z_m) : pose.z();
  double roll = rpy.roll_rad;
  double pitch = rpy.pitch_rad;
  if (inclination) {
    roll = inclination->roll_rad;
    pitch = inclination->pitch_rad;
  } else {
    if (here.status == GroundStatus::kTraversable) {
      const double h = params.slope_half_baseline_m;
      const bool i = params.interpolate;
      const Rpy a = attitude_on_slope(slope_along(map, x, y, h, 0.0, here.z_m, i),
                                      slope_along(map, x, y, 0.0, h, here.z_m, i), rpy.yaw_rad);
      roll = a.roll_rad;
      pitch = a.pitch_rad;
    }
  }
  return Pose3::from_xyz_rpy(x, y, z, roll, pitch, rpy.yaw_rad);
}

}  // namespace incline
