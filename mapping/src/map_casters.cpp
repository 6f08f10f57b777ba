#include "incline/mapping/map_casters.hpp"

#include <stdexcept>

#include <octomap/OcTree.h>

#ifdef INCLINE_HAVE_EMBREE
#include "incline/mapping/ground_surface.hpp"
#include "incline/raycast/embree_caster.hpp"
#endif

namespace incline::mapping {

std::vector<std::string> map_backends() {
  std::vector<std::string> backends = raycast::caster_backends();
#ifdef INCLINE_HAVE_EMBREE
  backends.emplace_back("terrain");
#endif
  return backends;
}

std::unique_ptr<raycast::OctreeRayCaster> make_map_caster(const std::string& backend,
                                                          const Map& map,
                                                          const raycast::CasterParams& params) {
  if (!map.octree) {
    throw std::invalid_argument(map.source.yaml.string() + ": the map has no octomap_file");
  }
  if (backend == "terrain") {
#ifdef INCLINE_HAVE_EMBREE
    const auto voxels = without_ground(*map.octree, map.grid);
    raycast::CasterParams p = params;
    // A voxel only says that a surface lies somewhere inside it: the faces
    // at mid-plane read walls half a voxel nearer (CasterParams).
    p.face_inset_voxels = 0.5;
    // Where the map knows better (built from a mesh), at the surface.
    p.centroids = map.centroids.get();
    p.geometry = raycast::CasterParams::Geometry::kMergedQuads;
    return std::make_unique<raycast::EmbreeCaster>(*voxels, terrain_surface(map.grid), p);
#else
    throw std::invalid_argument("backend terrain needs incline built with Embree");
#endif
  }
  return raycast::make_caster(backend, *map.octree, params);
}

}  // namespace incline::mapping
