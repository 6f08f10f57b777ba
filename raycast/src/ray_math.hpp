#pragma once
// Per-ray arithmetic shared by the backends, written once so that both round
// the same way.

#include <algorithm>
#include <cmath>
#include <limits>

#include "incline/core/ray_caster.hpp"
#include "incline/raycast/voxel_grid.hpp"

namespace incline::raycast::detail {

inline constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

/// Normalises `d` into `unit` the one way every backend does; false for a
/// zero, NaN or infinite direction.
inline bool unit_direction(const Eigen::Vector3f& d, Eigen::Vector3f& unit) {
  const float n2 = d.squaredNorm();
  if (!(n2 > 0.0F) || !std::isfinite(n2)) return false;
  unit = d * (1.0F / std::sqrt(n2));
  return true;
}

/// A ray checked and normalised.
struct PreparedRay {
  RayStatus status{RayStatus::kInvalidRay};  ///< kHit means "trace it"
  Eigen::Vector3f direction;                 ///< unit
  VoxelKey origin_key{0, 0, 0};
};

/// Validates `ray` and finds its origin's key. Leaves status kHit for a ray
/// that must be traced, or the final status (invalid, outside map) otherwise.
inline PreparedRay prepare(const Ray& ray, const KeySpace& frame) {
  PreparedRay p;
  if (!ray.origin.allFinite() || !ray.direction.allFinite() || !(ray.max_range_m > 0.0F)) {
    return p;
  }
  if (!unit_direction(ray.direction, p.direction)) return p;
  if (!frame.key_of(ray.origin.cast<double>(), p.origin_key)) {
    p.status = RayStatus::kOriginOutsideMap;
    return p;
  }
  p.status = RayStatus::kHit;
  return p;
}

/// OctoMap castRay's max-range rule for a voxel centre, with its rounding:
/// float differences summed in double, compared with maxRange squared.
inline bool centre_within_range(const Eigen::Vector3f& centre, const Eigen::Vector3f& origin,
                                float max_range_m) {
  if (std::isinf(max_range_m)) return true;
  double d2 = 0.0;
  for (int j = 0; j < 3; ++j) {
    const float d = centre[j] - origin[j];
    d2 += static_cast<double>(d * d);
  }
  const double r = max_range_m;
  return !(d2 > r * r);
}

/// Where the unit ray (o, d) enters the axis-aligned box [lo, hi]: the
/// distance (0 when o is inside; clamped to >= 0) and |d| along the axis of
/// the face it enters through (the slab entered last), the cosine of the
/// angle between the ray and that face's normal.
struct BoxEntry {
  double range_m;
  float incidence_cos;
};
inline BoxEntry box_entry(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                          const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  double t_enter = -std::numeric_limits<double>::infinity();
  int axis = 0;
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0) continue;
    const double t = std::min((lo[a] - o[a]) / d[a], (hi[a] - o[a]) / d[a]);
    if (t > t_enter) {
      t_enter = t;
      axis = a;
    }
  }
  return {std::max(0.0, t_enter), static_cast<float>(std::abs(d[axis]))};
}

/// Interval [t_in, t_out] of the unit ray (o, d) inside [lo, hi]; false if it
/// misses the box or the box lies behind the origin.
inline bool box_interval(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                         const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double& t_in,
                         double& t_out) {
  t_in = 0.0;
  t_out = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0) {
      if (o[a] < lo[a] || o[a] > hi[a]) return false;
      continue;
    }
    double t1 = (lo[a] - o[a]) / d[a];
    double t2 = (hi[a] - o[a]) / d[a];
    if (t1 > t2) std::swap(t1, t2);
    t_in = std::max(t_in, t1);
    t_out = std::min(t_out, t2);
  }
  return t_in <= t_out;
}

/// Fills a hit result for voxel `key` entered at distance `range_m`.
/// `incidence_cos` as RayResult documents it.
inline void set_hit(RayResult& r, const KeySpace& frame, const VoxelKey& key,
                    const BoxEntry& entry) {
  r.status = RayStatus::kHit;
  r.range_m = static_cast<float>(entry.range_m);
  r.voxel_centre = frame.centre(key).cast<float>();
  r.incidence_cos = entry.incidence_cos;
}

inline void set_no_hit(RayResult& r, float max_range_m) {
  r.status = RayStatus::kNoHit;
  r.range_m = max_range_m;
  r.voxel_centre.setConstant(kNaN);
  r.incidence_cos = kNaN;
}

inline void set_origin_occupied(RayResult& r, const KeySpace& frame, const VoxelKey& key) {
  r.status = RayStatus::kOriginOccupied;
  r.range_m = 0.0F;
  r.voxel_centre = frame.centre(key).cast<float>();
  r.incidence_cos = kNaN;
}

inline void set_failed(RayResult& r, RayStatus status) {
  r.status = status;
  r.range_m = kNaN;
  r.voxel_centre.setConstant(kNaN);
  r.incidence_cos = kNaN;
}

}  // namespace incline::raycast::detail
