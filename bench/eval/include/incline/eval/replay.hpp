#pragma once
/// \file
/// Replaying a run through the localizer, as fast as the CPU allows, and
/// scoring the estimates against the ground truth.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "incline/core/elevation_map.hpp"
#include "incline/core/localizer.hpp"
#include "incline/core/ray_caster.hpp"
#include "incline/eval/run.hpp"

namespace incline::eval {

/// The filter's state after one correction.
struct Step {
  double stamp_s{0.0};  ///< the odometry time the particles are at
  Pose3 pose;
  double quality{0.0};
  double covariance_trace{0.0};  ///< of the 6x6 covariance (m^2 and rad^2 mixed, as upstream)
  std::size_t particles{0};
  std::size_t rays{0};
  double correct_ms{0.0};
  std::string sensor;
  std::size_t modes{1};        ///< Localizer::modes, the hypotheses kept
  double return_quality{0.0};  ///< PoseEstimate::return_quality
  bool confident{false};       ///< PoseEstimate::confident
  double odometry_scale{1.0};  ///< Localizer::odometry_scale, as calibrated so far
  double scan_match{0.0};      ///< PoseEstimate::scan_match
  double turn_scale{1.0};      ///< Localizer::odometry_heading, as calibrated so far
  double heading_drift_rad_per_m{0.0};
};

/// What a replay produced.
struct Replay {
  std::vector<Step> steps;
  PhaseTimes timings;
  std::vector<double> correct_ms;  ///< every correction, in order
  std::vector<double> predict_ms;
  std::vector<double> reseed_ms;
  std::vector<double> recoveries_s;  ///< odometry times of the recoveries (Localizer::recoveries)
  std::size_t recovery_searches{0};  ///< Localizer::recovery_searches
  std::vector<double> recover_ms;    ///< every recovery or global search, in order
  std::vector<Mode> final_modes;     ///< the hypotheses at the end
  double odometry_scale{1.0};        ///< the calibrated odometry scale at the end
  double turn_scale{1.0};            ///< the calibrated turn scale at the end
  double heading_drift_rad_per_m{0.0};  ///< the calibrated heading drift at the end
  double wall_s{0.0};                   ///< replay time, excluding loading the scans' files
  double duration_s{0.0};               ///< the run's span of odometry time
  std::size_t rejected{0};
  std::vector<std::string> rejections;       ///< the first few reasons
  std::vector<std::string> ignored_sensors;  ///< run sensors with no configured source
};

/// Feeds odometry, IMU and scans to a localizer in time order (odometry
/// before the others at equal stamps). `progress(fraction)` is called now and
/// then. Scans of sensors the configuration does not name are ignored (and
/// listed). Throws what the localizer throws for a sensor of the wrong type.
Replay replay(const Run& run, const ScanSource& scans, const RayCaster& caster,
              const ElevationMap& ground, const LocalizerParams& params,
              const std::function<void(double)>& progress = {});

/// Error statistics of one quantity.
struct ErrorStats {
  double mean{0.0}, rmse{0.0}, p95{0.0}, max{0.0};
};

/// One estimate against the truth at its stamp.
struct StepError {
  double stamp_s;
  double translation_2d_m, translation_3d_m, yaw_rad, roll_rad, pitch_rad;
};

/// The paper's metrics, done right (reference/mh_amcl_upstream.md, section 10):
/// ground truth interpolated at each estimate's stamp, 2D and 3D translation,
/// wrapped yaw, roll and pitch; no offset absorbed, no rows dropped.
struct Metrics {
  std::size_t samples{0};
  ErrorStats translation_2d, translation_3d, yaw, roll, pitch;
  double quality_mean{0.0};
  double covariance_trace_mean{0.0};
  ErrorStats correct_ms, predict_ms, reseed_ms;
  double realtime_factor{0.0};  ///< run duration / replay wall time
  std::vector<StepError> errors;
};

/// Scores `replay` against `truth`: estimates outside its span, and those in
/// the first `settle_s` seconds of the run (the filter converging from its
/// initial offset), are left out of the statistics.
Metrics score(const Replay& replay, const std::vector<StampedPose>& truth, double settle_s = 0.0);

/// How the filter noticed a kidnap and found the robot again.
struct KidnapOutcome {
  double stamp_s{0.0};  ///< when the robot was carried
  /// Data time from the kidnap until the first correction whose quality is
  /// below the threshold; nothing when none is before the next kidnap.
  std::optional<double> detect_quality_s;
  /// ... until the covariance trace exceeds `trace_factor` times its median
  /// over the `trace_window_s` before the kidnap.
  std::optional<double> detect_trace_s;
  /// ... until the error is under `recovered_m` and stays there for
  /// `recovered_hold_s` (within the time to the next kidnap or the end).
  std::optional<double> recovery_s;
  double error_after_m{0.0};  ///< of the first estimate after the kidnap
};

/// The rules `score_kidnaps` measures by.
struct KidnapRules {
  double low_quality{0.25};  ///< LocalizerParams::reseed.low_quality_threshold
  double trace_factor{3.0};
  double trace_window_s{10.0};
  double recovered_m{0.2};
  double recovered_hold_s{2.0};
};

/// Detection and recovery of each kidnap at `stamps_s` (ascending), from the
/// replay's steps and the truth. Throws std::invalid_argument for a kidnap
/// outside the replay's span: there is nothing to measure it by.
std::vector<KidnapOutcome> score_kidnaps(const Replay& replay,
                                         const std::vector<StampedPose>& truth,
                                         const std::vector<double>& stamps_s,
                                         const KidnapRules& rules = {});

/// The fraction of the replay's estimates (within the truth's span) that
/// claim to be right (PoseEstimate::confident) while the 3D error is above
/// `off_m`: the filter saying it knows where it is when it does not. Throws
/// std::invalid_argument when no estimate is within the truth's span.
double false_confidence(const Replay& replay, const std::vector<StampedPose>& truth,
                        double off_m = 0.5);
/// The same for Eq. (9) alone: quality above `good_quality` while the 3D
/// error is above `off_m` (a fit, not a claim: in the open a wrong place
/// fits a scan of "no return" as well as the right one).
double false_good_quality(const Replay& replay, const std::vector<StampedPose>& truth,
                          double good_quality, double off_m = 0.5);

/// Data time from the truth's start until the estimate is within `max_m`
/// (3D) and `max_yaw_rad` of the truth and stays there for the rest of the
/// replay (global localization's `global_converged_s`); nothing if it never
/// settles so. Throws std::invalid_argument when no estimate is within the
/// truth's span.
std::optional<double> converged_after(const Replay& replay, const std::vector<StampedPose>& truth,
                                      double max_m = 0.3, double max_yaw_rad = 0.1);

/// Statistics of `values` (all zero when empty).
ErrorStats stats(std::vector<double> values);

}  // namespace incline::eval
