#include "incline/core/beam_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <unordered_set>

namespace incline {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

/// Keeps every `step`-th usable reading.
struct Subsampler {
  int step;
  int counter{0};
  bool keep() { return (counter++ % step) == 0; }
};

/// Thins `r` to at most `max_readings` (0 = no limit), evenly spread over the
/// scan: reading floor(k n / m) for k = 0 .. m - 1, so that a ring-major
/// cloud keeps every ring and an even share of each ring's azimuths.
void cap_readings(Readings& r, int max_readings) {
  const std::size_t n = r.ranges_m.size();
  if (max_readings <= 0 || n <= static_cast<std::size_t>(max_readings)) return;
  const auto m = static_cast<std::size_t>(max_readings);
  for (std::size_t k = 0; k < m; ++k) {
    const std::size_t i = k * n / m;  // >= k: the copy never overwrites a source still to read
    r.directions[k] = r.directions[i];
    r.ranges_m[k] = r.ranges_m[i];
  }
  r.directions.resize(m);
  r.ranges_m.resize(m);
}

/// Keeps the first reading (in scan order) of each cube of side `voxel_m`
/// in the sensor frame; a "no return" (+inf) reading is placed where its
/// beam leaves the cast range `max_range_m`, so far readings thin by
/// direction as near ones do by position.
void keep_one_per_voxel(Readings& r, double voxel_m, float max_range_m) {
  if (!(voxel_m > 0.0) || r.ranges_m.empty()) return;
  const double inv = 1.0 / voxel_m;
  // 21 bits a coordinate: +-2^20 voxels, more than any cast range needs at
  // the smallest voxel a config accepts (clamped, so never undefined).
  constexpr double kHalf = 1 << 20;
  const auto cell = [&](double v) {
    const double c = std::clamp(std::floor(v * inv), -kHalf, kHalf - 1.0) + kHalf;
    return static_cast<std::uint64_t>(c);
  };
  std::unordered_set<std::uint64_t> seen;
  seen.reserve(r.ranges_m.size());
  std::size_t kept = 0;
  for (std::size_t i = 0; i < r.ranges_m.size(); ++i) {
    const float range = std::isinf(r.ranges_m[i]) ? max_range_m : r.ranges_m[i];
    const Eigen::Vector3f p = r.directions[i] * range;
    const std::uint64_t key = cell(p.x()) << 42U | cell(p.y()) << 21U | cell(p.z());
    if (!seen.insert(key).second) continue;
    r.directions[kept] = r.directions[i];
    r.ranges_m[kept] = r.ranges_m[i];
    ++kept;
  }
  r.directions.resize(kept);
  r.ranges_m.resize(kept);
}

}  // namespace

Readings select_readings(const Scan2D& scan, const SourceParams& source, float& max_range_m) {
  max_range_m = std::min(static_cast<float>(source.max_perception_distance), scan.range_max_m);
  Readings out;
  Subsampler sub{std::max(1, source.point_step)};
  for (std::size_t i = 0; i < scan.ranges_m.size(); ++i) {
    const float r = scan.ranges_m[i];
    if (std::isnan(r) || r < scan.range_min_m || r <= 0.0F) continue;
    if (!source.use_no_return && r > max_range_m) continue;
    if (!sub.keep()) continue;
    const double a = scan.angle_min_rad + static_cast<double>(i) * scan.angle_increment_rad;
    out.directions.emplace_back(static_cast<float>(std::cos(a)), static_cast<float>(std::sin(a)),
                                0.0F);
    out.ranges_m.push_back(r > max_range_m ? kInf : r);
  }
  cap_readings(out, source.max_readings);
  return out;
}

Readings select_readings(const PointCloud& cloud, const SourceParams& source, float& max_range_m) {
  max_range_m = static_cast<float>(source.max_perception_distance);
  const auto min_range = static_cast<float>(source.min_perception_distance);
  Readings out;
  Subsampler sub{std::max(1, source.point_step)};
  for (const Eigen::Vector3f& p : cloud.points) {
    if (p.hasNaN()) continue;
    const float r = p.norm();
    if (!(r > 0.0F) || r < min_range) continue;
    if (!source.use_no_return && r > max_range_m) continue;
    if (!sub.keep()) continue;
    if (std::isinf(r)) continue;  // an infinite point has no direction
    out.directions.push_back(p / r);
    out.ranges_m.push_back(r > max_range_m ? kInf : r);
  }
  keep_one_per_voxel(out, source.voxel_size_m, max_range_m);
  cap_readings(out, source.max_readings);
  return out;
}

BeamLikelihood::BeamLikelihood(const BeamModelParams& params)
    : hit_sigmas_(static_cast<float>(params.hit_threshold_sigmas)),
      surface_offset_(static_cast<float>(params.surface_offset_m)),
      floor_(params.likelihood_floor) {
  position_var_ =
      static_cast<float>(params.incidence_position_sigma_m * params.incidence_position_sigma_m);
  tilt_var_ = static_cast<float>(params.incidence_tilt_sigma_rad * params.incidence_tilt_sigma_rad);
  widens_ = position_var_ > 0.0F || tilt_var_ > 0.0F;
  log_floor_ = static_cast<float>(std::log(floor_));
  for (std::size_t i = 0; i < table_.size(); ++i) {
    table_[i] = static_cast<float>(exact(static_cast<double>(i) / kSteps));
  }
}

double BeamLikelihood::exact(double u) const {
  return std::log((1.0 - floor_) * std::exp(-0.5 * u * u) + floor_);
}

}  // namespace incline
