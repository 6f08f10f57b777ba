#include "incline/core/motion_model.hpp"

#include <cmath>

#include <Eigen/Geometry>

namespace incline {

Pose3 sample_motion(const Pose3& pose, const Pose3& delta, const MotionParams& params, Rng& rng,
                    double* scale) {
  const double distance = delta.translation().head<2>().norm();
  const double turn = std::abs(delta.yaw());
  if (distance == 0.0 && turn == 0.0) return pose * delta;  // standing still: no noise
  const double sigma_xy = params.translation_noise * std::sqrt(distance);
  const double var_yaw = params.rotation_noise * params.rotation_noise * turn +
                         params.heading_noise_per_m * params.heading_noise_per_m * distance;
  const double s = scale != nullptr ? *scale : 1.0;
  const Eigen::Vector3d noisy_t =
      s * delta.translation() +
      Eigen::Vector3d(sigma_xy * rng.normal(), sigma_xy * rng.normal(), 0.0);
  const double yaw_noise = std::sqrt(var_yaw) * rng.normal();
  if (scale != nullptr) *scale += params.odom_scale_walk * std::sqrt(distance) * rng.normal();
  const Eigen::Quaterniond noisy_q =
      delta.rotation() * Eigen::Quaterniond(Eigen::AngleAxisd(yaw_noise, Eigen::Vector3d::UnitZ()));
  return pose * Pose3(noisy_t, noisy_q);
}

}  // namespace incline
