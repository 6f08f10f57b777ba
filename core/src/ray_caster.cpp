#include "incline/core/ray_caster.hpp"

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string>
#include <vector>

namespace incline {

std::string_view to_string(RayStatus status) {
  switch (status) {
    case RayStatus::kHit:
      return "hit";
    case RayStatus::kNoHit:
      return "no_hit";
    case RayStatus::kOriginOccupied:
      return "origin_occupied";
    case RayStatus::kOriginOutsideMap:
      return "origin_outside_map";
    case RayStatus::kInvalidRay:
      return "invalid_ray";
  }
  return "unknown";
}

void RayCaster::cast_beams(std::span<const SensorFrame> frames,
                           std::span<const Eigen::Vector3f> directions, float max_range_m,
                           const BeamSink& sink) const {
  // Several frames per batch so that `cast` has enough rays to spread.
  constexpr std::size_t kBatchRays = 1U << 16U;
  const std::size_t beams = directions.size();
  if (beams == 0 || frames.empty()) return;
  const std::size_t frames_per_batch = std::max<std::size_t>(1, kBatchRays / beams);
  std::vector<Ray> rays;
  std::vector<RayResult> results;
  for (std::size_t f0 = 0; f0 < frames.size(); f0 += frames_per_batch) {
    const std::size_t f1 = std::min(frames.size(), f0 + frames_per_batch);
    rays.resize((f1 - f0) * beams);
    results.resize(rays.size());
    for (std::size_t f = f0; f < f1; ++f) {
      for (std::size_t b = 0; b < beams; ++b) {
        Ray& ray = rays[(f - f0) * beams + b];
        ray.origin = frames[f].position;
        ray.direction = frames[f].rotation * directions[b];
        ray.max_range_m = max_range_m;
      }
    }
    cast(rays, results);
    for (std::size_t f = f0; f < f1; ++f) {
      sink(f, 0, std::span<const RayResult>(results).subspan((f - f0) * beams, beams));
    }
  }
}

void check_columns(const RayColumns& rays, const ResultColumns& results) {
  const std::size_t n = rays.size();
  auto check = [n](std::size_t size, bool broadcast, const char* name) {
    if (size == n || (broadcast && size == 1)) return;
    throw std::invalid_argument(std::string(name) + ": " + std::to_string(size) + " elements for " +
                                std::to_string(n) + " rays (expected " +
                                (broadcast ? "1 or " : "") + std::to_string(n) + ")");
  };
  if (n > 0) {
    check(rays.origins.size(), true, "origins");
    check(rays.max_ranges_m.size(), true, "max_ranges");
  }
  check(results.statuses.size(), false, "statuses");
  check(results.ranges_m.size(), false, "ranges");
  if (!results.voxel_centres.empty()) check(results.voxel_centres.size(), false, "voxel_centres");
}

void RayCaster::cast_columns(const RayColumns& rays, const ResultColumns& results) const {
  check_columns(rays, results);
  constexpr std::size_t kBatch = 1U << 16U;
  std::vector<Ray> batch;
  std::vector<RayResult> answers;
  for (std::size_t first = 0; first < rays.size(); first += kBatch) {
    const std::size_t n = std::min(kBatch, rays.size() - first);
    batch.resize(n);
    answers.resize(n);
    for (std::size_t i = 0; i < n; ++i) batch[i] = rays.ray(first + i);
    cast(batch, answers);
    for (std::size_t i = 0; i < n; ++i) results.set(first + i, answers[i]);
  }
}

}  // namespace incline
