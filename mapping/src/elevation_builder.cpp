#include "incline/mapping/elevation_builder.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include <octomap/OcTree.h>

#include "incline/mapping/voxelise.hpp"

namespace incline::mapping {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

/// The voxels of each (x, y) column of an OccupiedVoxels, by index range.
struct Columns {
  int kx0{0}, ky0{0}, width{0}, height{0};
  const OccupiedVoxels* voxels{nullptr};
  std::vector<std::size_t> begin;  ///< per cell, then one past the last voxel

  /// One column: its z keys ascending, and the highest point in each.
  struct Column {
    const OccupiedVoxels* voxels;
    std::size_t first, last;
    [[nodiscard]] std::size_t size() const { return last - first; }
    [[nodiscard]] bool empty() const { return first == last; }
    [[nodiscard]] int operator[](std::size_t i) const {
      return static_cast<int>(OccupiedVoxels::kz(voxels->keys[first + i]));
    }
    [[nodiscard]] float top(std::size_t i) const { return voxels->surface_z_m[first + i]; }
  };

  [[nodiscard]] Column at(int col, int row) const {
    const std::size_t i = static_cast<std::size_t>(row) * static_cast<std::size_t>(width) +
                          static_cast<std::size_t>(col);
    return {voxels, begin[i], begin[i + 1]};
  }
};

Columns columns_of(const OccupiedVoxels& voxels) {
  Columns cols;
  cols.voxels = &voxels;
  if (voxels.empty()) return cols;
  unsigned x0 = 0xFFFFU;
  unsigned x1 = 0;
  for (const std::uint64_t k : voxels.keys) {
    x0 = std::min(x0, OccupiedVoxels::kx(k));
    x1 = std::max(x1, OccupiedVoxels::kx(k));
  }
  const unsigned y0 = OccupiedVoxels::ky(voxels.keys.front());
  const unsigned y1 = OccupiedVoxels::ky(voxels.keys.back());
  cols.kx0 = static_cast<int>(x0);
  cols.ky0 = static_cast<int>(y0);
  cols.width = static_cast<int>(x1 - x0 + 1);
  cols.height = static_cast<int>(y1 - y0 + 1);
  const std::size_t cells =
      static_cast<std::size_t>(cols.width) * static_cast<std::size_t>(cols.height);
  cols.begin.assign(cells + 1, 0);
  for (const std::uint64_t k : voxels.keys) {
    ++cols.begin[1 + (OccupiedVoxels::ky(k) - y0) * static_cast<std::size_t>(cols.width) +
                 (OccupiedVoxels::kx(k) - x0)];
  }
  for (std::size_t i = 0; i < cells; ++i) cols.begin[i + 1] += cols.begin[i];
  return cols;
}

}  // namespace

std::unique_ptr<octomap::OcTree> octree_from_points(std::span<const Eigen::Vector3f> points,
                                                    double resolution_m) {
  return octree_from_voxels(voxelise_points(points, resolution_m));
}

ElevationGrid build_elevation(const octomap::OcTree& tree, const ElevationBuildParams& params) {
  return build_elevation(voxels_of(tree), params);
}

