#pragma once
/// \file
/// The particle set, stored as parallel arrays: the correction reads poses
/// only, the weight update touches weights only.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>
#include <vector>

#include "incline/core/pose.hpp"

namespace incline {

/// Particles of the filter (paper, section "Monte Carlo localization in
/// non-planar maps"): a 6-DoF pose in the map frame, a weight, and the hits
/// and possible hits of the last correction (Algorithm 1).
struct ParticleSet {
  std::vector<Pose3> poses;
  std::vector<double> weights;  ///< normalised: they sum to 1
  /// Each particle's guess of the odometry's distance scale (1 = exact):
  /// wheel odometry is off by a factor that persists over a run, which a
  /// random walk alone cannot follow along a corridor the scans do not fix.
  std::vector<double> odom_scales;
  std::vector<float> hits;           ///< readings that matched, last correction
  std::vector<float> possible_hits;  ///< readings used, last correction

  [[nodiscard]] std::size_t size() const { return poses.size(); }
  /// Resizes every array; new particles get weight 0 and no hits.
  void resize(std::size_t n) {
    poses.resize(n);
    weights.resize(n, 0.0);
    odom_scales.resize(n, 1.0);
    hits.resize(n, 0.0F);
    possible_hits.resize(n, 0.0F);
  }
  /// Sets every weight to 1/N.
  void set_uniform_weights() {
    const double w = poses.empty() ? 0.0 : 1.0 / static_cast<double>(poses.size());
    weights.assign(poses.size(), w);
  }
  /// Sets the weights from unnormalised log weights (one per particle),
  /// normalised in log space: the largest becomes exp(0) before scaling, so
  /// no finite set underflows; uniform when none is finite.
  void set_log_weights(std::span<const double> log_weights) {
    double max_lw = -std::numeric_limits<double>::infinity();
    for (const double lw : log_weights) max_lw = std::max(max_lw, lw);
    if (!std::isfinite(max_lw)) {
      set_uniform_weights();
      return;
    }
    double total = 0.0;
    for (std::size_t i = 0; i < weights.size(); ++i) {
      weights[i] = std::exp(log_weights[i] - max_lw);
      total += weights[i];
    }
    for (double& w : weights) w /= total;
  }
};

}  // namespace incline
