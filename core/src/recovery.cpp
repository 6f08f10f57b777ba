#include "incline/core/recovery.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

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

}  // namespace incline
