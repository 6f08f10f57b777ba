#include "incline/mapping/ground_surface.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <octomap/OcTree.h>

#include "occupied_leaves.hpp"

namespace incline::mapping {

std::vector<bool> interior_ground(const ElevationGrid& grid) {
  const int w = grid.geometry.width;
  const int h = grid.geometry.height;
  std::vector<bool> inside(grid.geometry.cells(), false);
  for (int r = 1; r + 1 < h; ++r) {
    for (int c = 1; c + 1 < w; ++c) {
      bool all = true;
      for (int dr = -1; dr <= 1 && all; ++dr) {
        for (int dc = -1; dc <= 1 && all; ++dc) all = grid.traversable(grid.index(c + dc, r + dr));
      }
      inside[grid.index(c, r)] = all;
    }
  }
  return inside;
}

TriangleMesh ground_surface(const ElevationGrid& grid) {
  const int w = grid.geometry.width;
  const int h = grid.geometry.height;
  constexpr std::uint32_t kNone = 0xFFFFFFFFU;
  TriangleMesh mesh;
  std::vector<std::uint32_t> vertex(grid.geometry.cells(), kNone);
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      const std::size_t i = grid.index(c, r);
      if (!grid.traversable(i)) continue;
      const Eigen::Vector2d xy = grid.geometry.cell_centre(c, r);
      vertex[i] = static_cast<std::uint32_t>(mesh.vertices.size());
      mesh.vertices.emplace_back(static_cast<float>(xy.x()), static_cast<float>(xy.y()),
                                 grid.elevation_m[i]);
    }
  }
  using Tri = Eigen::Matrix<std::uint32_t, 3, 1>;
  // Square (c, r) spans the centres of cells (c, r) .. (c + 1, r + 1). A flat
  // square (four ground corners at one height) is merged with its flat
  // neighbours of the same height into maximal rectangles, two triangles
  // each: floors and plateaus then cost a few triangles instead of two per
  // cell. Their edges meet the finer triangles beside them along straight
  // lines through shared heights, so the surface has no cracks.
  const int sw = w - 1;
  const int sh = h - 1;
  if (sw <= 0 || sh <= 0) return mesh;
  const auto corner = [&](int c, int r) { return vertex[grid.index(c, r)]; };
  const auto flat_height = [&](int c, int r, float& z) {
    const std::uint32_t a = corner(c, r);
    const std::uint32_t b = corner(c + 1, r);
    const std::uint32_t e = corner(c + 1, r + 1);
    const std::uint32_t d = corner(c, r + 1);
    if (a == kNone || b == kNone || e == kNone || d == kNone) return false;
    z = mesh.vertices[a].z();
    return mesh.vertices[b].z() == z && mesh.vertices[e].z() == z && mesh.vertices[d].z() == z;
  };
  std::vector<bool> used(static_cast<std::size_t>(sw) * static_cast<std::size_t>(sh), false);
  const auto at = [&](int c, int r) {
    return static_cast<std::size_t>(r) * static_cast<std::size_t>(sw) + static_cast<std::size_t>(c);
  };
  for (int r = 0; r < sh; ++r) {
    for (int c = 0; c < sw; ++c) {
      if (used[at(c, r)]) continue;
      float z = 0.0F;
      if (flat_height(c, r, z)) {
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
        const std::uint32_t a = corner(c, r);
        const std::uint32_t b = corner(c1 + 1, r);
        const std::uint32_t e = corner(c1 + 1, r1 + 1);
        const std::uint32_t d = corner(c, r1 + 1);
        mesh.triangles.push_back(Tri(a, b, e));
        mesh.triangles.push_back(Tri(a, e, d));
        continue;
      }
      used[at(c, r)] = true;
      // Counter-clockwise seen from above: a, b, e, d.
      const std::uint32_t a = corner(c, r);
      const std::uint32_t b = corner(c + 1, r);
      const std::uint32_t e = corner(c + 1, r + 1);
      const std::uint32_t d = corner(c, r + 1);
      const int known = (a != kNone) + (b != kNone) + (e != kNone) + (d != kNone);
      if (known < 3) continue;
      if (known == 3) {
        Tri t;
        int n = 0;
        for (std::uint32_t v : {a, b, e, d}) {
          if (v != kNone) t[n++] = v;
        }
        mesh.triangles.push_back(t);
        continue;
      }
      if (splits_along_ae(mesh.vertices[a].z(), mesh.vertices[b].z(), mesh.vertices[e].z(),
                          mesh.vertices[d].z())) {
        mesh.triangles.push_back(Tri(a, b, e));
        mesh.triangles.push_back(Tri(a, e, d));
      } else {
        mesh.triangles.push_back(Tri(a, b, d));
        mesh.triangles.push_back(Tri(b, e, d));
      }
    }
  }
  return mesh;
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
