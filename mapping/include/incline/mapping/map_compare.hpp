#pragma once
/// \file
/// How close an elevation grid is to a reference one (e.g. a map built from
/// the paper's world against the paper's own map).

#include <cstddef>

#include "incline/mapping/map.hpp"

namespace incline::mapping {

/// Agreement of two elevation grids, compared at the reference's cell centres.
struct MapComparison {
  std::size_t common_traversable{0};    ///< cells traversable in both
  double elevation_diff_median_m{0.0};  ///< |z - z_ref| over common traversable cells
  double elevation_diff_p95_m{0.0};
  double traversable_iou{0.0};  ///< |both| / |either|
  /// Occupied cells (occupancy >= 50): F1 where a cell counts as matched when
  /// the other grid has an occupied cell within one cell (8-neighbourhood).
  double occupied_f1{0.0};
  double occupied_precision{0.0};
  double occupied_recall{0.0};
};

MapComparison compare_maps(const ElevationGrid& built, const ElevationGrid& reference);

}  // namespace incline::mapping
