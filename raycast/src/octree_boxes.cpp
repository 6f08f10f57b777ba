#include "incline/raycast/octree_boxes.hpp"

#include <octomap/OcTree.h>

namespace incline::raycast {

void add_box(octomap::OcTree& tree, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const double res = tree.getResolution();
  octomap::OcTreeKey klo;
  octomap::OcTreeKey khi;
  // The keys of the voxels whose centres are the first and last inside.
  if (!tree.coordToKeyChecked(octomap::point3d(static_cast<float>(lo.x() + 0.5 * res),
                                               static_cast<float>(lo.y() + 0.5 * res),
                                               static_cast<float>(lo.z() + 0.5 * res)),
                              klo) ||
      !tree.coordToKeyChecked(octomap::point3d(static_cast<float>(hi.x() - 0.5 * res),
                                               static_cast<float>(hi.y() - 0.5 * res),
                                               static_cast<float>(hi.z() - 0.5 * res)),
                              khi)) {
    return;
  }
  for (unsigned x = klo[0]; x <= khi[0]; ++x) {
    for (unsigned y = klo[1]; y <= khi[1]; ++y) {
      for (unsigned z = klo[2]; z <= khi[2]; ++z) {
        tree.updateNode(
            octomap::OcTreeKey(static_cast<octomap::key_type>(x), static_cast<octomap::key_type>(y),
                               static_cast<octomap::key_type>(z)),
            true, /*lazy_eval=*/true);
      }
    }
  }
}

void finish_tree(octomap::OcTree& tree) {
  tree.updateInnerOccupancy();
  tree.toMaxLikelihood();
  tree.prune();
}

}  // namespace incline::raycast
