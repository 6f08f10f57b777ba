#pragma once
// The occupied leaves of an OcTree as finest-level key ranges, for the
// mapping code (raycast keeps its own copy: the modules stay independent).

#include <octomap/OcTree.h>

namespace incline::mapping::detail {

/// Calls `f(lo, size, log_odds)` for every occupied leaf of `tree`: the leaf
/// covers the finest-level keys [lo[a], lo[a] + size) on each axis.
template <class F>
void for_each_occupied_leaf(const octomap::OcTree& tree, F&& f) {
  const int depth = static_cast<int>(tree.getTreeDepth());
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const int size = 1 << (depth - static_cast<int>(it.getDepth()));
    // The centre of the leaf's lowest finest voxel, half a voxel inside it.
    const double offset = 0.5 * (size - 1) * tree.getResolution();
    const octomap::point3d c = it.getCoordinate();
    octomap::OcTreeKey lo;
    for (unsigned a = 0; a < 3; ++a) lo[a] = tree.coordToKey(static_cast<double>(c(a)) - offset);
    f(lo, size, it->getLogOdds());
  }
}

}  // namespace incline::mapping::detail
