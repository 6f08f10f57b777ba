#include "incline/mapping/elevation_builder.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <octomap/OcTree.h>

#include "incline/mapping/point_source.hpp"
#include "occupied_leaves.hpp"

namespace incline::mapping {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

/// The occupied finest-level z keys of every (x, y) column, sorted.
struct Columns {
  int kx0{0}, ky0{0}, width{0}, height{0};
  std::vector<std::vector<int>> z;  ///< per cell, occupied z keys ascending

  [[nodiscard]] const std::vector<int>& at(int col, int row) const {
    return z[static_cast<std::size_t>(row) * static_cast<std::size_t>(width) +
             static_cast<std::size_t>(col)];
  }
};

Columns columns_of(const octomap::OcTree& tree) {
  struct Leaf {
    octomap::OcTreeKey lo;
    int size;
  };
  std::vector<Leaf> leaves;
  int x0 = std::numeric_limits<int>::max(), y0 = x0, x1 = std::numeric_limits<int>::min(), y1 = x1;
  detail::for_each_occupied_leaf(tree, [&](const octomap::OcTreeKey& lo, int size, float) {
    leaves.push_back({lo, size});
    x0 = std::min(x0, static_cast<int>(lo[0]));
    y0 = std::min(y0, static_cast<int>(lo[1]));
    x1 = std::max(x1, static_cast<int>(lo[0]) + size - 1);
    y1 = std::max(y1, static_cast<int>(lo[1]) + size - 1);
  });
  Columns cols;
  if (leaves.empty()) return cols;
  cols.kx0 = x0;
  cols.ky0 = y0;
  cols.width = x1 - x0 + 1;
  cols.height = y1 - y0 + 1;
  cols.z.resize(static_cast<std::size_t>(cols.width) * static_cast<std::size_t>(cols.height));
  for (const Leaf& l : leaves) {
    for (int dx = 0; dx < l.size; ++dx) {
      for (int dy = 0; dy < l.size; ++dy) {
        auto& column = cols.z[static_cast<std::size_t>(l.lo[1] - y0 + dy) * cols.width +
                              static_cast<std::size_t>(l.lo[0] - x0 + dx)];
        for (int dz = 0; dz < l.size; ++dz) column.push_back(l.lo[2] + dz);
      }
    }
  }
  for (auto& column : cols.z) std::sort(column.begin(), column.end());
  return cols;
}

}  // namespace

std::unique_ptr<octomap::OcTree> octree_from_points(std::span<const Eigen::Vector3f> points,
                                                    double resolution_m) {
  if (!(resolution_m > 0.0) || !std::isfinite(resolution_m)) {
    throw std::invalid_argument("octree_from_points: resolution must be > 0");
  }
  auto tree = std::make_unique<octomap::OcTree>(resolution_m);
  std::size_t used = 0;
  for (const Eigen::Vector3f& p : points) {
    if (!p.allFinite()) continue;
    octomap::OcTreeKey key;
    if (!tree->coordToKeyChecked(octomap::point3d(p.x(), p.y(), p.z()), key)) continue;
    tree->updateNode(key, true, /*lazy_eval=*/true);
    ++used;
  }
  if (used == 0) {
    throw std::invalid_argument("octree_from_points: the point cloud has no finite points");
  }
  tree->updateInnerOccupancy();
  tree->toMaxLikelihood();
  tree->prune();
  return tree;
}

SurfaceHeights::SurfaceHeights(std::span<const Eigen::Vector3f> points,
                               const octomap::OcTree& tree) {
  for (const Eigen::Vector3f& q : points) {
    octomap::OcTreeKey k;
    if (!q.allFinite() || !tree.coordToKeyChecked(octomap::point3d(q.x(), q.y(), q.z()), k))
      continue;
    const std::uint64_t packed = static_cast<std::uint64_t>(k[0]) |
                                 (static_cast<std::uint64_t>(k[1]) << 16U) |
                                 (static_cast<std::uint64_t>(k[2]) << 32U);
    auto [it, inserted] = max_z_.try_emplace(packed, q.z());
    if (!inserted) it->second = std::max(it->second, q.z());
  }
}

std::optional<double> SurfaceHeights::top(unsigned kx, unsigned ky, unsigned kz) const {
  const auto it =
      max_z_.find(static_cast<std::uint64_t>(kx) | (static_cast<std::uint64_t>(ky) << 16U) |
                  (static_cast<std::uint64_t>(kz) << 32U));
  if (it == max_z_.end()) return std::nullopt;
  return static_cast<double>(it->second);
}

