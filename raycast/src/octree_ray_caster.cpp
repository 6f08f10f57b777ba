#include "incline/raycast/octree_ray_caster.hpp"

#include <array>
#include <limits>
#include <stdexcept>
#include <string>

#include "incline/raycast/embree_caster.hpp"
#include "incline/raycast/octomap_caster.hpp"

namespace incline::raycast {

bool OctreeRayCaster::castRay(const octomap::point3d& origin, const octomap::point3d& direction,
                              octomap::point3d& end, bool ignoreUnknown, double maxRange) const {
  if (!ignoreUnknown) return cast_ray_stop_at_unknown(origin, direction, end, maxRange);
  const Ray ray{
      {origin.x(), origin.y(), origin.z()},
      {direction.x(), direction.y(), direction.z()},
      maxRange > 0.0 ? static_cast<float>(maxRange) : std::numeric_limits<float>::infinity()};
  std::array<RayResult, 1> result;
  cast(std::span<const Ray>(&ray, 1), result);
  const RayResult& r = result[0];
  switch (r.status) {
    case RayStatus::kHit:
    case RayStatus::kOriginOccupied:
      end = octomap::point3d(r.voxel_centre.x(), r.voxel_centre.y(), r.voxel_centre.z());
      return true;
    case RayStatus::kNoHit:
      if (maxRange > 0.0) {
        const octomap::point3d unit = direction.normalized();
        end = origin + unit * static_cast<float>(maxRange);
      }
      return false;
    case RayStatus::kOriginOutsideMap:
    case RayStatus::kInvalidRay:
      return false;
  }
  return false;
}

bool OctreeRayCaster::cast_ray_stop_at_unknown(const octomap::point3d& /*origin*/,
                                               const octomap::point3d& /*direction*/,
                                               octomap::point3d& /*end*/,
                                               double /*maxRange*/) const {
  throw std::invalid_argument(
      std::string("castRay(ignoreUnknown = false) is not supported by the '") +
      std::string(name()) +
      "' backend: it treats unknown space as free; use the 'octomap' backend");
}

std::vector<std::string> caster_backends() {
#ifdef INCLINE_HAVE_EMBREE
  return {"embree", "octomap"};
#else
  return {"octomap"};
#endif
}

std::unique_ptr<OctreeRayCaster> make_caster(std::string_view backend, const octomap::OcTree& tree,
                                             const CasterParams& params) {
#ifdef INCLINE_HAVE_EMBREE
  if (backend == "embree") return std::make_unique<EmbreeCaster>(tree, params);
#endif
  if (backend == "octomap") return std::make_unique<OctomapCaster>(tree, params);
  std::string known;
  for (const auto& b : caster_backends()) known += (known.empty() ? "" : ", ") + b;
  throw std::invalid_argument("unknown ray-cast backend '" + std::string(backend) +
                              "' (known: " + known + ")");
}

}  // namespace incline::raycast
