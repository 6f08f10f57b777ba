#pragma once
/// \file
/// Finding the robot again (kidnap recovery): when the quality stays low,
/// poses on a lattice around the best particle, widening on each attempt
/// that fails, are scored on each source's latest scan, thinned; the best,
/// judged against the current particles on other readings of those scans,
/// join the set as a second hypothesis when they explain the scans clearly
/// better (Localizer::recover). The current one is kept otherwise.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "incline/core/elevation_map.hpp"
#include "incline/core/pose.hpp"
#include "incline/core/random.hpp"

namespace incline {

/// When and how widely the localizer searches. Each field: its key, unit and
/// where its default comes from (bench/reports/parameter-defaults.md).
struct RecoveryParams {
  bool enabled{true};  ///< `recovery`
  /// s, `recovery_after`: a low quality on every correction for this long
  /// starts an attempt, and attempts are this far apart while they widen
  /// (after that, each failed one doubles the gap, to 16x); measured
  double after_s{0.5};
  /// `recovery_quality_drop`: a correction's quality is low when under
  /// `low_quality_threshold`, or when its source's quality averaged over
  /// about 0.3 s is under this fraction of its reference (an average that
  /// rises in about 0.5 s and falls in 5 s); 0 = the threshold only; measured
  double quality_drop{0.8};
  double radius_m{2.0};      ///< m, `recovery_radius`: the first attempt's; measured
  double max_radius_m{8.0};  ///< m, `recovery_max_radius`: each failed attempt doubles it to this
  double step_m{0.25};       ///< m, `recovery_step`: lattice spacing (grown to fit the budget)
  int yaw_bins{32};          ///< `recovery_yaw_bins`: headings per lattice point
  /// `recovery_candidates`: poses scored per attempt at most
  std::size_t max_candidates{12000};
  /// `recovery_readings`: readings of each source's latest scan that each
  /// candidate is scored on
  std::size_t readings{100};
  /// `recovery_min_readings`: a scan with fewer usable readings is no
  /// evidence either way (the Neato bag's laser, next to a wall, keeps 2-10
  /// of 361): it neither starts nor feeds a run of low quality
  std::size_t min_readings{16};
  /// nats, `recovery_margin`: a search (one near the last good pose or over
  /// the whole map) takes a pose away from the current best only when it
  /// outscores every pose near the current best by this much plus ln(poses
  /// tried), on held readings the search did not score (the prior odds
  /// against a kidnap, and the look-elsewhere cost); a search started by a
  /// mere drop of quality needs 10 at least plus that log. A few readings
  /// that fit elsewhere by chance do not move the robot; a kidnap
  /// outscores by hundreds
  double margin{3.0};
  /// Global search (`init: global`, `Localizer::reset_global`, and a
  /// recovery whose radius has passed `recovery_max_radius`): a lattice
  /// over the map's traversable ground.
  double global_step_m{0.5};  ///< m, `global_step`: its spacing (grown to fit the budget)
  int global_yaw_bins{32};    ///< `global_yaw_bins`
  /// `global_candidates`: poses of its first, coarse round at most
  std::size_t global_candidates{60000};
  /// `global_readings`: readings per source of its coarse round
  std::size_t global_readings{32};
};

/// Candidate poses and the lattice they are on.
struct Lattice {
  std::vector<Pose3> poses;
  double step_m{0.0};        ///< between neighbouring points
  double yaw_step_rad{0.0};  ///< between neighbouring headings
};

/// Poses (x, y, yaw; z, roll and pitch of `centre`, for the caller to
/// settle) on a square lattice over the disc of `radius_m` around `centre`,
/// `params.yaw_bins` headings at each point, the lattice and the headings
/// shifted by a random fraction of a step from `rng`. The spacing is
/// `params.step_m`, or more when the disc would need more than
/// `params.max_candidates` poses.
Lattice disc_candidates(const Pose3& centre, double radius_m, const RecoveryParams& params,
                        Rng& rng);

/// Poses (x, y, yaw, z the ground's; roll, pitch 0, for the caller to
/// settle) on a lattice over the traversable ground of `map` (each
/// traversable level of `levels_at`, within `map.extent()`), `params.global_yaw_bins` headings at
/// each point, shifted by `rng`. The spacing is `params.global_step_m`, or more when the ground
/// would need more than `params.global_candidates` poses. Throws std::invalid_argument when the map
/// has no extent or no traversable point on the lattice.
Lattice global_candidates(const ElevationMap& map, const RecoveryParams& params, Rng& rng);

}  // namespace incline
