#pragma once
/// \file
/// Voxelising what users have into the occupied voxels of a map, without
/// materialising points: triangles are rasterised exactly (every voxel a
/// triangle touches, none it does not), point clouds keyed point by point.
/// The result is a sorted list of voxels, column by column, from which the
/// OcTree and the elevation grid are both built (elevation_builder.hpp).
/// Memory is 12 bytes per occupied voxel, 16 more where it keeps where its
/// surface lies (VoxelCentroids), whatever the number of points or the size
/// of the triangles.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "incline/core/mesh.hpp"
#include "incline/raycast/voxel_centroids.hpp"

namespace octomap {
class OcTree;
}

namespace incline::mapping {

/// The occupied voxels of a map at one resolution, keyed as OctoMap keys
/// them (`OcTree::coordToKey`), sorted by column: y key, then x key, then z
/// key, so each (x, y) column's voxels are contiguous and ascending. With
/// each voxel, the height of the surface in it, which the elevation grid
/// takes as the ground's where the voxel is a column's top: a mesh's
/// highest point in it; a point cloud's mean point height (its highest
/// point is its noise's, 2-3 sigma above the surface); NaN when unknown,
/// e.g. voxels read back from an OcTree.
struct OccupiedVoxels {
  double resolution_m{0.1};
  std::vector<std::uint64_t> keys;  ///< pack(kx, ky, kz), ascending
  std::vector<float> surface_z_m;   ///< m, same order as `keys`
  /// Whether `surface_z_m` are the mean heights of points (a cloud), which
  /// on a slope are already near a cell's centre height, not its uphill
  /// edge's (ElevationBuildParams::centre_heights leaves them).
  bool heights_are_means{false};
  /// Where the surface lies inside the voxels, when the source knew: a
  /// mesh's surface_centroids, a point cloud's mean point per voxel; null
  /// otherwise (voxels read back from an OcTree).
  std::shared_ptr<const raycast::VoxelCentroids> centroids;

  [[nodiscard]] std::size_t size() const { return keys.size(); }
  [[nodiscard]] bool empty() const { return keys.empty(); }

  /// y key in bits 32-47, x key in 16-31, z key in 0-15: sorting the packed
  /// keys sorts by column, then height.
  [[nodiscard]] static constexpr std::uint64_t pack(unsigned kx, unsigned ky, unsigned kz) {
    return (static_cast<std::uint64_t>(ky) << 32U) | (static_cast<std::uint64_t>(kx) << 16U) |
           static_cast<std::uint64_t>(kz);
  }
  [[nodiscard]] static constexpr unsigned kx(std::uint64_t key) {
    return static_cast<unsigned>((key >> 16U) & 0xFFFFU);
  }
  [[nodiscard]] static constexpr unsigned ky(std::uint64_t key) {
    return static_cast<unsigned>((key >> 32U) & 0xFFFFU);
  }
  [[nodiscard]] static constexpr unsigned kz(std::uint64_t key) {
    return static_cast<unsigned>(key & 0xFFFFU);
  }
};

/// Every voxel at `resolution_m` that a triangle of `mesh` touches: the
/// triangle is clipped to each voxel column it crosses, and the column's
/// voxels from the lowest to the highest point of the clipped piece are
/// occupied. A point on a voxel boundary belongs to the voxel above it, as
/// OctoMap's keys floor. Degenerate triangles (a segment, a point) mark
/// what they touch too. Triangles with a non-finite vertex or outside the
/// addressable range (+-32768 voxels) are skipped. Runs in parallel over
/// bands of rows; the result does not depend on the number of threads.
/// Throws std::invalid_argument when the resolution is not > 0, no
/// triangle is usable, or the triangles would cover more than `max_voxels`
/// (estimated from their areas and perimeters before anything is
/// allocated; the default, 2^27, is about 2 GB of voxels: a square
/// kilometre at 0.1 m).
inline constexpr std::size_t kDefaultMaxVoxels = std::size_t{1} << 27U;
[[nodiscard]] OccupiedVoxels voxelise_triangles(const TriangleMesh& mesh, double resolution_m,
                                                std::size_t max_voxels = kDefaultMaxVoxels);

/// Where the triangles of `mesh` lie inside each voxel at `resolution_m`:
/// the area-weighted centroid of the triangles' share of the voxel,
/// sampled on a grid of a quarter voxel laid in each triangle's own plane
/// along its longest edge (a sliver costs its area, not its length
/// squared; a triangle smaller than a grid cell counts at its centroid;
/// a sliver's tips, thinner than a cell, go unsampled). Triangles with a non-finite
/// vertex or without area are skipped. Empty when that would take more
/// than `max_samples` samples (estimated before any is taken; the default,
/// 2^28, is about 10 s; the paper world at 0.05 m, 4.1 M voxels, took
/// 4.6 s more than its map without them and 0.55 GB at the peak): such
/// a map keeps its faces at the mid-plane.
inline constexpr std::size_t kDefaultMaxCentroidSamples = std::size_t{1} << 28U;
[[nodiscard]] raycast::VoxelCentroids surface_centroids(
    const TriangleMesh& mesh, double resolution_m,
    std::size_t max_samples = kDefaultMaxCentroidSamples);

/// voxelise_triangles with the surface's centroids (surface_centroids)
/// kept in the result: what a map built from a mesh holds.
[[nodiscard]] OccupiedVoxels voxelise_mesh(const TriangleMesh& mesh, double resolution_m);

/// Every voxel at `resolution_m` holding a finite point of `points` (others
/// skipped), with the mean of its points as its centroid
/// (OccupiedVoxels::centroids) and its surface height: a wall sampled by a
/// lidar sits where its points are, not at its voxels' mid-plane, and the
/// ground at its points' mean height, not at the highest of their noise. The same result on
/// any number of threads. Throws std::invalid_argument when the resolution
/// is not > 0 or no point is usable.
[[nodiscard]] OccupiedVoxels voxelise_points(std::span<const Eigen::Vector3f> points,
                                             double resolution_m);

/// voxelise_points for points that come in pieces (a file read in chunks):
/// `add` them, then `finish` once. The same voxels as one call on all of
/// them; memory follows the voxels, not the points.
class PointVoxeliser {
 public:
  /// Throws std::invalid_argument when the resolution is not > 0.
  explicit PointVoxeliser(double resolution_m);
  ~PointVoxeliser();
  PointVoxeliser(const PointVoxeliser&) = delete;
  PointVoxeliser& operator=(const PointVoxeliser&) = delete;
  void add(std::span<const Eigen::Vector3f> points);
  /// Throws std::invalid_argument when no point was usable.
  [[nodiscard]] OccupiedVoxels finish();

 private:
  struct State;
  std::unique_ptr<State> state_;
};

/// The occupied voxels of `tree` at its finest resolution (coarse leaves
/// expanded), with unknown tops.
[[nodiscard]] OccupiedVoxels voxels_of(const octomap::OcTree& tree);

/// An OcTree with exactly `voxels` occupied (maximum likelihood, pruned).
/// Throws std::invalid_argument when there is no voxel.
[[nodiscard]] std::unique_ptr<octomap::OcTree> octree_from_voxels(const OccupiedVoxels& voxels);

}  // namespace incline::mapping
