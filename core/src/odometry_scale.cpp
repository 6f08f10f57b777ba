#include "incline/core/odometry_scale.hpp"

#include <algorithm>
#include <cmath>

namespace incline {

bool OdometryScale::add(double estimate_m, double odometry_m) {
  if (!enabled() || !std::isfinite(estimate_m) || !std::isfinite(odometry_m)) return false;
  const double d = std::abs(odometry_m);
  if (d < 1e-6) return false;  // standing still (or turning in place): nothing to compare
  if (std::abs(estimate_m - scale() * odometry_m) > params_.gate_m + 0.2 * d) return false;
  const double keep = std::exp(-d / params_.memory_m);
  estimate_sum_ = keep * estimate_sum_ + std::copysign(1.0, odometry_m) * estimate_m;
  odometry_sum_ = keep * odometry_sum_ + d;
  ++steps_;
  return true;
}

double OdometryScale::scale() const {
  if (!enabled()) return 1.0;
  if (!(odometry_sum_ > 0.0)) return 1.0;
  const double ratio = estimate_sum_ / odometry_sum_;
  return std::clamp(ratio, params_.min_scale, params_.max_scale);
}

}  // namespace incline
