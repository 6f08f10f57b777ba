#include "incline/core/ray_caster.hpp"

namespace incline {

std::string_view to_string(RayStatus status) {
  switch (status) {
    case RayStatus::kHit:
      return "hit";
    case RayStatus::kNoHit:
      return "no_hit";
    case RayStatus::kOriginOccupied:
      return "origin_occupied";
    case RayStatus::kOriginOutsideMap:
      return "origin_outside_map";
    case RayStatus::kInvalidRay:
      return "invalid_ray";
  }
  return "unknown";
}

}  // namespace incline
