#pragma once
/// \file
/// The filter's answer: the weighted mean pose and its 6x6 covariance.

#include <Eigen/Core>

#include "incline/core/particles.hpp"
#include "incline/core/pose.hpp"

namespace incline {

/// A pose estimate over [x, y, z, roll, pitch, yaw].
struct PoseEstimate {
  Pose3 pose;
  /// Weighted covariance over [x, y, z, roll, pitch, yaw]; angle deviations
  /// are wrapped to (-pi, pi] about the circular mean.
  Eigen::Matrix<double, 6, 6> covariance{Eigen::Matrix<double, 6, 6>::Zero()};
  double quality{0.0};  ///< Eq. (9) of the last correction
};

/// Weighted mean position, weighted circular mean of each angle (paper
/// section "Estimate"; upstream's covariance is unweighted and does not wrap,
/// reference/mh_amcl_upstream.md O5), weighted covariance. Weights need not
/// be normalised; all-zero weights count as uniform.
PoseEstimate estimate(const ParticleSet& particles);

}  // namespace incline
