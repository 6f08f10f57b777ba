#pragma once
/// \file
/// Online calibration of the odometry's heading. Wheel odometry turns by
/// the wrong amount in two systematic ways (Borenstein's UMBmark names
/// them): a wheelbase that is off scales every turn, and wheels of unequal
/// radius bend a straight run into an arc, a heading drift per metre. Where
/// the scans hold the heading neither matters; where they cannot (open
/// ground, a hilltop the laser passes over) the estimate turns as the
/// odometry does and the track bends away by the drift times the distance
/// squared. The estimate knows better wherever the scans see: fit its yaw
/// change, step by step, as `turn_scale` times the odometry's yaw change
/// plus `drift` times the odometry's forward travel.

#include <cstddef>

namespace incline {

struct OdometryHeadingParams {
  /// m, `odom_heading_calibration`: how far back the fit remembers (each
  /// step's weight falls by e over this distance travelled, a radian turned
  /// counting as a metre); 0 = off, the odometry's heading is used as it
  /// reads. Measured (bench/reports/2026-12-17-defaults, "The odometry's
  /// heading").
  double memory_m{30.0};
  /// m, `odom_heading_calibration_prior`: the fit starts as this many
  /// metres driven straight without drift and as many radians turned at
  /// scale 1 (forgotten like any travel); measured with the scale's prior.
  double prior_m{5.0};
  double min_turn_scale{0.8};  ///< the turn scale is kept in [min, max]; choice
  double max_turn_scale{1.25};
  /// rad/m, the drift is kept within +-this (2 deg/m: a wheel's error, not
  /// a wrong estimate's); choice.
  double max_drift_rad_per_m{0.035};
  /// rad, a step whose estimated yaw change differs from the calibrated
  /// odometry's by more than this plus 20 % of the step's turn is a jump
  /// of the estimate (a recovery, a mode change), not travel; choice.
  double gate_rad{0.05};
};

/// The fit behind OdometryHeadingParams: weighted least squares of the
/// estimate's yaw change y on the odometry's yaw change t and forward travel
/// d, y = turn_scale t + drift d, each step weighted by the inverse of its
/// size (|d| + |t| x 1 m/rad) so that the fit is a ratio of totals, as the
/// distance scale's is: a straight stretch gives drift = its yaw change over
/// its length, a turn in place turn_scale = the estimate's turn over the
/// odometry's. Where the scans cannot see, the estimate turns as the
/// calibrated odometry does and the fit holds its values.
class OdometryHeading {
 public:
  OdometryHeading() : OdometryHeading(OdometryHeadingParams{}) {}
  explicit OdometryHeading(const OdometryHeadingParams& params);

  /// One step between two estimates: `estimate_yaw_rad` the estimate's yaw
  /// change, `odometry_yaw_rad` and `odometry_m` the raw odometry's yaw
  /// change and signed forward travel. Returns false when the step is left
  /// out (calibration off, standing still, not finite, or a jump:
  /// OdometryHeadingParams::gate_rad).
  bool add(double estimate_yaw_rad, double odometry_yaw_rad, double odometry_m);
  /// The yaw change the odometry should have read for a raw step.
  [[nodiscard]] double corrected_yaw(double odometry_yaw_rad, double odometry_m) const {
    return turn_scale() * odometry_yaw_rad + drift_rad_per_m() * odometry_m;
  }
  [[nodiscard]] double turn_scale() const { return turn_scale_; }
  [[nodiscard]] double drift_rad_per_m() const { return drift_; }
  [[nodiscard]] std::size_t steps() const { return steps_; }
  [[nodiscard]] bool enabled() const { return params_.memory_m > 0.0; }

 private:
  void solve();

  OdometryHeadingParams params_;
  // Weighted normal equations: [stt std; std sdd] [scale; drift] = [sty; sdy].
  double stt_;
  double std_{0.0};
  double sdd_;
  double sty_;
  double sdy_{0.0};
  double turn_scale_{1.0};
  double drift_{0.0};
  std::size_t steps_{0};
};

}  // namespace incline
