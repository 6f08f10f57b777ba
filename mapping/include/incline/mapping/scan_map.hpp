#pragma once
/// \file
/// A flat occupancy map from planar scans at known poses: each beam marks the
/// cells it crosses free and the cell it ends in occupied (log-odds, as an
/// occupancy-grid mapper does without loop closure). What `incline bag map`
/// builds from a bag's odometry and scans: a map in the odometry frame, as
/// good as the odometry.

#include <vector>

#include <Eigen/Core>

#include "incline/mapping/map.hpp"

namespace incline::mapping {

struct ScanMapParams {
  double resolution_m{0.05};
  double hit_log_odds{0.85};    ///< added where a beam ends (log(0.7 / 0.3))
  double miss_log_odds{-0.4};   ///< added to each cell a beam crosses
  double occupied_above{0.85};  ///< a cell this sure or more is occupied
  double free_below{-0.4};      ///< ... this sure or less is free
  double margin_m{1.0};         ///< grid border around everything seen
  double wall_height_m{2.0};    ///< the walls the occupied cells become
  /// The most cells the grid may have (a beam of a huge range, or poses far
  /// apart, would ask for more: an error instead).
  std::size_t max_cells{400'000'000};
};

/// One beam: from `origin` to `end` in the map plane; `hit` false when the
/// beam returned nothing (its end is where the range ran out: only free).
struct PlanarBeam {
  Eigen::Vector2d origin;
  Eigen::Vector2d end;
  bool hit{true};
};

/// The Nav2 map of `beams` (occupancy only, ground at z 0, its walls from
/// `extruded_walls`). Throws std::invalid_argument for no beams, a
/// non-finite coordinate, or a grid beyond `max_cells`.
Map scan_map(const std::vector<PlanarBeam>& beams, const ScanMapParams& params = {});

}  // namespace incline::mapping
