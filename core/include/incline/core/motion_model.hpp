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
/// reference/mh_amcl_upstream.md, B5). No motion, no noise.
struct MotionParams {
  /// Position std (m) in each of the robot's x and y after 1 m travelled; it
  /// grows with the square root of the distance. Default: several times the
  /// 3-5 % odometry drift of the test worlds over one correction period.
  double translation_noise{0.03};
  /// Heading std (rad) after turning 1 rad; grows with the square root of
  /// the turn.
  double rotation_noise{0.05};
  /// Heading std (rad) after 1 m travelled (wheel slip, drift).
  double heading_noise_per_m{0.02};
  /// Std of each particle's odometry distance scale when the filter starts
  /// (0 = trust the odometry's scale).
  double odom_scale_error{0.0};
  /// Std of the change of a particle's scale after 1 m travelled (grows
  /// with the square root of the distance), so that the scales stay diverse.
  double odom_scale_walk{0.0};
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
