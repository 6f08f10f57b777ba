#include "incline/core/estimate.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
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

std::vector<Mode> modes(const ParticleSet& particles, double radius_m, double yaw_rad) {
  const std::size_t n = particles.size();
  double total = 0.0;
  for (const double w : particles.weights) total += w;
  const auto weight = [&](std::size_t i) {
    return total > 0.0 ? particles.weights[i] / total : 1.0 / static_cast<double>(n);
  };
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return weight(a) > weight(b); });
  std::vector<std::size_t> seeds;
  std::vector<std::vector<std::size_t>> members;
  for (const std::size_t i : order) {
    const Pose3& p = particles.poses[i];
    std::size_t m = 0;
    for (; m < seeds.size(); ++m) {
      const Pose3& s = particles.poses[seeds[m]];
      if ((p.translation() - s.translation()).head<2>().norm() <= radius_m &&
          std::abs(wrap_angle(p.yaw() - s.yaw())) <= yaw_rad) {
        break;
      }
    }
    if (m == seeds.size()) {
      seeds.push_back(i);
      members.emplace_back();
    }
    members[m].push_back(i);
  }
  std::vector<Mode> out;
  for (const std::vector<std::size_t>& idx : members) {
    ParticleSet part;
    for (const std::size_t i : idx) {
      part.poses.push_back(particles.poses[i]);
      part.weights.push_back(weight(i));
      part.hits.push_back(i < particles.hits.size() ? particles.hits[i] : 0.0F);
      part.possible_hits.push_back(i < particles.possible_hits.size() ? particles.possible_hits[i]
                                                                      : 0.0F);
    }
    Mode mode;
    for (const double w : part.weights) mode.weight += w;
    mode.particles = idx.size();
    mode.members = idx;
    mode.estimate = estimate(part);
    out.push_back(std::move(mode));
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const Mode& a, const Mode& b) { return a.weight > b.weight; });
  return out;
}

}  // namespace incline
