#include "incline/raycast/voxel_grid.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

#include <octomap/OcTree.h>

#include "octree_leaves.hpp"

namespace incline::raycast {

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
  double voxels = 0.0;  // finest-level voxels the leaves expand to
  int largest = 1;
  detail::for_each_occupied_leaf(tree, frame_, [&](const VoxelKey& leaf_lo, int size) {
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], leaf_lo[a]);
      hi[a] = std::max(hi[a], leaf_lo[a] + size - 1);
    }
    voxels += static_cast<double>(size) * size * size;
    largest = std::max(largest, size);
    ++occupied_leaves_;
    any = true;
  });
  if (!any) return;
  // A valid tree of a few coarse leaves can stand for 10^9 and more voxels
  // (a 71-byte file took 49 s and 1.1 GB here): refused, with what it asked.
  constexpr double kMaxVoxels = static_cast<double>(std::size_t{1} << 29U);
  if (voxels > kMaxVoxels) {
    throw std::runtime_error(
        "the octree's " + std::to_string(occupied_leaves_) + " occupied leaves expand to " +
        std::to_string(static_cast<unsigned long long>(voxels)) +
        " voxels at its resolution (the largest leaf " + std::to_string(largest) + "^3), over " +
        "the voxel grid's limit of 2^29: a tree pruned to coarse leaves over a large space");
  }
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
  detail::for_each_occupied_leaf(tree, frame_, [&](const VoxelKey& leaf_lo, int size) {
    for (int z = 0; z < size; ++z) {
      for (int y = 0; y < size; ++y) {
        for (int x = 0; x < size; ++x) set(leaf_lo[0] + x, leaf_lo[1] + y, leaf_lo[2] + z);
      }
    }
  });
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
