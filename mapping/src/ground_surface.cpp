#include "incline/mapping/ground_surface.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <octomap/OcTree.h>

#include "occupied_leaves.hpp"

namespace incline::mapping {
namespace {

/// The cells the surface may stand on: traversable, with one level (where
/// a cell has several, its voxels stay: the surface is of one level).
std::vector<bool> single_level_ground(const ElevationGrid& grid) {
  std::vector<bool> out(grid.geometry.cells(), false);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = grid.traversable(i);
  for (const GroundLevel& l : grid.more_levels) out[l.cell] = false;
  return out;
}

}  // namespace

std::vector<bool> interior_ground(const ElevationGrid& grid) {
  const int w = grid.geometry.width;
  const int h = grid.geometry.height;
  const std::vector<bool> ground = single_level_ground(grid);
  std::vector<bool> inside(grid.geometry.cells(), false);
  for (int r = 1; r + 1 < h; ++r) {
    for (int c = 1; c + 1 < w; ++c) {
      bool all = true;
      for (int dr = -1; dr <= 1 && all; ++dr) {
        for (int dc = -1; dc <= 1 && all; ++dc) all = ground[grid.index(c + dc, r + dr)];
      }
      inside[grid.index(c, r)] = all;
    }
  }
  return inside;
}

raycast::Surface terrain_surface(const ElevationGrid& grid) {
  const int w = grid.geometry.width;
  const int h = grid.geometry.height;
  raycast::Surface out;
  const std::vector<bool> ground = single_level_ground(grid);
  // One grid vertex per cell centre, at its elevation (0 where no ground:
  // no patch uses those).
  out.grid_width = static_cast<std::uint32_t>(w);
  out.grid_vertices.resize(grid.geometry.cells());
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      const std::size_t i = grid.index(c, r);
      const Eigen::Vector2d xy = grid.geometry.cell_centre(c, r);
      out.grid_vertices[i] = Eigen::Vector3f(static_cast<float>(xy.x()), static_cast<float>(xy.y()),
                                             ground[i] ? grid.elevation_m[i] : 0.0F);
    }
  }
  // Square (c, r) spans the centres of cells (c, r) .. (c + 1, r + 1).
  const int sw = w - 1;
  const int sh = h - 1;
  if (sw <= 0 || sh <= 0) return out;
  const auto corner = [&](int c, int r) -> const Eigen::Vector3f* {
    const std::size_t i = grid.index(c, r);
    return ground[i] ? &out.grid_vertices[i] : nullptr;
  };
  const auto flat_height = [&](int c, int r, float& z) {
    const Eigen::Vector3f* a = corner(c, r);
    const Eigen::Vector3f* b = corner(c + 1, r);
    const Eigen::Vector3f* e = corner(c + 1, r + 1);
    const Eigen::Vector3f* d = corner(c, r + 1);
    if (a == nullptr || b == nullptr || e == nullptr || d == nullptr) return false;
    z = a->z();
    return b->z() == z && e->z() == z && d->z() == z;
  };
  std::vector<bool> used(static_cast<std::size_t>(sw) * static_cast<std::size_t>(sh), false);
  const auto at = [&](int c, int r) {
    return static_cast<std::size_t>(r) * static_cast<std::size_t>(sw) + static_cast<std::size_t>(c);
  };
  TriangleMesh& tris = out.triangles;
  // Flat squares (four ground corners at one height) are merged with their
  // flat neighbours of the same height into maximal rectangles, two
  // triangles each: floors and plateaus cost a few triangles instead of two
  // per cell. Their edges meet the finer triangles beside them along
  // straight lines through shared heights, so the surface has no cracks.
  for (int r = 0; r < sh; ++r) {
    for (int c = 0; c < sw; ++c) {
      float z = 0.0F;
      if (used[at(c, r)] || !flat_height(c, r, z)) continue;
      const auto same = [&](int cc, int rr) {
        float zz = 0.0F;
        return !used[at(cc, rr)] && flat_height(cc, rr, zz) && zz == z;
      };
      int c1 = c;
      while (c1 + 1 < sw && same(c1 + 1, r)) ++c1;
      int r1 = r;
      for (bool grow = true; grow && r1 + 1 < sh;) {
        for (int cc = c; cc <= c1 && grow; ++cc) grow = same(cc, r1 + 1);
        if (grow) ++r1;
      }
      for (int rr = r; rr <= r1; ++rr) {
        for (int cc = c; cc <= c1; ++cc) used[at(cc, rr)] = true;
      }
      const Eigen::Vector3f& a = *corner(c, r);
      const Eigen::Vector3f& b = *corner(c1 + 1, r);
      const Eigen::Vector3f& e = *corner(c1 + 1, r1 + 1);
      const Eigen::Vector3f& d = *corner(c, r1 + 1);
      tris.add_triangle(a, b, e);
      tris.add_triangle(a, e, d);
    }
  }
  // Squares cut along a-e and squares with three ground corners are
  // triangles; what is left, whole squares cut along b-d, the grid patches.
  std::vector<bool> patchable(used.size(), false);
  for (int r = 0; r < sh; ++r) {
    for (int c = 0; c < sw; ++c) {
      if (used[at(c, r)]) continue;
      // Counter-clockwise seen from above: a, b, e, d.
      const Eigen::Vector3f* a = corner(c, r);
      const Eigen::Vector3f* b = corner(c + 1, r);
      const Eigen::Vector3f* e = corner(c + 1, r + 1);
      const Eigen::Vector3f* d = corner(c, r + 1);
      const int known = (a != nullptr) + (b != nullptr) + (e != nullptr) + (d != nullptr);
      if (known == 3) {
        std::array<const Eigen::Vector3f*, 3> t{};
        int n = 0;
        for (const Eigen::Vector3f* v : {a, b, e, d}) {
          if (v != nullptr) t[static_cast<std::size_t>(n++)] = v;
        }
        tris.add_triangle(*t[0], *t[1], *t[2]);
      } else if (known == 4) {
        if (splits_along_ae(a->z(), b->z(), e->z(), d->z())) {
          tris.add_triangle(*a, *b, *e);
          tris.add_triangle(*a, *e, *d);
        } else {
          patchable[at(c, r)] = true;
        }
      }
    }
  }
  // Maximal rectangles of patchable squares, as the flat ones above.
  constexpr int kMaxSquares = 32766;  // Embree: at most 32767 vertices a side
  for (int r = 0; r < sh; ++r) {
    for (int c = 0; c < sw; ++c) {
      if (!patchable[at(c, r)]) continue;
      int c1 = c;
      while (c1 + 1 < sw && c1 + 1 - c < kMaxSquares && patchable[at(c1 + 1, r)]) ++c1;
      int r1 = r;
      for (bool grow = true; grow && r1 + 1 < sh && r1 + 1 - r < kMaxSquares;) {
        for (int cc = c; cc <= c1 && grow; ++cc) grow = patchable[at(cc, r1 + 1)];
        if (grow) ++r1;
      }
      for (int rr = r; rr <= r1; ++rr) {
        for (int cc = c; cc <= c1; ++cc) patchable[at(cc, rr)] = false;
      }
      out.patches.push_back({static_cast<std::uint32_t>(c), static_cast<std::uint32_t>(r),
                             static_cast<std::uint16_t>(c1 - c + 2),
                             static_cast<std::uint16_t>(r1 - r + 2)});
    }
  }
  return out;
}