ElevationGrid build_elevation(const OccupiedVoxels& voxels, const ElevationBuildParams& p) {
  if (!(p.step_m > 0.0) || !(p.clearance_m >= 0.0) || !(p.robot_height_m > p.clearance_m)) {
    throw std::invalid_argument("elevation build: need step > 0 and 0 <= clearance < robot height");
  }
  const double res = voxels.resolution_m;
  if (voxels.empty())
    throw std::invalid_argument("elevation build: the map has no occupied voxels");
  const Columns cols = columns_of(voxels);
  using Column = Columns::Column;

  ElevationGrid grid;
  GridGeometry& g = grid.geometry;
  g.resolution_m = res;
  constexpr int kZero = 32768;  // OctoMap's key of coordinate 0
  g.origin_x_m = (cols.kx0 - kZero) * res;
  g.origin_y_m = (cols.ky0 - kZero) * res;
  g.width = cols.width;
  g.height = cols.height;
  grid.elevation_m.assign(g.cells(), kNaN);
  grid.occupancy.assign(g.cells(), kUnknown);

  // Height of the top face of occupied voxel key z.
  auto top_of = [&](int z) { return (z - kZero + 1) * res; };
  // Where the ground is when it stands on voxel i of column c: the highest
  // point in the voxel, or its top face when that is unknown.
  auto ground_of = [&](const Column& c, std::size_t i) {
    const float top = c.top(i);
    return std::isfinite(top) ? static_cast<double>(top) : top_of(c[i]);
  };
  // Ground surfaces of a column: occupied voxels with a free voxel above.
  auto is_top = [](const Column& c, std::size_t i) {
    return i + 1 == c.size() || c[i + 1] != c[i] + 1;
  };
  // Anything occupied with its centre in (h + clearance, h + robot height]?
  auto obstructed = [&](const Column& c, double h) {
    for (std::size_t i = 0; i < c.size(); ++i) {
      const double centre = top_of(c[i]) - 0.5 * res;
      if (centre > h + p.clearance_m && centre <= h + p.robot_height_m) return true;
    }
    return false;
  };

  int seed_col = 0;
  int seed_row = 0;
  if (!g.cell_of(p.seed_x_m, p.seed_y_m, seed_col, seed_row)) {
    std::ostringstream msg;
    msg << "seed (" << p.seed_x_m << ", " << p.seed_y_m << ") is off the map (x " << g.origin_x_m
        << " .. " << g.origin_x_m + g.width * res << ", y " << g.origin_y_m << " .. "
        << g.origin_y_m + g.height * res << ")";
    throw std::invalid_argument(msg.str());
  }
  const Column seed_column = cols.at(seed_col, seed_row);
  std::optional<double> seed_ground;
  for (std::size_t i = 0; i < seed_column.size(); ++i) {
    if (!is_top(seed_column, i)) continue;
    const double h = ground_of(seed_column, i);
    if (p.seed_z_m) {
      if (h <= *p.seed_z_m + 0.5 * res) seed_ground = h;  // the highest at or below z
    } else {
      const bool headroom =
          i + 1 == seed_column.size() || top_of(seed_column[i + 1]) - res - h >= p.robot_height_m;
      if (headroom) {
        seed_ground = h;  // the lowest with headroom
        break;
      }
    }
  }
  if (!seed_ground) {
    throw std::invalid_argument("seed (" + std::to_string(p.seed_x_m) + ", " +
                                std::to_string(p.seed_y_m) + ") has no ground to stand on");
  }
  if (obstructed(seed_column, *seed_ground)) {
    throw std::invalid_argument("seed (" + std::to_string(p.seed_x_m) + ", " +
                                std::to_string(p.seed_y_m) + ") is inside an obstacle");
  }

  // The fill walks on levels: an item is a cell and the height of the
  // ground it stands on there, its first level (the layers) or another one
  // (`more`, by cell, when the fill reaches a cell it has settled at another
  // height: a deck over a road).
  struct Item {
    int col, row;
    double h;
  };
  std::deque<Item> queue;
  std::vector<std::uint8_t> under(g.cells(), 0);  // settled as ground with an obstacle above
  std::unordered_map<std::size_t, std::vector<GroundLevel>> more;
  // A cell with ground keeps the fill going, obstacle above it or not (the
  // ground runs on under a table); a solid column (a wall) stops it.
  auto settle = [&](int col, int row, double h, bool obstacle, bool expand) {
    const std::size_t i = grid.index(col, row);
    grid.elevation_m[i] = static_cast<float>(h);
    grid.occupancy[i] = obstacle ? kOccupied : kFree;
    if (expand) queue.push_back({col, row, h});
  };
  // Whether cell i already has a level other than its first within a step
  // of h.
  auto has_more_level = [&](std::size_t i, double h) {
    const auto it = more.find(i);
    if (it == more.end()) return false;
    return std::any_of(it->second.begin(), it->second.end(),
                       [&](const GroundLevel& l) { return std::abs(l.z_m - h) <= p.step_m; });
  };
  settle(seed_col, seed_row, *seed_ground, false, true);
  constexpr int kDx[4] = {1, -1, 0, 0};
  constexpr int kDy[4] = {0, 0, 1, -1};
  while (!queue.empty()) {
    const Item item = queue.front();
    queue.pop_front();
    const double h = item.h;
    for (int k = 0; k < 4; ++k) {
      const int nc = item.col + kDx[k];
      const int nr = item.row + kDy[k];
      if (nc < 0 || nr < 0 || nc >= g.width || nr >= g.height) continue;
      const std::size_t ni = grid.index(nc, nr);
      const Column column = cols.at(nc, nr);
      // The ground within a step of ours, nearest in height.
      std::optional<double> ground;
      for (std::size_t i = 0; i < column.size(); ++i) {
        if (!is_top(column, i)) continue;
        const double t = ground_of(column, i);
        if (std::abs(t - h) <= p.step_m && (!ground || std::abs(t - h) < std::abs(*ground - h))) {
          ground = t;
        }
      }
      if (grid.occupancy[ni] != kUnknown) {
        // Settled already. Ground under something (a low ramp over a floor)
        // gives way to free ground that the fill reaches later at another
        // level: whichever way the fill arrives first, the robot's level
        // wins. Ground at another height than the first level, with the
        // robot's headroom, is another level of the cell.
        if (!ground) continue;
        const bool blocked = obstructed(column, *ground);
        if (under[ni] != 0) {
          if (blocked) continue;
          settle(nc, nr, *ground, false, true);
          under[ni] = 0;
          continue;
        }
        const double first = grid.elevation_m[ni];
        if (!p.multi_level || !(std::abs(first - *ground) > p.step_m) ||
            has_more_level(ni, *ground)) {
          continue;
        }
        more[ni].push_back({ni, static_cast<float>(*ground), blocked ? kOccupied : kFree});
        queue.push_back({nc, nr, *ground});
        continue;
      }
      if (ground) {
        const bool blocked = obstructed(column, *ground);
        settle(nc, nr, *ground, blocked, true);
        under[ni] = blocked ? 1 : 0;
        continue;
      }
      if (column.empty() && p.bridge_gaps) {
        // A hole in the scan: bridge it when the ground goes on beyond.
        const int fc = nc + kDx[k];
        const int fr = nr + kDy[k];
        if (fc < 0 || fr < 0 || fc >= g.width || fr >= g.height) continue;
        const Column far = cols.at(fc, fr);
        for (std::size_t i = 0; i < far.size(); ++i) {
          if (!is_top(far, i)) continue;
          const double t = ground_of(far, i);
          if (std::abs(t - h) <= p.step_m) {
            settle(nc, nr, 0.5 * (h + t), false, true);
            break;
          }
        }
        continue;
      }
      // No ground here, but something solid at our level: a wall's foot.
      bool solid = false;
      for (std::size_t i = 0; i < column.size() && !solid; ++i) {
        const double top = top_of(column[i]);
        solid = top > h - p.step_m && top - res < h + p.robot_height_m;
      }
      if (solid) settle(nc, nr, h, true, false);
    }
  }
  for (auto& [cell, levels] : more) {
    grid.more_levels.insert(grid.more_levels.end(), levels.begin(), levels.end());
  }
  std::sort(grid.more_levels.begin(), grid.more_levels.end(),
            [](const GroundLevel& a, const GroundLevel& b) {
              return a.cell != b.cell ? a.cell < b.cell : a.z_m < b.z_m;
            });
  if (p.mark_drop_offs) {
    // A free level is an edge where a known neighbour has no level within
    // a step of it (ramp sides, ledges, a deck's sides over the road).
    const auto levels_of = [&](std::size_t n, std::vector<float>& out) {
      out.clear();
      if (grid.occupancy[n] != kUnknown && std::isfinite(grid.elevation_m[n])) {
        out.push_back(grid.elevation_m[n]);
      }
      const auto it = more.find(n);
      if (it != more.end()) {
        for (const GroundLevel& l : it->second) out.push_back(l.z_m);
      }
    };
    std::vector<float> near;
    const auto edge = [&](int col, int row, double z) {
      for (int k = 0; k < 4; ++k) {
        const int nc = col + kDx[k];
        const int nr = row + kDy[k];
        if (nc < 0 || nr < 0 || nc >= g.width || nr >= g.height) continue;
        levels_of(grid.index(nc, nr), near);
        if (!near.empty() && std::none_of(near.begin(), near.end(),
                                          [&](float t) { return std::abs(t - z) <= p.step_m; })) {
          return true;
        }
      }
      return false;
    };
    std::vector<std::size_t> edges;
    std::vector<std::size_t> level_edges;  // into grid.more_levels
    for (int row = 0; row < g.height; ++row) {
      for (int col = 0; col < g.width; ++col) {
        const std::size_t i = grid.index(col, row);
        if (grid.occupancy[i] == kFree && edge(col, row, grid.elevation_m[i])) edges.push_back(i);
      }
    }
    for (std::size_t k = 0; k < grid.more_levels.size(); ++k) {
      const GroundLevel& l = grid.more_levels[k];
      const auto col = static_cast<int>(l.cell % static_cast<std::size_t>(g.width));
      const auto row = static_cast<int>(l.cell / static_cast<std::size_t>(g.width));
      if (l.occupancy == kFree && edge(col, row, l.z_m)) level_edges.push_back(k);
    }
    for (const std::size_t i : edges) grid.occupancy[i] = kOccupied;  // elevation kept
    for (const std::size_t k : level_edges) grid.more_levels[k].occupancy = kOccupied;
  }
  if (p.centre_heights && !voxels.heights_are_means && std::isfinite(voxels.surface_z_m.front())) {
    // On sloped ground a cell's highest point lies on its uphill edge, up
    // to half the cell's rise above its centre, where the grid (and the
    // terrain caster's surface) puts it: take that rise back where both
    // neighbours on each axis are ground, which gives the slope.
    std::vector<float> centre = grid.elevation_m;
    const auto free_at = [&](int c, int r) { return grid.occupancy[grid.index(c, r)] == kFree; };
    for (int row = 1; row + 1 < g.height; ++row) {
      for (int col = 1; col + 1 < g.width; ++col) {
        if (!free_at(col, row) || !free_at(col - 1, row) || !free_at(col + 1, row) ||
            !free_at(col, row - 1) || !free_at(col, row + 1)) {
          continue;
        }
        const auto z = [&](int c, int r) {
          return static_cast<double>(grid.elevation_m[grid.index(c, r)]);
        };
        const double gx = 0.5 * (z(col + 1, row) - z(col - 1, row));  // rise per cell
        const double gy = 0.5 * (z(col, row + 1) - z(col, row - 1));
        if (std::abs(gx) > p.step_m || std::abs(gy) > p.step_m) continue;  // a ledge
        centre[grid.index(col, row)] =
            static_cast<float>(z(col, row) - 0.5 * (std::abs(gx) + std::abs(gy)));
      }
    }
    grid.elevation_m = std::move(centre);
  }
  return grid;
}

Map build_map(OccupiedVoxels voxels, const ElevationBuildParams& params) {
  Map map;
  map.grid = build_elevation(voxels, params);
  map.source.has_elevation = true;
  map.octree = octree_from_voxels(voxels);
  map.centroids = voxels.centroids;
  return map;
}

Map build_map(std::span<const Eigen::Vector3f> points, double resolution_m,
              const ElevationBuildParams& params) {
  return build_map(voxelise_points(points, resolution_m), params);
}

Map build_map_from_mesh(const TriangleMesh& mesh, double resolution_m, double seed_x_m,
                        double seed_y_m) {
  ElevationBuildParams params;
  params.seed_x_m = seed_x_m;
  params.seed_y_m = seed_y_m;
  return build_map(voxelise_mesh(mesh, resolution_m), params);
}

}  // namespace incline::mapping
