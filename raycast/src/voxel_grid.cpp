#include "incline/raycast/voxel_grid.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

#include <octomap/OcTree.h>

namespace incline::raycast {
namespace {

/// Finest-level key range [lo, lo + size) covered by the leaf at `it`.
struct LeafSpan {
  VoxelKey lo;
  int size;
};

LeafSpan leaf_span(const octomap::OcTree& tree, const octomap::OcTree::leaf_iterator& it,
                   const KeyFrame& frame) {
  const int size = 1 << (static_cast<int>(tree.getTreeDepth()) - static_cast<int>(it.getDepth()));
  // The centre of the leaf's lowest finest-level voxel, half a voxel away
  // from any boundary, so flooring it gives the exact key.
  const double offset = 0.5 * (size - 1) * frame.resolution;
  const octomap::point3d c = it.getCoordinate();
  LeafSpan span{{0, 0, 0}, size};
  for (int a = 0; a < 3; ++a) {
    if (!frame.key_of(static_cast<double>(c(a)) - offset, span.lo[a])) {
      throw std::runtime_error("octree leaf outside the addressable key range");
    }
  }
  return span;
}

}  // namespace

VoxelGrid::VoxelGrid(const octomap::OcTree& tree) {
  frame_.resolution = tree.getResolution();
  if (tree.getTreeDepth() != 16) {
    throw std::invalid_argument("only OcTrees of depth 16 are supported (got " +
                                std::to_string(tree.getTreeDepth()) + ")");
  }
  // Pass 1: bounding box of the occupied leaves.
  VoxelKey lo{std::numeric_limits<int>::max(), std::numeric_limits<int>::max(),
              std::numeric_limits<int>::max()};
  VoxelKey hi{std::numeric_limits<int>::min(), std::numeric_limits<int>::min(),
              std::numeric_limits<int>::min()};
  bool any = false;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const LeafSpan s = leaf_span(tree, it, frame_);
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], s.lo[a]);
      hi[a] = std::max(hi[a], s.lo[a] + s.size - 1);
    }
    any = true;
  }
  if (!any) return;
  min_ = lo;
  max_ = hi;
  std::size_t bricks_total = 1;
  for (int a = 0; a < 3; ++a) {
    dims_[a] = static_cast<unsigned>(hi[a] - lo[a] + 1);
    brick_dims_[a] = (dims_[a] + 7U) / 8U;
    bricks_total *= brick_dims_[a];
  }
  if (bricks_total > (std::size_t{1} << 31U)) {
    throw std::runtime_error("occupied bounding box too large for the voxel grid (" +
                             std::to_string(bricks_total) + " bricks)");
  }
  index_.assign(bricks_total, -1);

  // Pass 2: set every finest-level voxel of every occupied leaf.
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const LeafSpan s = leaf_span(tree, it, frame_);
    for (int z = 0; z < s.size; ++z) {
      for (int y = 0; y < s.size; ++y) {
        for (int x = 0; x < s.size; ++x) set(s.lo[0] + x, s.lo[1] + y, s.lo[2] + z);
      }
    }
  }
}

void VoxelGrid::set(int kx, int ky, int kz) {
  const auto x = static_cast<unsigned>(kx - min_[0]);
  const auto y = static_cast<unsigned>(ky - min_[1]);
  const auto z = static_cast<unsigned>(kz - min_[2]);
  std::int32_t& brick =
      index_[(x >> 3U) + brick_dims_[0] * ((y >> 3U) + brick_dims_[1] * (z >> 3U))];
  if (brick < 0) {
    brick = static_cast<std::int32_t>(bits_.size() / 8U);
    bits_.resize(bits_.size() + 8U, 0U);
  }
  std::uint64_t& word = bits_[static_cast<std::size_t>(brick) * 8U + (z & 7U)];
  const std::uint64_t mask = std::uint64_t{1} << ((y & 7U) * 8U + (x & 7U));
  if ((word & mask) == 0U) {
    word |= mask;
    ++occupied_count_;
  }
}

Eigen::Vector3d VoxelGrid::min_corner() const {
  return {frame_.lower(min_[0]), frame_.lower(min_[1]), frame_.lower(min_[2])};
}

Eigen::Vector3d VoxelGrid::max_corner() const {
  return {frame_.lower(max_[0] + 1), frame_.lower(max_[1] + 1), frame_.lower(max_[2] + 1)};
}

std::size_t VoxelGrid::memory_bytes() const {
  return sizeof(*this) + index_.capacity() * sizeof(std::int32_t) +
         bits_.capacity() * sizeof(std::uint64_t);
}

}  // namespace incline::raycast
