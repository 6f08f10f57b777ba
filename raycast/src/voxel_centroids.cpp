#include "incline/raycast/voxel_centroids.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace incline::raycast {

VoxelCentroids::VoxelCentroids(std::vector<Entry> entries) : entries_(std::move(entries)) {
  const auto by_key = [](const Entry& a, const Entry& b) { return a.key < b.key; };
  // A saved file holds them sorted: checked in one pass, not sorted again.
  if (!std::is_sorted(entries_.begin(), entries_.end(), by_key)) {
    std::stable_sort(entries_.begin(), entries_.end(), by_key);
  }
  entries_.erase(std::unique(entries_.begin(), entries_.end(),
                             [](const Entry& a, const Entry& b) { return a.key == b.key; }),
                 entries_.end());
  entries_.shrink_to_fit();
}

std::uint8_t VoxelCentroids::quantise(double fraction) {
  const double f = std::isfinite(fraction) ? std::clamp(fraction, 0.0, 1.0) : 0.5;
  return static_cast<std::uint8_t>(std::lround(f * 254.0));
}

std::optional<std::array<std::uint8_t, 3>> VoxelCentroids::at(const VoxelKey& key) const {
  const std::uint64_t k = pack(key);
  const auto it = std::lower_bound(entries_.begin(), entries_.end(), k,
                                   [](const Entry& e, std::uint64_t v) { return e.key < v; });
  if (it == entries_.end() || it->key != k) return std::nullopt;
  return it->fraction;
}

}  // namespace incline::raycast
