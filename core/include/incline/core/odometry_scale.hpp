#pragma once
/// \file
/// Online calibration of the odometry's distance scale. Wheel odometry
/// that reads a few percent long or short (a tyre's radius, its load) moves
/// the filter by that much too wherever the scans cannot tell along-track
/// positions apart (beside one long wall, on open ground), so the track
/// runs ahead or behind by metres over a long stretch. The estimate knows
/// better wherever the scans do see along the track: its forward travel
/// divided by the odometry's, over the recent path, is the scale the
/// odometry should have had.

#include <cstddef>

namespace incline {

struct OdometryScaleParams {
  /// m, `odom_calibration`: how far back the ratio remembers (each step's
  /// weight falls by e over this distance travelled); 0 = off, the odometry
  /// is used as it reads. Measured (bench/reports/2026-12-17-defaults,
  /// "The odometry's scale").
  double memory_m{30.0};
  /// m, `odom_calibration_prior`: the ratio starts as this many metres
  /// travelled at scale 1 (forgotten like any travel), so the first short
  /// stretch moves the scale a little. Measured: 2 m learns the scale
  /// sooner (the 2D laser off the house: 25 % lower means) but lost the
  /// robot on a 0.2 m map on 2 seeds of 3 (bench/reports/
  /// 2026-12-17-defaults, "The calibrations' prior").
  double prior_m{5.0};
  double min_scale{0.8};   ///< the scale is kept in [min_scale, max_scale]; choice
  double max_scale{1.25};  ///< (a wheel's error, not a wrong estimate's)
  /// m, a step whose estimated travel differs from the scaled odometry's by
  /// more than this plus 20 % of the step is a jump of the estimate (a mode
  /// change, a recovery), not travel, and is left out; choice.
  double gate_m{0.25};
};

/// Ratio of the estimate's forward travel to the odometry's, starting from
/// a prior at 1, with exponential forgetting by distance. Where the scans
/// cannot see along the track the estimate travels as the scaled odometry
/// does, so the ratio holds its value there: only the stretches the scans
/// do constrain move it. Steps are signed forward distances in the base
/// frame at the step's start: driving backwards counts as travel too.
class OdometryScale {
 public:
  OdometryScale() : OdometryScale(OdometryScaleParams{}) {}
  explicit OdometryScale(const OdometryScaleParams& params)
      : params_(params), estimate_sum_(params.prior_m), odometry_sum_(params.prior_m) {}

  /// One step between two estimates: `estimate_m` the estimate's forward
  /// travel, `odometry_m` the raw odometry's (not scaled). Returns false
  /// when the step is left out (calibration off, standing still, not
  /// finite, or a jump: OdometryScaleParams::gate_m).
  bool add(double estimate_m, double odometry_m);
  /// The factor the odometry's translation is multiplied by (1 when off).
  [[nodiscard]] double scale() const;
  [[nodiscard]] std::size_t steps() const { return steps_; }
  [[nodiscard]] bool enabled() const { return params_.memory_m > 0.0; }

 private:
  OdometryScaleParams params_;
  double estimate_sum_;  // signed by the odometry step's direction; starts at the prior
  double odometry_sum_;
  std::size_t steps_{0};
};

}  // namespace incline
