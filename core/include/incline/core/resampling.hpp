#pragma once
/// \file
/// Renewing the particle set: the paper's reseed (section "Reseed") and
/// low-variance (systematic) resampling, and the adaptive particle count.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "incline/core/particles.hpp"

namespace incline {

/// How the set is renewed. Each field: its unit and where its default comes
/// from (reasons and measurements: bench/reports/parameter-defaults.md, by key).
struct ReseedParams {
  enum class Method {
    /// The paper's reseed: sort, keep the best, replace the losers by noisy
    /// copies of winners. The default (paper; measured against low variance).
    kReseed,
    /// Low-variance (systematic) resampling over all particles
    /// (Probabilistic Robotics, table 4.4); copies after the first get the
    /// reseed noise so that the set never collapses onto one pose.
    kLowVariance,
  };
  Method method{Method::kReseed};
  double percentage_losers{0.9};    ///< fraction replaced, the lowest weights; paper configs
  double percentage_winners{0.03};  ///< fraction copied from, the highest; paper configs
  double noise_xy_m{0.02};          ///< m, x and y noise std of a copy; choice
  double noise_yaw_rad{0.01};       ///< rad, yaw noise std of a copy; choice
  /// Also reseed when 1 / sum(w^2) falls below this fraction of the count
  /// (0 = the paper's fixed rate only); measured
  double ess_fraction{0.1};
  std::size_t min_particles{60};       ///< count bounds; paper configs
  std::size_t max_particles{200};      ///< paper configs
  std::size_t particles_step{30};      ///< count growth per reseed at low quality; paper configs
  double low_quality_threshold{0.25};  ///< below: the count grows a step; paper configs
  double good_quality_threshold{0.5};  ///< above: it shrinks by one; paper configs
};

/// Indices of the particles sorted by weight, heaviest first; ties by index.
std::vector<std::size_t> heaviest_first(const ParticleSet& particles);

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
