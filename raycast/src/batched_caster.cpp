#include "incline/raycast/batched_caster.hpp"

#include <algorithm>
#include <array>
#include <stdexcept>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

namespace incline::raycast {
namespace {

constexpr std::size_t kBlock = BatchedCaster::kBlockRays;

std::size_t blocks_of(std::size_t rays) { return (rays + kBlock - 1) / kBlock; }

/// One block's rays and answers, for the entry points that build rays.
struct BlockScratch {
  std::array<Ray, kBlock> rays;
  std::array<RayResult, kBlock> results;
};

}  // namespace

struct BatchedCaster::Arena {
  mutable tbb::task_arena arena;  // task_arena::execute is thread-safe
  explicit Arena(int threads) : arena(threads > 0 ? threads : tbb::task_arena::automatic) {}
};

BatchedCaster::BatchedCaster(int threads) : arena_(std::make_unique<Arena>(threads)) {}

BatchedCaster::~BatchedCaster() = default;

void BatchedCaster::run_in_arena(const std::function<void()>& work) const {
  arena_->arena.execute(work);
}

void BatchedCaster::for_each_block_range(
    std::size_t blocks, const std::function<void(std::size_t, std::size_t)>& body) const {
  if (blocks == 0) return;
  arena_->arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks, 1),
                      [&](const tbb::blocked_range<std::size_t>& r) { body(r.begin(), r.end()); });
  });
}

void BatchedCaster::cast(std::span<const Ray> rays, std::span<RayResult> results) const {
  if (rays.size() != results.size()) {
    throw std::invalid_argument("cast: rays and results differ in length");
  }
  // The rays are already in memory: a range of blocks is traced in place.
  for_each_block_range(blocks_of(rays.size()), [&](std::size_t b0, std::size_t b1) {
    const std::size_t begin = b0 * kBlock;
    const std::size_t end = std::min(rays.size(), b1 * kBlock);
    trace(rays.subspan(begin, end - begin), results.subspan(begin, end - begin));
  });
}

void BatchedCaster::cast_beams(std::span<const SensorFrame> frames,
                               std::span<const Eigen::Vector3f> directions, float max_range_m,
                               const BeamSink& sink) const {
  const std::size_t beams = directions.size();
  if (beams == 0 || frames.empty()) return;
  // Blocks never straddle two frames, so that each reaches the sink whole.
  const std::size_t blocks_per_frame = blocks_of(beams);
  for_each_block_range(frames.size() * blocks_per_frame, [&](std::size_t b0, std::size_t b1) {
    BlockScratch s;
    for (std::size_t block = b0; block != b1; ++block) {
      const std::size_t f = block / blocks_per_frame;
      const std::size_t first = (block % blocks_per_frame) * kBlock;
      const std::size_t n = std::min(kBlock, beams - first);
      const SensorFrame& frame = frames[f];
      for (std::size_t b = 0; b < n; ++b) {
        s.rays[b].origin = frame.position;
        s.rays[b].direction = frame.rotation * directions[first + b];
        s.rays[b].max_range_m = max_range_m;
      }
      const std::span<RayResult> out(s.results.data(), n);
      trace(std::span<const Ray>(s.rays.data(), n), out);
      sink(f, first, out);
    }
  });
}

void BatchedCaster::cast_columns(const RayColumns& rays, const ResultColumns& results) const {
  check_columns(rays, results);
  for_each_block_range(blocks_of(rays.size()), [&](std::size_t b0, std::size_t b1) {
    BlockScratch s;
    for (std::size_t block = b0; block != b1; ++block) {
      const std::size_t first = block * kBlock;
      const std::size_t n = std::min(kBlock, rays.size() - first);
      for (std::size_t i = 0; i < n; ++i) s.rays[i] = rays.ray(first + i);
      trace(std::span<const Ray>(s.rays.data(), n), std::span<RayResult>(s.results.data(), n));
      for (std::size_t i = 0; i < n; ++i) results.set(first + i, s.results[i]);
    }
  });
}

}  // namespace incline::raycast
