#pragma once
/// \file
/// Renewing the particle set: the paper's reseed (section "Reseed") and
/// low-variance (systematic) resampling, and the adaptive particle count.

#include <cstddef>
#include <cstdint>

#include "incline/core/particles.hpp"

namespace incline {

/// How the set is renewed.
struct ReseedParams {
  enum class Method {
    /// The paper's reseed, the default: it is the published algorithm, it
    /// keeps the best particles untouched, and it is the more robust of the
    /// two. On the ramp test (tests/core/test_localizer.cpp, 5 seeds, 2D
    /// laser, 20 s) at the paper's fixed 0.3 Hz it gave 4.1 cm mean error
    /// against 5.2 cm for low variance; with the ESS trigger on (default),
    /// 1.08 cm against 0.95 cm; low variance also collapsed on one seed at
    /// 3 Hz with little motion noise (15 cm).
    kReseed,
    /// Low-variance (systematic) resampling over all particles
    /// (Probabilistic Robotics, table 4.4); copies after the first get the
    /// reseed noise so that the set never collapses onto one pose.
    kLowVariance,
  };
  Method method{Method::kReseed};
  /// Fraction of the particles, the lowest by weight, that are replaced
  /// (upstream `reseed_percentage_losers`; 0.9 in the paper's configs).
  double percentage_losers{0.9};
  /// Fraction of the particles, the highest by weight, that replacements are
  /// copied from (upstream `reseed_percentage_winners`; 0.03 in the configs).
  double percentage_winners{0.03};
  /// Std (m) of the x and y noise added to a copy. Upstream used
  /// init_error^2 (reference/mh_amcl_upstream.md, B4); this is stated.
  double noise_xy_m{0.02};
  /// Std (rad) of the yaw noise added to a copy.
  double noise_yaw_rad{0.01};
  /// Also reseed before the period is up when the effective sample size,
  /// 1 / sum(w^2), falls below this fraction of the particle count
  /// (adaptive resampling, Doucet et al. 2000). Not in the paper: between
  /// its 0.3 Hz reseeds the cloud drifts with the odometry error, and this
  /// trigger cut the ramp test's mean error from 3.6-5.4 cm to 1.1-1.3 cm
  /// (5 seeds). 0 = the paper's fixed rate only.
  double ess_fraction{0.1};
  /// Particle count bounds (upstream `min_particles`, `max_particles`).
  std::size_t min_particles{60};
  std::size_t max_particles{200};
  /// Count change per reseed (upstream `particles_step`).
  std::size_t particles_step{30};
  /// Below this quality the count grows by a step; above
  /// `good_quality_threshold` it shrinks by one (upstream
  /// `low_q_hypo_thereshold` 0.25, `good_hypo_thereshold` 0.5 in the configs).
  double low_quality_threshold{0.25};
  double good_quality_threshold{0.5};
};

/// The particle count for the next set, from the current count and quality,
/// clamped to [min, max].
std::size_t adapted_count(std::size_t count, double quality, const ReseedParams& params);

/// Renews `particles` into `count` particles by `params.method`, with noise
/// from streams of `seed` and `event` (one stream per new particle). Weights
/// come out uniform; hits are cleared. x, y and yaw are perturbed; the caller
/// puts particles back on the terrain.
void renew(ParticleSet& particles, std::size_t count, const ReseedParams& params,
           std::uint64_t seed, std::uint64_t event);

}  // namespace incline
