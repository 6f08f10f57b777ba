#pragma once
/// \file
/// A compact, read-only copy of which finest-resolution voxels of an OcTree are
/// occupied: the occupancy oracle behind the Embree backend (origin checks,
/// exposed-face extraction) and the workload generator.

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace octomap {
class OcTree;
}

namespace incline::raycast {

/// An OctoMap key at the finest depth: one integer per axis in [0, 65535].
using VoxelKey = std::array<int, 3>;

/// OctoMap's mapping between metric coordinates and finest-level keys,
/// written out so that every backend rounds exactly as `OcTree::coordToKey`.
struct KeySpace {
  static constexpr int kTreeMaxVal = 32768;  ///< octomap's tree_max_val at depth 16
  double resolution{0.1};

  /// The key of `coord` on one axis, or false when it is outside the tree's
  /// addressable range (what `coordToKeyChecked` rejects).
  [[nodiscard]] bool key_of(double coord, int& key) const {
    const double scaled = (1.0 / resolution) * coord;
    if (!(scaled >= -kTreeMaxVal && scaled < kTreeMaxVal)) return false;
    key = floor_to_int(scaled) + kTreeMaxVal;
    return true;
  }
  /// std::floor for |x| < 2^31, without the libm call baseline x86-64 makes
  /// (the Embree hit path calls it per ray).
  [[nodiscard]] static int floor_to_int(double x) {
    const int i = static_cast<int>(x);
    return i - (x < static_cast<double>(i) ? 1 : 0);
  }
  [[nodiscard]] bool key_of(const Eigen::Vector3d& p, VoxelKey& key) const {
    return key_of(p.x(), key[0]) && key_of(p.y(), key[1]) && key_of(p.z(), key[2]);
  }
  /// Centre of key `key` on one axis (`OcTree::keyToCoord`).
  [[nodiscard]] double centre(int key) const {
    return (static_cast<double>(key - kTreeMaxVal) + 0.5) * resolution;
  }
  [[nodiscard]] Eigen::Vector3d centre(const VoxelKey& key) const {
    return {centre(key[0]), centre(key[1]), centre(key[2])};
  }
  /// Lower boundary of voxel `key` on one axis.
  [[nodiscard]] double lower(int key) const {
    return static_cast<double>(key - kTreeMaxVal) * resolution;
  }
};

/// Occupied voxels of an OcTree at its finest resolution. Pruned (coarser)
/// occupied leaves are expanded over their whole extent. Stored as 8x8x8-bit
/// bricks behind a dense brick index over the occupied bounding box.
/// All queries are const and thread-safe.
class VoxelGrid {
 public:
  /// Copies the occupied leaves of `tree` (`isNodeOccupied`).
  explicit VoxelGrid(const octomap::OcTree& tree);

  [[nodiscard]] const KeySpace& key_space() const { return frame_; }
  [[nodiscard]] double resolution() const { return frame_.resolution; }
  [[nodiscard]] bool empty() const { return occupied_count_ == 0; }
  /// Number of occupied finest-level voxels.
  [[nodiscard]] std::size_t occupied_count() const { return occupied_count_; }
  /// Number of occupied leaves of the tree it was built from (pruned leaves
  /// count once).
  [[nodiscard]] std::size_t occupied_leaves() const { return occupied_leaves_; }
  /// Smallest and largest occupied key on each axis (inclusive); meaningless when empty.
  [[nodiscard]] const VoxelKey& min_key() const { return min_; }
  [[nodiscard]] const VoxelKey& max_key() const { return max_; }
  /// Metric bounding box of the occupied voxels (their outer faces).
  [[nodiscard]] Eigen::Vector3d min_corner() const;
  [[nodiscard]] Eigen::Vector3d max_corner() const;
  /// Bytes held by this grid.
  [[nodiscard]] std::size_t memory_bytes() const;

  /// Whether voxel (kx, ky, kz) is occupied; false anywhere outside the map.
  [[nodiscard]] bool occupied(int kx, int ky, int kz) const {
    const auto x = static_cast<unsigned>(kx - min_[0]);
    const auto y = static_cast<unsigned>(ky - min_[1]);
    const auto z = static_cast<unsigned>(kz - min_[2]);
    if (x >= dims_[0] || y >= dims_[1] || z >= dims_[2]) return false;
    const std::int32_t brick =
        index_[(x >> 3U) + brick_dims_[0] * ((y >> 3U) + brick_dims_[1] * (z >> 3U))];
    if (brick < 0) return false;
    const std::uint64_t word = bits_[static_cast<std::size_t>(brick) * 8U + (z & 7U)];
    return ((word >> ((y & 7U) * 8U + (x & 7U))) & 1U) != 0U;
  }
  [[nodiscard]] bool occupied(const VoxelKey& k) const { return occupied(k[0], k[1], k[2]); }

  /// Calls `f(VoxelKey)` for every occupied voxel, brick by brick.
  template <class F>
  void for_each_occupied(F&& f) const {
    for (std::size_t i = 0; i < index_.size(); ++i) {
      if (index_[i] < 0) continue;
      const auto bx = static_cast<int>(i % brick_dims_[0]);
      const auto by = static_cast<int>((i / brick_dims_[0]) % brick_dims_[1]);
      const auto bz =
          static_cast<int>(i / (static_cast<std::size_t>(brick_dims_[0]) * brick_dims_[1]));
      const std::uint64_t* words = &bits_[static_cast<std::size_t>(index_[i]) * 8U];
      for (int z = 0; z < 8; ++z) {
        std::uint64_t w = words[z];
        while (w != 0U) {
          const int bit = __builtin_ctzll(w);
          w &= w - 1U;
          f(VoxelKey{min_[0] + bx * 8 + (bit & 7), min_[1] + by * 8 + (bit >> 3),
                     min_[2] + bz * 8 + z});
        }
      }
    }
  }

 private:
  void set(int kx, int ky, int kz);

  KeySpace frame_;
  VoxelKey min_{0, 0, 0};
  VoxelKey max_{-1, -1, -1};
  std::array<unsigned, 3> dims_{0, 0, 0};
  std::array<unsigned, 3> brick_dims_{0, 0, 0};
  std::vector<std::int32_t> index_;  ///< brick number or -1, x fastest
  std::vector<std::uint64_t> bits_;  ///< 8 words per brick: word = z, bit = 8 y + x
  std::size_t occupied_count_{0};
  std::size_t occupied_leaves_{0};
};

}  // namespace incline::raycast
