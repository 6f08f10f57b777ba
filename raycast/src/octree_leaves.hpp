#pragma once
// The occupied leaves of an OcTree as finest-level key ranges: the one place
// that turns a (possibly pruned) leaf into keys.

#include <stdexcept>

#include <octomap/OcTree.h>

#include "incline/raycast/voxel_grid.hpp"

namespace incline::raycast::detail {

/// Calls `f(lo, size)` for every occupied leaf of `tree`: the leaf covers the
/// finest-level keys [lo[a], lo[a] + size) on each axis.
template <class F>
void for_each_occupied_leaf(const octomap::OcTree& tree, const KeySpace& frame, F&& f) {
  const int depth = static_cast<int>(tree.getTreeDepth());
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const int size = 1 << (depth - static_cast<int>(it.getDepth()));
    // The centre of the leaf's lowest finest-level voxel, half a voxel away
    // from any boundary, so flooring it gives the exact key.
    const double offset = 0.5 * (size - 1) * frame.resolution;
    const octomap::point3d c = it.getCoordinate();
    VoxelKey lo{0, 0, 0};
    for (int a = 0; a < 3; ++a) {
      if (!frame.key_of(static_cast<double>(c(a)) - offset, lo[a])) {
        throw std::runtime_error("octree leaf outside the addressable key range");
      }
    }
    f(lo, size);
  }
}

}  // namespace incline::raycast::detail
