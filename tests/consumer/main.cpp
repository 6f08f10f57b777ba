// Builds a one-wall OctoMap, casts one ray with each backend through the
// installed incline, and checks the answer.
#include <cmath>
#include <cstdio>

#include <octomap/OcTree.h>

#include "incline/raycast/octree_ray_caster.hpp"

int main() {
  octomap::OcTree tree(0.1);
  for (float y = -0.95F; y < 1.0F; y += 0.1F) {
    for (float z = -0.95F; z < 1.0F; z += 0.1F)
      tree.updateNode(octomap::point3d(2.05F, y, z), true);
  }
  for (const auto& backend : incline::raycast::caster_backends()) {
    const auto caster = incline::raycast::make_caster(backend, tree);
    const incline::Ray ray{{0.05F, 0.05F, 0.05F}, {1.0F, 0.0F, 0.0F}, 10.0F};
    incline::RayResult result;
    caster->cast({&ray, 1}, {&result, 1});
    if (result.status != incline::RayStatus::kHit || std::abs(result.range_m - 1.95F) > 1e-4F) {
      std::fprintf(stderr, "%s: wrong answer\n", backend.c_str());
      return 1;
    }
    std::printf("%s: hit at %.3f m\n", backend.c_str(), static_cast<double>(result.range_m));
  }
  return 0;
}
