#pragma once
/// \file
/// Where inside each voxel its surface lies. An occupancy voxel only says
/// that something is somewhere in its cube; a map built from a mesh or a
/// point cloud knows more: the centroid of the surface (or points) that
/// made it occupied. The terrain caster places each exposed face of such a
/// voxel at that centroid instead of the mid-plane (CasterParams::centroids),
/// which puts a wall where it is to within the quantisation (1/254 of a
/// voxel) instead of up to half a voxel off.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "incline/raycast/voxel_grid.hpp"

namespace incline::raycast {

class VoxelCentroids {
 public:
  /// One voxel's centroid: per axis the fraction of the voxel from its lower
  /// face, quantised to 0..254.
  struct Entry {
    std::uint64_t key;  ///< pack(key)
    std::array<std::uint8_t, 3> fraction;
  };

  VoxelCentroids() = default;
  /// Takes the entries in any order; a key given twice keeps its first.
  explicit VoxelCentroids(std::vector<Entry> entries);

  /// The voxel key packed as 16 bits per axis (x lowest).
  [[nodiscard]] static constexpr std::uint64_t pack(const VoxelKey& k) {
    return static_cast<std::uint64_t>(static_cast<std::uint16_t>(k[0])) |
           (static_cast<std::uint64_t>(static_cast<std::uint16_t>(k[1])) << 16U) |
           (static_cast<std::uint64_t>(static_cast<std::uint16_t>(k[2])) << 32U);
  }
  /// The voxel key of `pack(key)`.
  [[nodiscard]] static constexpr VoxelKey unpack(std::uint64_t packed) {
    return {static_cast<int>(packed & 0xFFFFU), static_cast<int>((packed >> 16U) & 0xFFFFU),
            static_cast<int>((packed >> 32U) & 0xFFFFU)};
  }
  /// The quantised fraction of a centroid at `fraction` (clamped to [0, 1]).
  [[nodiscard]] static std::uint8_t quantise(double fraction);

  /// The centroid of `key` (quantised fractions), or nothing.
  [[nodiscard]] std::optional<std::array<std::uint8_t, 3>> at(const VoxelKey& key) const;
  [[nodiscard]] std::size_t size() const { return entries_.size(); }
  [[nodiscard]] bool empty() const { return entries_.empty(); }
  [[nodiscard]] std::size_t memory_bytes() const { return entries_.capacity() * sizeof(Entry); }
  /// Sorted by key, one per key.
  [[nodiscard]] const std::vector<Entry>& entries() const { return entries_; }

 private:
  std::vector<Entry> entries_;  // sorted by key, unique
};

}  // namespace incline::raycast
