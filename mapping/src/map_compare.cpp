#include "incline/mapping/map_compare.hpp"

#include <algorithm>
#include <vector>

namespace incline::mapping {
namespace {

bool occupied_at(const ElevationGrid& g, double x, double y) {
  int c = 0;
  int r = 0;
  return g.geometry.cell_of(x, y, c, r) && g.occupancy[g.index(c, r)] >= 50;
}

/// Whether `g` has an occupied cell within one cell of (x, y).
bool occupied_near(const ElevationGrid& g, double x, double y) {
  const double s = g.geometry.resolution_m;
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      if (occupied_at(g, x + dx * s, y + dy * s)) return true;
    }
  }
  return false;
}

/// Whether (x, y) lies in the reference's cells, more than `border` cells
/// from its edge.
bool inside(const ElevationGrid& reference, double x, double y, int border) {
  int c = 0;
  int r = 0;
  const GridGeometry& g = reference.geometry;
  return g.cell_of(x, y, c, r) && c >= border && r >= border && c < g.width - border &&
         r < g.height - border;
}

/// Fraction of `a`'s occupied cells that `b` has within one cell, over the
/// cells inside the reference's frame.
double matched_fraction(const ElevationGrid& a, const ElevationGrid& b,
                        const ElevationGrid& reference, int border) {
  std::size_t total = 0;
  std::size_t matched = 0;
  for (int r = 0; r < a.geometry.height; ++r) {
    for (int c = 0; c < a.geometry.width; ++c) {
      if (a.occupancy[a.index(c, r)] < 50) continue;
      const Eigen::Vector2d xy = a.geometry.cell_centre(c, r);
      if (border > 0 && !inside(reference, xy.x(), xy.y(), border)) continue;
      ++total;
      matched += occupied_near(b, xy.x(), xy.y()) ? 1 : 0;
    }
  }
  return total == 0 ? 0.0 : static_cast<double>(matched) / static_cast<double>(total);
}

}  // namespace

MapComparison compare_maps(const ElevationGrid& built, const ElevationGrid& reference,
                           const CompareOptions& options) {
  MapComparison out;
  std::vector<double> diffs;
  std::size_t either = 0;
  const GridGeometry& g = reference.geometry;
  for (int r = 0; r < g.height; ++r) {
    for (int c = 0; c < g.width; ++c) {
      const std::size_t i = reference.index(c, r);
      const Eigen::Vector2d xy = g.cell_centre(c, r);
      const GroundHeight h = built.ground_at(xy.x(), xy.y());
      const bool a = h.status == GroundStatus::kTraversable;
      const bool b = reference.traversable(i);
      either += (a || b) ? 1 : 0;
      if (a && b) diffs.push_back(std::abs(static_cast<double>(h.z_m) - reference.elevation_m[i]));
    }
  }
  out.common_traversable = diffs.size();
  if (!diffs.empty()) {
    std::sort(diffs.begin(), diffs.end());
    out.elevation_diff_median_m = diffs[diffs.size() / 2];
    out.elevation_diff_p95_m = diffs[std::min(diffs.size() - 1, diffs.size() * 95 / 100)];
  }
  out.traversable_iou =
      either == 0 ? 0.0 : static_cast<double>(diffs.size()) / static_cast<double>(either);
  const int border = std::max(0, options.reference_border_cells);
  out.occupied_precision = matched_fraction(built, reference, reference, border);
  out.occupied_recall = matched_fraction(reference, built, reference, border);
  const double pr = out.occupied_precision + out.occupied_recall;
  out.occupied_f1 = pr > 0.0 ? 2.0 * out.occupied_precision * out.occupied_recall / pr : 0.0;
  return out;
}

CellComparison compare_cells(const ElevationGrid& built, const ElevationGrid& reference,
                             const CompareOptions& options) {
  const GridGeometry& g = reference.geometry;
  CellComparison out;
  out.cells.assign(g.cells(), CellAgreement::kNeither);
  out.left_out.assign(g.cells(), false);
  const int border = std::max(0, options.reference_border_cells);
  for (int r = 0; r < g.height; ++r) {
    for (int c = 0; c < g.width; ++c) {
      const std::size_t i = reference.index(c, r);
      const Eigen::Vector2d xy = g.cell_centre(c, r);
      const bool ref_occ = reference.occupancy[i] >= 50;
      CellAgreement& a = out.cells[i];
      if (ref_occ && occupied_near(built, xy.x(), xy.y())) {
        a = CellAgreement::kBothOccupied;
      } else if (ref_occ) {
        a = CellAgreement::kOnlyReference;
      } else if (occupied_at(built, xy.x(), xy.y())) {
        a = occupied_near(reference, xy.x(), xy.y()) ? CellAgreement::kBothOccupied
                                                     : CellAgreement::kOnlyBuilt;
      } else if (reference.traversable(i) &&
                 built.ground_at(xy.x(), xy.y()).status == GroundStatus::kTraversable) {
        a = CellAgreement::kBothFree;
      }
      out.left_out[i] = !inside(reference, xy.x(), xy.y(), border);
    }
  }
  return out;
}

}  // namespace incline::mapping
