#pragma once
/// \file
/// Ray casting against a triangle mesh with Embree: the simulator's sensors
/// see the world's exact geometry, never the voxel map.

#include <memory>

#include "incline/core/mesh.hpp"
#include "incline/raycast/batched_caster.hpp"

namespace incline::raycast {

/// An Embree triangle scene. `cast` reports kHit with `range_m` the exact
/// distance to the first surface within max range and `voxel_centre` the hit
/// point itself; kNoHit otherwise; kInvalidRay for NaN/inf origins, zero or
/// NaN directions and max ranges not > 0 (no origin is ever "occupied" or
/// "outside": a mesh has no inside). Self-contained: the mesh may be
/// destroyed after construction. Const and thread-safe.
class MeshCaster final : public BatchedCaster {
 public:
  /// Throws std::invalid_argument for an empty mesh or an index out of
  /// range, std::runtime_error when Embree fails. `threads` 0 = all cores.
  explicit MeshCaster(const TriangleMesh& mesh, int threads = 0);
  ~MeshCaster() override;
  MeshCaster(const MeshCaster&) = delete;
  MeshCaster& operator=(const MeshCaster&) = delete;

  [[nodiscard]] std::string_view name() const override { return "mesh"; }

 protected:
  void trace(std::span<const Ray> rays, std::span<RayResult> results) const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace incline::raycast