TriangleMesh ground_surface(const ElevationGrid& grid) {
  return raycast::to_triangles(terrain_surface(grid));
}

std::unique_ptr<octomap::OcTree> without_ground(const octomap::OcTree& tree,
                                                const ElevationGrid& grid) {
  // Rebuilt voxel by voxel: deleting from a copy of the tree trips OctoMap's
  // node destructor assertion (its copy keeps pruned children shared).
  auto out = std::make_unique<octomap::OcTree>(tree.getResolution());
  out->setOccupancyThres(tree.getOccupancyThres());
  out->setClampingThresMin(tree.getClampingThresMin());
  out->setClampingThresMax(tree.getClampingThresMax());
  const std::vector<bool> inside = interior_ground(grid);
  const double res = tree.getResolution();
  // The voxel that holds the ground can start a little above the stored
  // height: a saved elevation is quantised (an 8-bit PGM over the paper's
  // 5.7 m of relief: 2.2 cm steps) and the highest sample of a voxel lies
  // below the surface it samples. Kept, such a voxel stood up to 10 cm proud
  // of the ground surface and cut 60 % of the grazing ground beams short on
  // the paper's hills. Half a voxel of tolerance removes it; a voxel that
  // starts higher (an obstacle on the ground) stays.
  constexpr double kGroundTolerance = 0.5;
  detail::for_each_occupied_leaf(tree, [&](const octomap::OcTreeKey& lo, int size, float value) {
    for (int dx = 0; dx < size; ++dx) {
      for (int dy = 0; dy < size; ++dy) {
        octomap::OcTreeKey k(static_cast<octomap::key_type>(lo[0] + dx),
                             static_cast<octomap::key_type>(lo[1] + dy), lo[2]);
        int col = 0;
        int row = 0;
        double ground = -std::numeric_limits<double>::infinity();
        if (grid.geometry.cell_of(tree.keyToCoord(k[0]), tree.keyToCoord(k[1]), col, row) &&
            inside[grid.index(col, row)]) {
          ground = grid.elevation_m[grid.index(col, row)];
        }
        for (int dz = 0; dz < size; ++dz) {
          k[2] = static_cast<octomap::key_type>(lo[2] + dz);
          if (tree.keyToCoord(k[2]) - 0.5 * res <= ground + kGroundTolerance * res) continue;
          out->setNodeValue(k, value, /*lazy_eval=*/true);
        }
      }
    }
  });
  out->updateInnerOccupancy();
  out->prune();
  return out;
}

}  // namespace incline::mapping
