#pragma once
/// \file
/// The batched entry points every backend shares. A backend writes one
/// function, `trace`: cast a short run of rays on the calling thread. This
/// base owns the threads (a TBB arena, behind a pimpl) and turns `cast`,
/// `cast_beams` and `cast_columns` into runs of rays for it.

#include <cstddef>
#include <functional>
#include <memory>
#include <span>

#include "incline/core/ray_caster.hpp"

namespace incline::raycast {

/// A `RayCaster` whose batches are split into blocks of `kBlockRays`
/// consecutive rays, each traced on one thread of the caster's own arena.
class BatchedCaster : public RayCaster {
 public:
  /// Rays per block: a multiple of Embree's widest packet (16), so that a
  /// packet holds consecutive rays (one particle's beams when the caller
  /// orders them so), and small enough for per-block scratch on the stack.
  static constexpr std::size_t kBlockRays = 1024;

  ~BatchedCaster() override;
  BatchedCaster(const BatchedCaster&) = delete;
  BatchedCaster& operator=(const BatchedCaster&) = delete;

  /// Throws std::invalid_argument when the spans differ in length.
  void cast(std::span<const Ray> rays, std::span<RayResult> results) const final;
  /// Each block's rays are built from the frame and the beams on the thread
  /// that traces them: no batch-sized ray array is built.
  void cast_beams(std::span<const SensorFrame> frames, std::span<const Eigen::Vector3f> directions,
                  float max_range_m, const BeamSink& sink) const final;
  /// Each block is gathered from the columns, traced and scattered back on
  /// one thread.
  void cast_columns(const RayColumns& rays, const ResultColumns& results) const final;

 protected:
  /// `threads` the batches may use; 0 = all cores. Never changes
  /// process-wide TBB limits.
  explicit BatchedCaster(int threads);

  /// Casts `rays[i]` into `results[i]` on the calling thread. Called with
  /// runs that start at a multiple of `kBlockRays` of the batch; must be
  /// safe to call from several threads at once.
  virtual void trace(std::span<const Ray> rays, std::span<RayResult> results) const = 0;

  /// Runs `work` inside the caster's arena, so that a library's own TBB
  /// work (Embree's BVH build) keeps to the caster's threads.
  void run_in_arena(const std::function<void()>& work) const;

 private:
  /// Calls `body(first_block, end_block)` for ranges covering [0, blocks),
  /// in parallel on the arena's threads: the one parallel loop of the casters.
  void for_each_block_range(std::size_t blocks,
                            const std::function<void(std::size_t, std::size_t)>& body) const;

  struct Arena;  // tbb::task_arena
  std::unique_ptr<Arena> arena_;
};

}  // namespace incline::raycast
