#pragma once
/// \file
/// A triangle mesh: the exact geometry of a world, which the simulator casts
/// its sensors against (never the voxel map, which would be its own truth).

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace incline {

/// Vertices and the triangles that index them (map frame, metres).
struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Matrix<std::uint32_t, 3, 1>> triangles;

  /// Appends triangle (a, b, c).
  void add_triangle(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c);
  /// Appends the quad (a, b, c, d) as two triangles.
  void add_quad(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
                const Eigen::Vector3f& d);
  /// Appends the six faces of the axis-aligned box [lo, hi].
  void add_box(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi);
  /// Appends `other`'s triangles.
  void append(const TriangleMesh& other);
};

}  // namespace incline
