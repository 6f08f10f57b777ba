#pragma once
/// \file
/// The ray casters a map makes: every backend by name, over the map's
/// OctoMap, including "terrain", which needs the map's elevation grid too.

#include <memory>
#include <string>
#include <vector>

#include "incline/mapping/map.hpp"
#include "incline/raycast/octree_ray_caster.hpp"

namespace incline::mapping {

/// The backends `make_map_caster` knows: raycast::caster_backends()
/// ("embree", "octomap") and, with Embree, "terrain".
std::vector<std::string> map_backends();

/// The ray caster `backend` names over `map`: a raycast::make_caster backend
/// over the map's OctoMap, or "terrain": Embree over the voxels with the
/// ground of the elevation grid as a smooth surface in place of its voxel
/// steps (ground_surface.hpp), faces at their voxels' mid-plane, or at the
/// surface's centroid in the voxels `map.centroids` knows. The OctoMap
/// backend keeps a reference to `map.octree`, which the caller keeps alive.
/// Throws std::invalid_argument naming the map for a map without an
/// OctoMap, and the backend for an unknown one (listing the known ones).
std::unique_ptr<raycast::OctreeRayCaster> make_map_caster(const std::string& backend,
                                                          const Map& map,
                                                          const raycast::CasterParams& params);

}  // namespace incline::mapping
