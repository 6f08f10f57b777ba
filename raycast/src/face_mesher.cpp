#include "face_mesher.hpp"

#include <algorithm>

namespace incline::raycast::detail {

std::vector<FaceQuad> exposed_faces(const VoxelGrid& grid, bool merge) {
  std::vector<FaceQuad> quads;
  if (grid.empty()) return quads;
  const VoxelKey lo = grid.min_key();
  const VoxelKey hi = grid.max_key();

  // Bucket the exposed faces by orientation (axis, sign) and layer.
  // bucket[(axis * 2 + side) * extent[axis] + layer - lo[axis]] holds (u, w)
  // offsets from (lo[u], lo[w]) packed in 32 bits.
  std::array<int, 3> extent{};
  for (int a = 0; a < 3; ++a) extent[a] = hi[a] - lo[a] + 1;
  std::array<std::size_t, 6> base{};
  std::size_t total = 0;
  for (int o = 0; o < 6; ++o) {
    base[o] = total;
    total += static_cast<std::size_t>(extent[o / 2]);
  }
  std::vector<std::vector<std::uint32_t>> buckets(total);

  grid.for_each_occupied([&](const VoxelKey& k) {
    for (int a = 0; a < 3; ++a) {
      const int ua = (a + 1) % 3;
      const int wa = (a + 2) % 3;
      const auto packed = static_cast<std::uint32_t>(k[ua] - lo[ua]) |
                          (static_cast<std::uint32_t>(k[wa] - lo[wa]) << 16U);
      for (int side = 0; side < 2; ++side) {
        VoxelKey n = k;
        n[a] += side == 0 ? -1 : 1;
        if (!grid.occupied(n)) {
          buckets[base[a * 2 + side] + static_cast<std::size_t>(k[a] - lo[a])].push_back(packed);
        }
      }
    }
  });

  std::vector<std::uint8_t> mask;
  for (int o = 0; o < 6; ++o) {
    const int a = o / 2;
    const int ua = (a + 1) % 3;
    const int wa = (a + 2) % 3;
    const auto sign = static_cast<std::int8_t>(o % 2 == 0 ? -1 : 1);
    for (int layer = 0; layer < extent[a]; ++layer) {
      const auto& cells = buckets[base[o] + static_cast<std::size_t>(layer)];
      if (cells.empty()) continue;
      auto emit = [&](int u0, int u1, int w0, int w1) {
        quads.push_back(FaceQuad{
            static_cast<std::uint8_t>(a), sign, static_cast<std::uint16_t>(lo[a] + layer),
            static_cast<std::uint16_t>(lo[ua] + u0), static_cast<std::uint16_t>(lo[ua] + u1),
            static_cast<std::uint16_t>(lo[wa] + w0), static_cast<std::uint16_t>(lo[wa] + w1)});
      };
      if (!merge) {
        for (const std::uint32_t c : cells) {
          const auto u = static_cast<int>(c & 0xFFFFU);
          const auto w = static_cast<int>(c >> 16U);
          emit(u, u, w, w);
        }
        continue;
      }
      // Greedy meshing on a dense mask over this layer's bounding rectangle.
      int umin = extent[ua], umax = -1, wmin = extent[wa], wmax = -1;
      for (const std::uint32_t c : cells) {
        const auto u = static_cast<int>(c & 0xFFFFU);
        const auto w = static_cast<int>(c >> 16U);
        umin = std::min(umin, u);
        umax = std::max(umax, u);
        wmin = std::min(wmin, w);
        wmax = std::max(wmax, w);
      }
      const int width = umax - umin + 1;
      const int height = wmax - wmin + 1;
      mask.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), 0U);
      auto at = [&](int u, int w) -> std::uint8_t& {
        return mask[static_cast<std::size_t>(w) * static_cast<std::size_t>(width) +
                    static_cast<std::size_t>(u)];
      };
      for (const std::uint32_t c : cells) {
        at(static_cast<int>(c & 0xFFFFU) - umin, static_cast<int>(c >> 16U) - wmin) = 1U;
      }
      for (int w = 0; w < height; ++w) {
        for (int u = 0; u < width;) {
          if (at(u, w) == 0U) {
            ++u;
            continue;
          }
          int u_end = u + 1;  // grow along u
          while (u_end < width && at(u_end, w) != 0U) ++u_end;
          int w_end = w + 1;  // then grow along w while the whole row is set
          for (; w_end < height; ++w_end) {
            bool full = true;
            for (int x = u; x < u_end && full; ++x) full = at(x, w_end) != 0U;
            if (!full) break;
          }
          for (int y = w; y < w_end; ++y) {
            for (int x = u; x < u_end; ++x) at(x, y) = 0U;
          }
          emit(umin + u, umin + u_end - 1, wmin + w, wmin + w_end - 1);
          u = u_end;
        }
      }
    }
  }
  return quads;
}

}  // namespace incline::raycast::detail
