#include "incline/core/recovery.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <utility>

namespace incline {

Lattice disc_candidates(const Pose3& centre, double radius_m, const RecoveryParams& params,
                        Rng& rng) {
  const auto bins = static_cast<std::size_t>(std::max(params.yaw_bins, 1));
  const std::size_t budget = std::max<std::size_t>(params.max_candidates / bins, 1);
  // Points on a lattice of spacing s inside the disc: about pi r^2 / s^2.
  const double area = std::numbers::pi * radius_m * radius_m;
  const double step = std::max(params.step_m, std::sqrt(area / static_cast<double>(budget)));
  const double ox = rng.uniform(-0.5, 0.5) * step;
  const double oy = rng.uniform(-0.5, 0.5) * step;
  const double bin = 2.0 * std::numbers::pi / static_cast<double>(bins);
  const double oyaw = rng.uniform(-0.5, 0.5) * bin;
  const Rpy rpy = centre.rpy();
  const auto half = static_cast<long>(std::ceil(radius_m / step)) + 1;
  Lattice out;
  out.step_m = step;
  out.yaw_step_rad = bin;
  for (long i = -half; i <= half; ++i) {
    for (long j = -half; j <= half; ++j) {
      const double dx = static_cast<double>(i) * step + ox;
      const double dy = static_cast<double>(j) * step + oy;
      if (dx * dx + dy * dy > radius_m * radius_m) continue;
      for (std::size_t b = 0; b < bins; ++b) {
        const double yaw = rpy.yaw_rad + oyaw + static_cast<double>(b) * bin;
        out.poses.push_back(Pose3::from_xyz_rpy(centre.x() + dx, centre.y() + dy, centre.z(),
                                                rpy.roll_rad, rpy.pitch_rad, wrap_angle(yaw)));
      }
    }
  }
  return out;
}

namespace {

/// The traversable points of a lattice of spacing `step` over `e`, offset by
/// (ox, oy) fractions of a step: (x, y, ground height), one per traversable
/// level.
std::vector<Eigen::Vector3d> traversable_points(const ElevationMap& map, const Extent& e,
                                                double step, double ox, double oy) {
  std::vector<Eigen::Vector3d> out;
  for (double y = e.y_min + (0.5 + oy) * step; y < e.y_max; y += step) {
    for (double x = e.x_min + (0.5 + ox) * step; x < e.x_max; x += step) {
      for (const GroundHeight& g : map.levels_at(x, y)) {
        if (g.status == GroundStatus::kTraversable) out.emplace_back(x, y, g.z_m);
      }
    }
  }
  return out;
}

}  // namespace

Lattice global_candidates(const ElevationMap& map, const RecoveryParams& params, Rng& rng) {
  const std::optional<Extent> e = map.extent();
  if (!e) throw std::invalid_argument("global localization needs a map with an extent");
  const auto bins = static_cast<std::size_t>(std::max(params.global_yaw_bins, 1));
  const std::size_t budget = std::max<std::size_t>(params.global_candidates / bins, 1);
  const double ox = rng.uniform(-0.5, 0.5);
  const double oy = rng.uniform(-0.5, 0.5);
  const double bin = 2.0 * std::numbers::pi / static_cast<double>(bins);
  const double oyaw = rng.uniform(-0.5, 0.5) * bin;
  // The spacing that fits the budget: from the area of the box, then from
  // the traversable points the first try found.
  const double area = (e->x_max - e->x_min) * (e->y_max - e->y_min);
  double step =
      std::max(params.global_step_m, std::sqrt(area / (100.0 * static_cast<double>(budget))));
  std::vector<Eigen::Vector3d> points = traversable_points(map, *e, step, ox, oy);
  if (points.size() > budget) {
    step *= std::sqrt(static_cast<double>(points.size()) / static_cast<double>(budget));
    points = traversable_points(map, *e, step, ox, oy);
  }
  if (points.empty()) {
    throw std::invalid_argument("global localization: the map has no traversable ground");
  }
  Lattice out;
  out.step_m = step;
  out.yaw_step_rad = bin;
  out.poses.reserve(points.size() * bins);
  for (const Eigen::Vector3d& p : points) {
    for (std::size_t b = 0; b < bins; ++b) {
      out.poses.push_back(
          Pose3::from_xyz_rpy(p.x(), p.y(), p.z(), 0.0, 0.0,
                              wrap_angle(oyaw + static_cast<double>(b) * bin - std::numbers::pi)));
    }
  }
  return out;
}

}  // namespace incline
