#include "incline/core/estimate.hpp"

#include <cmath>
#include <vector>

#include "incline/core/correction.hpp"

namespace incline {

PoseEstimate estimate(const ParticleSet& particles) {
  PoseEstimate out;
  const std::size_t n = particles.size();
  if (n == 0) return out;
  double total = 0.0;
  for (const double w : particles.weights) total += w;
  const bool uniform = !(total > 0.0);
  const auto weight = [&](std::size_t i) {
    return uniform ? 1.0 / static_cast<double>(n) : particles.weights[i] / total;
  };
  Eigen::Matrix<double, 6, 1> mean = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Vector3d sin_sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d cos_sum = Eigen::Vector3d::Zero();
  std::vector<Eigen::Matrix<double, 6, 1>> states(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Pose3& p = particles.poses[i];
    const Rpy rpy = p.rpy();
    states[i] << p.x(), p.y(), p.z(), rpy.roll_rad, rpy.pitch_rad, rpy.yaw_rad;
    const double w = weight(i);
    mean.head<3>() += w * p.translation();
    for (int a = 0; a < 3; ++a) {
      sin_sum[a] += w * std::sin(states[i][3 + a]);
      cos_sum[a] += w * std::cos(states[i][3 + a]);
    }
  }
  for (int a = 0; a < 3; ++a) mean[3 + a] = std::atan2(sin_sum[a], cos_sum[a]);
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Matrix<double, 6, 1> d = states[i] - mean;
    for (int a = 3; a < 6; ++a) d[a] = wrap_angle(d[a]);
    out.covariance += weight(i) * d * d.transpose();
  }
  out.pose = Pose3::from_xyz_rpy(mean[0], mean[1], mean[2], mean[3], mean[4], mean[5]);
  out.quality = quality(particles);
  return out;
}

}  // namespace incline
