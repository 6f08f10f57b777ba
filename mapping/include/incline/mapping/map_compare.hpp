#pragma once
/// \file
/// How close an elevation grid is to a reference one (e.g. a map built from
/// the paper's world against the paper's own map).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <vector>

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

/// What a comparison leaves out.
struct CompareOptions {
  /// Occupied cells within this many cells of the reference grid's edge
  /// (and built cells outside the reference) are left out of the occupied
  /// F1. The paper's simple_uneven_house map draws 1-3 cell lines along its
  /// own borders where its world has nothing (about 1,500 of its 6,916
  /// occupied cells); 3 leaves them out.
  int reference_border_cells{0};
};

MapComparison compare_maps(const ElevationGrid& built, const ElevationGrid& reference,
                           const CompareOptions& options = {});

/// How one reference cell compares (the picture `incline map compare --png`
/// draws): traversable in both, occupied in both (within one cell),
/// occupied only in the reference or only in `built`, or none of these.
enum class CellAgreement : std::uint8_t {
  kNeither,
  kBothFree,
  kBothOccupied,
  kOnlyReference,
  kOnlyBuilt,
};

/// Per reference cell (indexed as `reference.index`): how it compares, and
/// whether it lies in the border frame the scores leave out.
struct CellComparison {
  std::vector<CellAgreement> cells;
  std::vector<bool> left_out;
};

CellComparison compare_cells(const ElevationGrid& built, const ElevationGrid& reference,
                             const CompareOptions& options = {});

}  // namespace incline::mapping
