#pragma once
/// \file
/// Pictures of a replay: the trajectories over the elevation map, and the
/// errors and quality over time.

#include <filesystem>
#include <vector>

#include "incline/eval/replay.hpp"
#include "incline/mapping/map.hpp"

namespace incline::eval {

/// The map (elevation colours, obstacles black, unknown grey) with the true
/// trajectory in white and the estimates in red. Throws mapping::MapError
/// when the PNG cannot be written.
void plot_trajectories(const mapping::ElevationGrid& grid, const std::vector<StampedPose>& truth,
                       const Replay& replay, const std::filesystem::path& png);

/// Three panels over time: 3D translation error (m), yaw error (rad) and
/// quality.
void plot_errors(const Metrics& metrics, const Replay& replay, const std::filesystem::path& png);

/// One row per kidnap (the paper's recovery figure): the 3D error, the
/// quality with `rules.low_quality`, and the covariance trace, from 5 s
/// before the kidnap to 20 s after, a vertical line at the kidnap.
void plot_kidnaps(const Metrics& metrics, const Replay& replay,
                  const std::vector<KidnapOutcome>& kidnaps, const KidnapRules& rules,
                  const std::filesystem::path& png);

}  // namespace incline::eval
