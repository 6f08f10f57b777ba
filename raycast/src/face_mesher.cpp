#include "face_mesher.hpp"

#include <algorithm>

namespace incline::raycast::detail {

namespace {

/// The inset level of voxel `k`'s face on axis `a` looking to `side` (0:
/// down the axis, 1: up): the centroid's distance from that outer face.
std::uint8_t inset_level(const VoxelCentroids* centroids, const VoxelKey& k, int a, int side) {
  if (centroids == nullptr) return FaceQuad::kDefaultInset;
  const auto c = centroids->at(k);
  if (!c) return FaceQuad::kDefaultInset;
  const std::uint8_t f = (*c)[static_cast<std::size_t>(a)];
  return side == 0 ? f : static_cast<std::uint8_t>(254U - f);
}

}  // namespace

std::vector<FaceQuad> exposed_faces(const VoxelGrid& grid, bool merge,
                                    const VoxelCentroids* centroids) {
  std::vector<FaceQuad> quads;
  if (grid.empty()) return quads;
  const VoxelKey lo = grid.min_key();
  const VoxelKey hi = grid.max_key();

  // Bucket the exposed faces by orientation (axis, sign) and layer.
  // bucket[(axis * 2 + side) * extent[axis] + layer - lo[axis]] holds (u, w)
  // offsets from (lo[u], lo[w]) in bits 0-15 and 16-31 and the face's
  // inset level in bits 32-39.
  std::array<int, 3> extent{};
  for (int a = 0; a < 3; ++a) extent[a] = hi[a] - lo[a] + 1;
  std::array<std::size_t, 6> base{};
  std::size_t total = 0;
  for (int o = 0; o < 6; ++o) {
    base[o] = total;
    total += static_cast<std::size_t>(extent[o / 2]);
  }
  std::vector<std::vector<std::uint64_t>> buckets(total);

  grid.for_each_occupied([&](const VoxelKey& k) {
    for (int a = 0; a < 3; ++a) {
      const int ua = (a + 1) % 3;
      const int wa = (a + 2) % 3;
      const auto packed = static_cast<std::uint64_t>(k[ua] - lo[ua]) |
                          (static_cast<std::uint64_t>(k[wa] - lo[wa]) << 16U);
      for (int side = 0; side < 2; ++side) {
        VoxelKey n = k;
        n[a] += side == 0 ? -1 : 1;
        if (!grid.occupied(n)) {
          const std::uint64_t level = inset_level(centroids, k, a, side);
          buckets[base[a * 2 + side] + static_cast<std::size_t>(k[a] - lo[a])].push_back(
              packed | (level << 32U));
        }
      }
    }
  });

  // The greedy mask holds 1 + the inset level (0: no face).
  std::vector<std::uint16_t> mask;
  for (int o = 0; o < 6; ++o) {
    const int a = o / 2;
    const int ua = (a + 1) % 3;
    const int wa = (a + 2) % 3;
    const auto sign = static_cast<std::int8_t>(o % 2 == 0 ? -1 : 1);
    for (int layer = 0; layer < extent[a]; ++layer) {
      const auto& cells = buckets[base[o] + static_cast<std::size_t>(layer)];
      if (cells.empty()) continue;
      auto emit = [&](int u0, int u1, int w0, int w1, unsigned level) {
        quads.push_back(FaceQuad{
            static_cast<std::uint8_t>(a), sign, static_cast<std::uint16_t>(lo[a] + layer),
            static_cast<std::uint16_t>(lo[ua] + u0), static_cast<std::uint16_t>(lo[ua] + u1),
            static_cast<std::uint16_t>(lo[wa] + w0), static_cast<std::uint16_t>(lo[wa] + w1),
            static_cast<std::uint8_t>(level)});
      };
      const auto u_of = [](std::uint64_t c) { return static_cast<int>(c & 0xFFFFU); };
      const auto w_of = [](std::uint64_t c) { return static_cast<int>((c >> 16U) & 0xFFFFU); };
      const auto level_of = [](std::uint64_t c) { return static_cast<unsigned>(c >> 32U); };
      if (!merge) {
        for (const std::uint64_t c : cells) emit(u_of(c), u_of(c), w_of(c), w_of(c), level_of(c));
        continue;
      }
      // Greedy meshing on a dense mask over this layer's bounding rectangle.
      int umin = extent[ua], umax = -1, wmin = extent[wa], wmax = -1;
      for (const std::uint64_t c : cells) {
        const int u = u_of(c);
        const int w = w_of(c);
        umin = std::min(umin, u);
        umax = std::max(umax, u);
        wmin = std::min(wmin, w);
        wmax = std::max(wmax, w);
      }
      const int width = umax - umin + 1;
      const int height = wmax - wmin + 1;
      mask.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), 0U);
      auto at = [&](int u, int w) -> std::uint16_t& {
        return mask[static_cast<std::size_t>(w) * static_cast<std::size_t>(width) +
                    static_cast<std::size_t>(u)];
      };
      for (const std::uint64_t c : cells) {
        at(u_of(c) - umin, w_of(c) - wmin) = static_cast<std::uint16_t>(1U + level_of(c));
      }
      for (int w = 0; w < height; ++w) {
        for (int u = 0; u < width;) {
          const std::uint16_t v = at(u, w);
          if (v == 0U) {
            ++u;
            continue;
          }
          int u_end = u + 1;  // grow along u over faces at the same inset
          while (u_end < width && at(u_end, w) == v) ++u_end;
          int w_end = w + 1;  // then grow along w while the whole row matches
          for (; w_end < height; ++w_end) {
            bool full = true;
            for (int x = u; x < u_end && full; ++x) full = at(x, w_end) == v;
            if (!full) break;
          }
          for (int y = w; y < w_end; ++y) {
            for (int x = u; x < u_end; ++x) at(x, y) = 0U;
          }
          emit(umin + u, umin + u_end - 1, wmin + w, wmin + w_end - 1, v - 1U);
          u = u_end;
        }
      }
    }
  }
  return quads;
}

}  // namespace incline::raycast::detail
