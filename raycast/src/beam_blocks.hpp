#pragma once
// The backends' RayCaster::cast_beams: frames x beams split into blocks of
// consecutive beams of one frame; each block's rays are built and traced on
// the thread that owns the block, so no batch-sized ray array is ever built.

#include <algorithm>
#include <array>
#include <cstddef>
#include <span>
#include <stdexcept>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "incline/core/ray_caster.hpp"

namespace incline::raycast::detail {

/// `trace(rays, results)` casts a span of rays on the calling thread.
template <class Trace>
void cast_beams_blocked(tbb::task_arena& arena, std::span<const SensorFrame> frames,
                        std::span<const Eigen::Vector3f> directions, float max_range_m,
                        const BeamSink& sink, const Trace& trace) {
  // A multiple of Embree's widest packet; 48 KB of scratch on the stack.
  constexpr std::size_t kBlock = 1024;
  const std::size_t beams = directions.size();
  if (beams == 0 || frames.empty()) return;
  const std::size_t blocks_per_frame = (beams + kBlock - 1) / kBlock;
  const std::size_t blocks = frames.size() * blocks_per_frame;
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks, 1),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                        std::array<Ray, kBlock> rays;
                        std::array<RayResult, kBlock> results;
                        for (std::size_t block = range.begin(); block != range.end(); ++block) {
                          const std::size_t f = block / blocks_per_frame;
                          const std::size_t first = (block % blocks_per_frame) * kBlock;
                          const std::size_t n = std::min(kBlock, beams - first);
                          const SensorFrame& frame = frames[f];
                          for (std::size_t b = 0; b < n; ++b) {
                            rays[b].origin = frame.position;
                            rays[b].direction = frame.rotation * directions[first + b];
                            rays[b].max_range_m = max_range_m;
                          }
                          const std::span<RayResult> out(results.data(), n);
                          trace(std::span<const Ray>(rays.data(), n), out);
                          sink(f, first, out);
                        }
                      });
  });
}

/// The backends' RayCaster::cast: `rays` in chunks of 1024 (a multiple of
/// Embree's packet width, so a packet holds consecutive rays: one particle's
/// beams when the caller orders them so), each traced by `trace` on one thread.
template <class Trace>
void cast_chunked(tbb::task_arena& arena, std::span<const Ray> rays, std::span<RayResult> results,
                  const Trace& trace) {
  if (rays.size() != results.size()) {
    throw std::invalid_argument("cast: rays and results differ in length");
  }
  constexpr std::size_t kChunk = 1024;
  const std::size_t chunks = (rays.size() + kChunk - 1) / kChunk;
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, chunks, 1),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        const std::size_t begin = r.begin() * kChunk;
                        const std::size_t end = std::min(rays.size(), r.end() * kChunk);
                        trace(rays.subspan(begin, end - begin),
                              results.subspan(begin, end - begin));
                      });
  });
}

/// The backends' RayCaster::cast_columns: each block of 1024 rays is
/// gathered from the columns, traced and scattered back on one thread.
template <class Trace>
void cast_columns_blocked(tbb::task_arena& arena, const RayColumns& rays,
                          const ResultColumns& results, const Trace& trace) {
  check_columns(rays, results);
  constexpr std::size_t kBlock = 1024;
  const std::size_t blocks = (rays.size() + kBlock - 1) / kBlock;
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks, 1),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                        std::array<Ray, kBlock> block_rays;
                        std::array<RayResult, kBlock> block_results;
                        for (std::size_t block = range.begin(); block != range.end(); ++block) {
                          const std::size_t first = block * kBlock;
                          const std::size_t n = std::min(kBlock, rays.size() - first);
                          for (std::size_t i = 0; i < n; ++i) block_rays[i] = rays.ray(first + i);
                          trace(std::span<const Ray>(block_rays.data(), n),
                                std::span<RayResult>(block_results.data(), n));
                          for (std::size_t i = 0; i < n; ++i) {
                            results.set(first + i, block_results[i]);
                          }
                        }
                      });
  });
}

}  // namespace incline::raycast::detail