ElevationGrid build_elevation(const octomap::OcTree& tree, const ElevationBuildParams& p,
                              const SurfaceHeights* surface) {
  if (!(p.step_m > 0.0) || !(p.clearance_m >= 0.0) || !(p.robot_height_m > p.clearance_m)) {
    throw std::invalid_argument("elevation build: need step > 0 and 0 <= clearance < robot height");
  }
  const double res = tree.getResolution();
  const Columns cols = columns_of(tree);
  if (cols.z.empty())
    throw std::invalid_argument("elevation build: the map has no occupied voxels");

  ElevationGrid grid;
  GridGeometry& g = grid.geometry;
  g.resolution_m = res;
  g.origin_x_m = tree.keyToCoord(static_cast<octomap::key_type>(cols.kx0)) - 0.5 * res;
  g.origin_y_m = tree.keyToCoord(static_cast<octomap::key_type>(cols.ky0)) - 0.5 * res;
  g.width = cols.width;
  g.height = cols.height;
  grid.elevation_m.assign(g.cells(), kNaN);
  grid.occupancy.assign(g.cells(), kUnknown);

  const octomap::key_type zero = tree.coordToKey(0.0);
  // Height of the top face of occupied voxel key z.
  auto top_of = [&](int z) { return (z - static_cast<int>(zero) + 1) * res; };
  // Where the ground of column (col, row) is when it stands on voxel z.
  auto ground_of = [&](int col, int row, int z) {
    if (surface != nullptr) {
      if (const auto h =
              surface->top(static_cast<unsigned>(cols.kx0 + col),
                           static_cast<unsigned>(cols.ky0 + row), static_cast<unsigned>(z))) {
        return *h;
      }
    }
    return top_of(z);
  };
  // Ground surfaces of a column: occupied voxels with a free voxel above.
  auto is_top = [](const std::vector<int>& c, std::size_t i) {
    return i + 1 == c.size() || c[i + 1] != c[i] + 1;
  };
  // Anything occupied with its centre in (h + clearance, h + robot height]?
  auto obstructed = [&](const std::vector<int>& c, double h) {
    for (const int z : c) {
      const double centre = top_of(z) - 0.5 * res;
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
  const std::vector<int>& seed_column = cols.at(seed_col, seed_row);
  std::optional<double> seed_ground;
  for (std::size_t i = 0; i < seed_column.size(); ++i) {
    if (!is_top(seed_column, i)) continue;
    const double h = ground_of(seed_col, seed_row, seed_column[i]);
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

  std::deque<std::pair<int, int>> queue;
  // A cell with ground keeps the fill going, obstacle above it or not (the
  // ground runs on under a table); a solid column (a wall) stops it.
  auto settle = [&](int col, int row, double h, bool obstacle, bool expand) {
    const std::size_t i = grid.index(col, row);
    grid.elevation_m[i] = static_cast<float>(h);
    grid.occupancy[i] = obstacle ? kOccupied : kFree;
    if (expand) queue.emplace_back(col, row);
  };
  settle(seed_col, seed_row, *seed_ground, false, true);
  constexpr int kDx[4] = {1, -1, 0, 0};
  constexpr int kDy[4] = {0, 0, 1, -1};
  while (!queue.empty()) {
    const auto [col, row] = queue.front();
    queue.pop_front();
    const double h = grid.elevation_m[grid.index(col, row)];
    for (int k = 0; k < 4; ++k) {
      const int nc = col + kDx[k];
      const int nr = row + kDy[k];
      if (nc < 0 || nr < 0 || nc >= g.width || nr >= g.height) continue;
      if (grid.occupancy[grid.index(nc, nr)] != kUnknown) continue;
      const std::vector<int>& column = cols.at(nc, nr);
      // The ground within a step of ours, nearest in height.
      std::optional<double> ground;
      for (std::size_t i = 0; i < column.size(); ++i) {
        if (!is_top(column, i)) continue;
        const double t = ground_of(nc, nr, column[i]);
        if (std::abs(t - h) <= p.step_m && (!ground || std::abs(t - h) < std::abs(*ground - h))) {
          ground = t;
        }
      }
      if (ground) {
        settle(nc, nr, *ground, obstructed(column, *ground), true);
        continue;
      }
      if (column.empty() && p.bridge_gaps) {
        // A hole in the scan: bridge it when the ground goes on beyond.
        const int fc = nc + kDx[k];
        const int fr = nr + kDy[k];
        if (fc < 0 || fr < 0 || fc >= g.width || fr >= g.height) continue;
        const std::vector<int>& far = cols.at(fc, fr);
        for (std::size_t i = 0; i < far.size(); ++i) {
          if (!is_top(far, i)) continue;
          const double t = ground_of(fc, fr, far[i]);
          if (std::abs(t - h) <= p.step_m) {
            settle(nc, nr, 0.5 * (h + t), false, true);
            break;
          }
        }
        continue;
      }
      // No ground here, but something solid at our level: a wall's foot.
      const bool solid = std::any_of(column.begin(), column.end(), [&](int z) {
        const double top = top_of(z);
        return top > h - p.step_m && top - res < h + p.robot_height_m;
      });
      if (solid) settle(nc, nr, h, true, false);
    }
  }
  if (p.mark_drop_offs) {
    std::vector<std::size_t> edges;
    for (int row = 0; row < g.height; ++row) {
      for (int col = 0; col < g.width; ++col) {
        const std::size_t i = grid.index(col, row);
        if (grid.occupancy[i] != kFree) continue;
        for (int k = 0; k < 4; ++k) {
          const int nc = col + kDx[k];
          const int nr = row + kDy[k];
          if (nc < 0 || nr < 0 || nc >= g.width || nr >= g.height) continue;
          const std::size_t n = grid.index(nc, nr);
          if (grid.occupancy[n] == kUnknown || !std::isfinite(grid.elevation_m[n])) continue;
          if (std::abs(grid.elevation_m[n] - grid.elevation_m[i]) > p.step_m) {
            edges.push_back(i);
            break;
          }
        }
      }
    }
    for (const std::size_t i : edges) grid.occupancy[i] = kOccupied;  // elevation kept
  }
  return grid;
}

Map build_map(std::span<const Eigen::Vector3f> points, double resolution_m,
              const ElevationBuildParams& params) {
  Map map;
  std::unique_ptr<octomap::OcTree> tree = octree_from_points(points, resolution_m);
  const SurfaceHeights surface(points, *tree);
  map.grid = build_elevation(*tree, params, &surface);
  map.source.has_elevation = true;
  map.octree = std::move(tree);
  return map;
}

Map build_map_from_mesh(const TriangleMesh& mesh, double resolution_m, double seed_x_m,
                        double seed_y_m) {
  ElevationBuildParams params;
  params.seed_x_m = seed_x_m;
  params.seed_y_m = seed_y_m;
  return build_map(sample_triangles(mesh, resolution_m / 3.0), resolution_m, params);
}

}  // namespace incline::mapping
