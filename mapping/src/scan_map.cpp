#include "incline/mapping/scan_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <octomap/OcTree.h>

namespace incline::mapping {

Map scan_map(const std::vector<PlanarBeam>& beams, const ScanMapParams& p) {
  if (beams.empty()) throw std::invalid_argument("scan map: no beams to build from");
  if (!(p.resolution_m > 0.0) || !std::isfinite(p.resolution_m)) {
    throw std::invalid_argument("scan map: resolution must be > 0");
  }
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (const PlanarBeam& b : beams) {
    if (!b.origin.allFinite() || !b.end.allFinite()) {
      throw std::invalid_argument("scan map: a beam with a non-finite coordinate");
    }
    lo = lo.cwiseMin(b.origin).cwiseMin(b.end);
    hi = hi.cwiseMax(b.origin).cwiseMax(b.end);
  }
  lo.array() -= p.margin_m;
  hi.array() += p.margin_m;
  const double w = std::ceil((hi.x() - lo.x()) / p.resolution_m);
  const double h = std::ceil((hi.y() - lo.y()) / p.resolution_m);
  if (w * h > static_cast<double>(p.max_cells)) {
    throw std::invalid_argument("scan map: the beams span " + std::to_string(hi.x() - lo.x()) +
                                " x " + std::to_string(hi.y() - lo.y()) + " m, " +
                                std::to_string(w * h) + " cells at " +
                                std::to_string(p.resolution_m) + " m, more than the limit of " +
                                std::to_string(p.max_cells));
  }
  Map map;
  GridGeometry& g = map.grid.geometry;
  g.resolution_m = p.resolution_m;
  g.origin_x_m = lo.x();
  g.origin_y_m = lo.y();
  g.width = static_cast<int>(w);
  g.height = static_cast<int>(h);
  std::vector<float> odds(g.cells(), 0.0F);
  const auto cell = [&](const Eigen::Vector2d& q) {
    return Eigen::Vector2i(static_cast<int>(std::floor((q.x() - lo.x()) / p.resolution_m)),
                           static_cast<int>(std::floor((q.y() - lo.y()) / p.resolution_m)));
  };
  for (const PlanarBeam& b : beams) {
    // Bresenham from the origin's cell to the end's: free on the way.
    const Eigen::Vector2i a = cell(b.origin);
    const Eigen::Vector2i e = cell(b.end);
    const int dx = std::abs(e.x() - a.x());
    const int dy = -std::abs(e.y() - a.y());
    const int sx = a.x() < e.x() ? 1 : -1;
    const int sy = a.y() < e.y() ? 1 : -1;
    int err = dx + dy;
    Eigen::Vector2i c = a;
    while (c != e) {
      odds[map.grid.index(c.x(), c.y())] += static_cast<float>(p.miss_log_odds);
      const int e2 = 2 * err;
      if (e2 >= dy) {
        err += dy;
        c.x() += sx;
      }
      if (e2 <= dx) {
        err += dx;
        c.y() += sy;
      }
    }
    odds[map.grid.index(e.x(), e.y())] +=
        static_cast<float>(b.hit ? p.hit_log_odds : p.miss_log_odds);
  }
  map.grid.occupancy.resize(g.cells());
  map.grid.elevation_m.assign(g.cells(), 0.0F);
  for (std::size_t i = 0; i < g.cells(); ++i) {
    map.grid.occupancy[i] = odds[i] >= p.occupied_above                 ? kOccupied
                            : odds[i] == 0.0F || odds[i] > p.free_below ? kUnknown
                                                                        : kFree;
  }
  map.source.wall_height_m = p.wall_height_m;
  if (p.wall_height_m > 0.0) map.octree = extruded_walls(map.grid, p.wall_height_m);
  return map;
}

}  // namespace incline::mapping
