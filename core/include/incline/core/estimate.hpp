#pragma once
/// \file
/// The filter's answer: the weighted mean pose and its 6x6 covariance.

#include <vector>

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
  /// Eq. (9) over the last correction's readings with a return alone (a
  /// "no return" the map agrees with says little about where: in the open
  /// every place agrees with it); 0 when it had none
  double return_quality{0.0};
  /// The largest fraction of the last correction's returns that one
  /// particle matched (CorrectionStats::best_return_fraction)
  double scan_match{0.0};
  /// The filter's claim that the estimate can be trusted (Localizer::
  /// estimate): quality and return quality above `good_quality_threshold`
  /// on at least `recovery_min_readings` returns, and the reported mode
  /// holding 90 % of the weight with no search's newcomer competing.
  bool confident{false};
};

/// Weighted mean position, weighted circular mean of each angle (paper
/// section "Estimate"; upstream's covariance is unweighted and does not wrap,
/// reference/mh_amcl_upstream.md O5), weighted covariance. Weights need not
/// be normalised; all-zero weights count as uniform.
PoseEstimate estimate(const ParticleSet& particles);

/// One hypothesis of where the robot is: a cluster of particles.
struct Mode {
  PoseEstimate estimate;  ///< of its particles alone; quality: theirs (Eq. 9)
  double weight{0.0};     ///< the sum of its particles' normalised weights
  std::size_t particles{0};
  std::vector<std::size_t> members;  ///< its particles' indices, heaviest first
};

/// The modes of `particles`, heaviest first. Particles, heaviest first,
/// each join the first mode whose seed (its first, heaviest particle) is
/// within `radius_m` in x, y and `yaw_rad` in yaw, or seed a new one.
/// Deterministic: ties go by index.
std::vector<Mode> modes(const ParticleSet& particles, double radius_m = 0.5, double yaw_rad = 0.35);

}  // namespace incline
