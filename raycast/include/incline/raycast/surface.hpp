#pragma once
/// \file
/// A surface traced together with the voxels (EmbreeCaster): triangles, and
/// patches of a regular grid of vertices. A grid patch is Embree's grid
/// geometry: no index buffer and a compressed BVH, about a seventh of the
/// memory and a tenth of the build time of the same triangles (a 5000 x
/// 5000 heightfield: 0.5 GB and 1.2 s against 3.6 GB and 16 s), which is
/// what lets a square kilometre of ground at 0.2 m fit.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "incline/core/mesh.hpp"

namespace incline::raycast {

struct Surface {
  TriangleMesh triangles;
  /// Vertices of the grid, row-major, `grid_width` per row. Only the
  /// vertices the patches use need be meaningful (all must be finite).
  std::vector<Eigen::Vector3f> grid_vertices;
  std::uint32_t grid_width{0};
  /// A rectangle of grid vertices: columns [col, col + width), rows
  /// [row, row + height), at least 2 x 2 and at most 32767 each way. Each
  /// of its quads (c, r), (c + 1, r), (c + 1, r + 1), (c, r + 1) is the two
  /// triangles split along (c + 1, r) - (c, r + 1), as Embree splits them.
  struct Patch {
    std::uint32_t col{0};
    std::uint32_t row{0};
    std::uint16_t width{0};
    std::uint16_t height{0};
  };
  std::vector<Patch> patches;

  [[nodiscard]] bool empty() const { return triangles.triangles.empty() && patches.empty(); }
  /// Triangles in all: the mesh's and two per patch quad.
  [[nodiscard]] std::size_t triangle_count() const;
};

/// `surface` as one triangle mesh: the patches' quads split as Embree
/// splits them, appended to its triangles (for tests and export).
[[nodiscard]] TriangleMesh to_triangles(const Surface& surface);

/// Throws std::invalid_argument naming what is wrong: a triangle indexing
/// past the vertices, a non-finite vertex, a patch outside the grid or
/// smaller than 2 x 2.
void check_surface(const Surface& surface);

}  // namespace incline::raycast
