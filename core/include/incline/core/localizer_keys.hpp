#pragma once
/// \file
/// The keys of `LocalizerParams`, listed once. `LocalizerParams::validate`
/// checks every value against its key's rule from this table; the
/// configuration file (mapping/localizer_config.hpp) reads and writes the
/// same keys from it. A new parameter is one line here (and its field).

#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "incline/core/localizer.hpp"

namespace incline::keys {

/// What a number must be: finite, within [lo, hi] (each end open or not);
/// `what` is the message's end ("must be ...").
struct Rule {
  double lo;
  double hi;
  bool lo_open;
  bool hi_open;
  const char* what;
  [[nodiscard]] bool holds(double v) const {
    return v == v && v > -std::numeric_limits<double>::infinity() &&
           v < std::numeric_limits<double>::infinity() && (lo_open ? v > lo : v >= lo) &&
           (hi_open ? v < hi : v <= hi);
  }
};

inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr Rule kFinite{-kInf, kInf, true, true, "must be finite"};
inline constexpr Rule kNonNegative{0.0, kInf, false, true, "must be a finite number >= 0"};
inline constexpr Rule kPositive{0.0, kInf, true, true, "must be > 0"};
inline constexpr Rule kPositiveRate{0.0, kInf, true, true, "must be a finite number > 0"};
inline constexpr Rule kFraction{0.0, 1.0, false, false, "must be in [0, 1]"};
inline constexpr Rule kOpenFraction{0.0, 1.0, true, true, "must be in (0, 1)"};
inline constexpr Rule kPositiveFraction{0.0, 1.0, true, false, "must be in (0, 1]"};

/// Calls the visitor once per key of `p` (a LocalizerParams, const or not),
/// in file order:
///   v.number(key, double&, Rule)          a real number
///   v.count(key, std::size_t&, lo, hi)    a whole number in [lo, hi]
///   v.integer(key, int&, lo, hi)          the same, stored as int
///   v.seed(key, std::uint64_t&)           a whole number >= 0
///   v.flag(key, bool&)
///   v.text(key, std::string&)
///   v.choice(key, Enum&, {{name, value}, ...})
///   v.pose(key, Pose3&)                   {x, y, z, roll, pitch, yaw}
///   v.sources(key, std::vector<SourceParams>&)   see visit_source_keys
/// Defaults and units are documented on the fields themselves.
template <class Params, class Visitor>
void visit_localizer_keys(Params& p, Visitor& v) {
  v.seed("seed", p.seed);
  v.text("backend", p.backend);
  v.text("base_frame", p.base_frame);
  v.text("odom_frame", p.odom_frame);
  v.integer("threads", p.threads, 0, 4096);
  v.count("max_particles", p.reseed.max_particles, 1, 1000000);
  v.count("min_particles", p.reseed.min_particles, 1, 1000000);
  v.count("particles_step", p.reseed.particles_step, 0, 1000000);
  v.choice("init", p.init,
           std::vector<std::pair<std::string, LocalizerParams::Init>>{
               {"pose", LocalizerParams::Init::kPose}, {"global", LocalizerParams::Init::kGlobal}});
  v.pose("init_pose", p.init_pose);
  v.number("init_error_x", p.init_error_x, kNonNegative);
  v.number("init_error_y", p.init_error_y, kNonNegative);
  v.number("init_error_yaw", p.init_error_yaw, kNonNegative);
  v.count("init_particles", p.init_particles, 0, 1000000);
  v.number("translation_noise", p.motion.translation_noise, kNonNegative);
  v.number("rotation_noise", p.motion.rotation_noise, kNonNegative);
  v.number("heading_noise_per_m", p.motion.heading_noise_per_m, kNonNegative);
  v.number("odom_scale_error", p.motion.odom_scale_error, kNonNegative);
  v.number("odom_scale_walk", p.motion.odom_scale_walk, kNonNegative);
  v.number("odom_calibration", p.odom_calibration.memory_m, kNonNegative);
  v.number("odom_calibration_prior", p.odom_calibration.prior_m, kPositive);
  v.number("odom_heading_calibration", p.odom_heading_calibration.memory_m, kNonNegative);
  v.number("odom_heading_calibration_prior", p.odom_heading_calibration.prior_m, kPositive);
  v.number("slope_half_baseline", p.terrain.slope_half_baseline_m, kPositive);
  v.flag("planar", p.terrain.planar);
  v.flag("interpolate_ground", p.terrain.interpolate);
  v.number("likelihood_floor", p.beam_model.likelihood_floor, kOpenFraction);
  v.number("hit_threshold_sigmas", p.beam_model.hit_threshold_sigmas, kPositive);
  v.number("surface_offset", p.beam_model.surface_offset_m,
           Rule{-1.0, 1.0, true, true, "must be a finite number of metres, |x| < 1"});
  v.number("incidence_position_sigma", p.beam_model.incidence_position_sigma_m, kNonNegative);
  v.number("incidence_tilt_sigma", p.beam_model.incidence_tilt_sigma_rad, kNonNegative);
  v.choice("reseed_method", p.reseed.method,
           std::vector<std::pair<std::string, ReseedParams::Method>>{
               {"reseed", ReseedParams::Method::kReseed},
               {"low_variance", ReseedParams::Method::kLowVariance}});
  v.number("reseed_percentage_losers", p.reseed.percentage_losers, kFraction);
  v.number("reseed_percentage_winners", p.reseed.percentage_winners, kPositiveFraction);
  v.number("reseed_noise_xy", p.reseed.noise_xy_m, kNonNegative);
  v.number("reseed_noise_yaw", p.reseed.noise_yaw_rad, kNonNegative);
  v.number("reseed_ess_fraction", p.reseed.ess_fraction, kFraction);
  v.number("low_quality_threshold", p.reseed.low_quality_threshold, kFinite);
  v.number("good_quality_threshold", p.reseed.good_quality_threshold, kFinite);
  v.flag("recovery", p.recovery.enabled);
  v.number("recovery_after", p.recovery.after_s, kNonNegative);
  v.number("recovery_quality_drop", p.recovery.quality_drop, kFraction);
  v.number("recovery_radius", p.recovery.radius_m, kPositive);
  v.number("recovery_max_radius", p.recovery.max_radius_m, kPositive);
  v.number("recovery_step", p.recovery.step_m, kPositive);
  v.integer("recovery_yaw_bins", p.recovery.yaw_bins, 1, 3600);
  v.count("recovery_candidates", p.recovery.max_candidates, 1, 1000000);
  v.count("recovery_readings", p.recovery.readings, 1, 100000);
  v.count("recovery_min_readings", p.recovery.min_readings, 0, 100000);
  v.number("recovery_margin", p.recovery.margin, kNonNegative);
  v.number("global_step", p.recovery.global_step_m, kPositive);
  v.integer("global_yaw_bins", p.recovery.global_yaw_bins, 1, 3600);
  v.count("global_candidates", p.recovery.global_candidates, 1, 10000000);
  v.count("global_readings", p.recovery.global_readings, 1, 100000);
  v.number("predict_rate", p.predict_rate_hz, kPositiveRate);
  v.number("correct_rate", p.correct_rate_hz, kPositiveRate);
  v.number("reseed_rate", p.reseed_rate_hz, kPositiveRate);
  v.number("max_input_age", p.max_input_age_s, kPositiveRate);
  v.number("max_odometry_speed", p.max_odometry_speed_mps, kPositiveRate);
  v.number("min_scan_match", p.min_scan_match, kFraction);
  v.number("inclination_window", p.inclination_window_s, kNonNegative);
  v.number("tilt_search_step", p.tilt_search_step_rad,
           Rule{0.0, 0.1, false, false, "must be in [0, 0.1] rad"});
  v.number("slope_sigma", p.slope_sigma_rad, Rule{0.0, 1.0, false, false, "must be in [0, 1] rad"});
  v.sources("correction_sources", p.sources);
}

/// The keys of one correction source (`correction_sources.<name>.<key>`),
/// as `visit_localizer_keys`.
template <class Source, class Visitor>
void visit_source_keys(Source& s, Visitor& v) {
  v.choice(
      "type", s.type,
      std::vector<std::pair<std::string, SourceParams::Type>>{
          {"laser", SourceParams::Type::kLaser}, {"pointcloud", SourceParams::Type::kPointCloud}});
  v.text("topic", s.topic);
  v.number("distance_perception_error", s.distance_perception_error, kPositive);
  v.number("max_perception_distance", s.max_perception_distance,
           Rule{0.0, kInf, true, true, "must be > 0 and finite"});
  v.number("min_perception_distance", s.min_perception_distance, kNonNegative);
  v.integer("point_step", s.point_step, 1, 1000000);
  v.number("voxel_size_m", s.voxel_size_m, Rule{0.0, 100.0, false, false, "must be in [0, 100] m"});
  v.integer("max_readings", s.max_readings, 0, 100000000);
  v.number("effective_readings", s.effective_readings,
           Rule{0.0, kInf, false, true, "must be >= 0"});
  v.flag("use_no_return", s.use_no_return);
}

}  // namespace incline::keys
