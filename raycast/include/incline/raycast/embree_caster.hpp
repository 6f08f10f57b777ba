#pragma once
/// \file
/// The fast backend: the occupied voxels of an OcTree as an Embree BVH.

#include <memory>

#include "incline/core/mesh.hpp"
#include "incline/raycast/octree_ray_caster.hpp"
#include "incline/raycast/surface.hpp"

namespace incline::raycast {

/// Builds, from the occupied voxels of an OcTree (pruned leaves at their real
/// size), only the voxel faces that border non-occupied space, merges
/// coplanar ones into maximal rectangles, and traces them as Embree quads in
/// packets of one particle's beams. The hit voxel is recovered exactly from
/// the quad and the hit point; an origin inside an occupied voxel is found by
/// an occupancy lookup before tracing (a surface mesh cannot see it).
/// Self-contained: the tree may be destroyed after construction.
class EmbreeCaster final : public OctreeRayCaster {
 public:
  explicit EmbreeCaster(const octomap::OcTree& tree, const CasterParams& params = {});
  /// The same, with `surface`'s triangles traced together with the voxel
  /// faces: whichever is nearer is hit. A triangle hit reports Embree's
  /// distance as the range (the max-range rule applies to it) and the voxel
  /// containing the hit point as its centre. Used to give the ground its
  /// smooth height from the elevation grid instead of voxel steps
  /// (mapping::ground_surface); such a caster no longer answers as OctoMap
  /// does, by design. Throws std::invalid_argument for a triangle indexing
  /// past the vertices or a non-finite vertex.
  EmbreeCaster(const octomap::OcTree& tree, TriangleMesh surface, const CasterParams& params = {});
  /// The same with a surface of triangles and grid patches (surface.hpp);
  /// throws what check_surface throws.
  EmbreeCaster(const octomap::OcTree& tree, Surface surface, const CasterParams& params = {});
  ~EmbreeCaster() override;
  EmbreeCaster(const EmbreeCaster&) = delete;
  EmbreeCaster& operator=(const EmbreeCaster&) = delete;

  [[nodiscard]] std::string_view name() const override { return "embree"; }
  [[nodiscard]] const BuildInfo& build_info() const override;
  [[nodiscard]] double resolution() const override;

 protected:
  void trace(std::span<const Ray> rays, std::span<RayResult> results) const override;

 private:
  struct Impl;  // Embree types live here only
  std::unique_ptr<Impl> impl_;
};

}  // namespace incline::raycast
