#pragma once
/// \file
/// Prediction (paper Eq. 3-4): the odometry step applied in each particle's
/// frame, with noise that grows with the distance and rotation travelled.

#include "incline/core/pose.hpp"
#include "incline/core/random.hpp"

namespace incline {

/// Odometry noise as a random walk: the variance added by a step grows
/// linearly with its length and turn, so the spread after a path depends on
/// the path, not on how often prediction ran (upstream MH-AMCL scales the
/// noise by each 10 ms step instead, which makes it rate-dependent:
/// reference/mh_amcl_upstream.md, B5). Stds grow with the square root of
/// the distance or turn. No motion, no noise. Defaults' reasons:
/// bench/reports/parameter-defaults.md.
struct MotionParams {
  double translation_noise{0.03};    ///< m, x and y std after 1 m travelled; choice
  double rotation_noise{0.05};       ///< rad, heading std after 1 rad turned; choice
  double heading_noise_per_m{0.02};  ///< rad, heading std after 1 m travelled; choice
  double odom_scale_error{0.0};  ///< std of each particle's odometry scale at start; 0 = trust it
  double odom_scale_walk{0.0};   ///< std of that scale's change after 1 m travelled
};

/// Applies the odometry step `delta` (base frame at t-1 -> base frame at t,
/// `odom2bf(t-1)^-1 * odom2bf(t)`) to `pose` in its own frame, with noise
/// drawn from `rng`. The z, roll and pitch of the result are provisional:
/// the filter puts the particle back on the ground afterwards.
/// `scale` is the particle's odometry scale: it multiplies the step's
/// translation, and takes its own random walk.
Pose3 sample_motion(const Pose3& pose, const Pose3& delta, const MotionParams& params, Rng& rng,
                    double* scale = nullptr);

}  // namespace incline
