#include "incline/core/odometry_heading.hpp"

#include <algorithm>
#include <cmath>

namespace incline {

namespace {
// How many metres of travel a radian of turn weighs as, in a step's size
// (its weight and its forgetting); choice: a turn at the simulator's
// 0.8 rad/s and 1 m/s cruise sit on the same footing.
constexpr double kTurnLength_m = 1.0;
}  // namespace

OdometryHeading::OdometryHeading(const OdometryHeadingParams& params)
    : params_(params),
      // The prior: prior_m radians turned in place at scale 1 (weight
      // 1 / (t x 1 m/rad) per unit t^2: stt = t / 1 m, sty the same) and
      // prior_m metres straight without drift (sdd = d, sdy = 0).
      stt_(params.prior_m / kTurnLength_m),
      sdd_(params.prior_m),
      sty_(params.prior_m / kTurnLength_m) {}

bool OdometryHeading::add(double estimate_yaw_rad, double odometry_yaw_rad, double odometry_m) {
  if (!enabled() || !std::isfinite(estimate_yaw_rad) || !std::isfinite(odometry_yaw_rad) ||
      !std::isfinite(odometry_m)) {
    return false;
  }
  const double size = std::abs(odometry_m) + kTurnLength_m * std::abs(odometry_yaw_rad);
  if (size < 1e-6) return false;  // standing still: nothing to compare
  const double expected = corrected_yaw(odometry_yaw_rad, odometry_m);
  if (std::abs(estimate_yaw_rad - expected) > params_.gate_rad + 0.2 * std::abs(odometry_yaw_rad)) {
    return false;
  }
  const double keep = std::exp(-size / params_.memory_m);
  const double w = 1.0 / size;
  stt_ = keep * stt_ + w * odometry_yaw_rad * odometry_yaw_rad;
  std_ = keep * std_ + w * odometry_yaw_rad * odometry_m;
  sdd_ = keep * sdd_ + w * odometry_m * odometry_m;
  sty_ = keep * sty_ + w * odometry_yaw_rad * estimate_yaw_rad;
  sdy_ = keep * sdy_ + w * odometry_m * estimate_yaw_rad;
  ++steps_;
  solve();
  return true;
}

void OdometryHeading::solve() {
  const double det = stt_ * sdd_ - std_ * std_;
  // Both sums carry travel of their own kind, so the matrix is well
  // conditioned unless one kind has been forgotten entirely: keep the
  // values then.
  if (!(det > 1e-12 * stt_ * sdd_) || !(stt_ > 0.0) || !(sdd_ > 0.0)) return;
  const double scale = (sdd_ * sty_ - std_ * sdy_) / det;
  const double drift = (stt_ * sdy_ - std_ * sty_) / det;
  if (!std::isfinite(scale) || !std::isfinite(drift)) return;
  turn_scale_ = std::clamp(scale, params_.min_turn_scale, params_.max_turn_scale);
  drift_ = std::clamp(drift, -params_.max_drift_rad_per_m, params_.max_drift_rad_per_m);
}

}  // namespace incline
