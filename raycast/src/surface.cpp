#include "incline/raycast/surface.hpp"

#include <stdexcept>
#include <string>

namespace incline::raycast {

std::size_t Surface::triangle_count() const {
  std::size_t n = triangles.triangles.size();
  for (const Patch& p : patches) {
    n += 2U * static_cast<std::size_t>(p.width - 1U) * static_cast<std::size_t>(p.height - 1U);
  }
  return n;
}

TriangleMesh to_triangles(const Surface& surface) {
  check_surface(surface);
  TriangleMesh out = surface.triangles;
  const std::size_t w = surface.grid_width;
  for (const Surface::Patch& p : surface.patches) {
    for (std::uint32_t r = p.row; r + 1 < p.row + p.height; ++r) {
      for (std::uint32_t c = p.col; c + 1 < p.col + p.width; ++c) {
        const Eigen::Vector3f& a = surface.grid_vertices[r * w + c];
        const Eigen::Vector3f& b = surface.grid_vertices[r * w + c + 1];
        const Eigen::Vector3f& e = surface.grid_vertices[(r + 1) * w + c + 1];
        const Eigen::Vector3f& d = surface.grid_vertices[(r + 1) * w + c];
        out.add_triangle(a, b, d);
        out.add_triangle(b, e, d);
      }
    }
  }
  return out;
}

void check_surface(const Surface& surface) {
  const TriangleMesh& m = surface.triangles;
  for (const auto& t : m.triangles) {
    if (t.maxCoeff() >= m.vertices.size()) {
      throw std::invalid_argument("surface: a triangle indexes past the vertices");
    }
  }
  for (const Eigen::Vector3f& v : m.vertices) {
    if (!v.allFinite()) throw std::invalid_argument("surface: a triangle vertex is not finite");
  }
  if (surface.patches.empty()) return;
  const std::size_t w = surface.grid_width;
  const std::size_t rows = w == 0 ? 0 : surface.grid_vertices.size() / w;
  for (const Surface::Patch& p : surface.patches) {
    if (p.width < 2 || p.height < 2 || p.width > 32767 || p.height > 32767 ||
        p.col + std::size_t{p.width} > w || p.row + std::size_t{p.height} > rows) {
      throw std::invalid_argument("surface: a grid patch at (" + std::to_string(p.col) + ", " +
                                  std::to_string(p.row) + ") of " + std::to_string(p.width) +
                                  " x " + std::to_string(p.height) +
                                  " vertices is smaller than 2 x 2 or leaves the " +
                                  std::to_string(w) + " x " + std::to_string(rows) + " grid");
    }
    for (std::uint32_t r = p.row; r < p.row + p.height; ++r) {
      for (std::uint32_t c = p.col; c < p.col + p.width; ++c) {
        if (!surface.grid_vertices[r * w + c].allFinite()) {
          throw std::invalid_argument("surface: a grid vertex is not finite");
        }
      }
    }
  }
}

}  // namespace incline::raycast
