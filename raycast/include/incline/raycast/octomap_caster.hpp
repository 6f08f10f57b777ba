#pragma once
/// \file
/// The reference backend: OctoMap's own `castRay`, one call per ray, a batch
/// spread over the caster's threads (BatchedCaster).

#include <memory>

#include "incline/raycast/octree_ray_caster.hpp"

namespace incline::raycast {

/// Casts with `OcTree::castRay(origin, direction, end, ignoreUnknown = true,
/// maxRange)`, then measures the range to the hit voxel's entry face. The
/// max range passed to castRay is clipped to where the ray leaves the
/// bounding box of the occupied voxels, which changes no answer and saves the
/// walk through unknown space beyond the map.
class OctomapCaster final : public OctreeRayCaster {
 public:
  /// Keeps a reference to `tree`, which must outlive the caster.
  explicit OctomapCaster(const octomap::OcTree& tree, const CasterParams& params = {});
  ~OctomapCaster() override;
  OctomapCaster(const OctomapCaster&) = delete;
  OctomapCaster& operator=(const OctomapCaster&) = delete;

  [[nodiscard]] std::string_view name() const override { return "octomap"; }
  [[nodiscard]] const BuildInfo& build_info() const override;
  [[nodiscard]] double resolution() const override;

 protected:
  void trace(std::span<const Ray> rays, std::span<RayResult> results) const override;
  bool cast_ray_stop_at_unknown(const octomap::point3d& origin, const octomap::point3d& direction,
                                octomap::point3d& end, double maxRange) const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace incline::raycast
