#pragma once
/// \file
/// The range-sensor model of the correction (paper Eq. 5-7, Algorithm 1):
/// which readings a scan contributes, and how one reading scores against the
/// range the map predicts.

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "incline/core/ray_caster.hpp"
#include "incline/core/sensor_data.hpp"

namespace incline {

/// One correction source (mh_amcl's `correction_sources` entry). Each field:
/// its unit and where its default comes from (reasons and measurements:
/// bench/reports/parameter-defaults.md, by key). These are a laser's
/// defaults; the `default` preset (presets.hpp) gives a point cloud 300
/// effective readings and a cap of 15,000 readings a scan.
struct SourceParams {
  enum class Type { kLaser, kPointCloud };
  std::string name;  ///< as named in the inputs
  /// A ROS 2 bag's topic this source reads (`incline localize --bag`; empty:
  /// a LaserScan or PointCloud2 topic named after the source, /NAME)
  std::string topic;
  Type type{Type::kLaser};
  /// m, range std of the Gaussian (not widened for the map's voxels: measured); upstream
  double distance_perception_error{0.05};
  /// m, range of the expected-range casts (a laser: at most its range_max); measured
  double max_perception_distance{30.0};
  double min_perception_distance{0.0};  ///< m, point clouds: nearer points are skipped; upstream
  int point_step{1};                    ///< use every k-th usable reading; upstream
  /// Point clouds: keep one reading per cube of this side in the sensor
  /// frame, the first in scan order (0 = off). Near the sensor, where a
  /// lidar's rings crowd, most readings go; far ones, which hold heading in
  /// open terrain, stay. Before max_readings; measured
  double voxel_size_m{0.0};
  /// At most this many readings per scan, evenly spread (after point_step;
  /// 0 = all): the cost of a correction stays bounded whatever the lidar; measured
  int max_readings{0};
  /// One correction counts as at most this many independent readings, its
  /// log-likelihood scaled by min(1, this / readings used) (0 = no scaling); measured
  double effective_readings{100.0};
  /// Score readings with no return (+inf, or beyond the cast range) as
  /// "nothing within range"; false: skip them, for drivers that report a
  /// dropped reading as +inf (the Neato's; Nav2 AMCL's likelihood field
  /// skips them too); choice
  bool use_no_return{true};
};

/// Settings of the per-reading likelihood shared by all sources. A reading of
/// error e scores log((1 - f) N(e / sigma) + f), relative to a perfect match.
/// With the incidence terms p and t, a beam meeting its surface at incidence
/// theta (RayResult::incidence_cos) at range r is scored with sigma^2 = s^2 +
/// (p^2 + (r t sin theta)^2) / cos^2 theta (s = distance_perception_error):
/// the range error that p of position and t of tilt error cause there.
struct BeamModelParams {
  double likelihood_floor{0.05};            ///< f, the uniform term's weight; choice
  double hit_threshold_sigmas{2.0};         ///< a hit: error below this many sigma (Eq. 9); choice
  double surface_offset_m{0.0};             ///< m, added to every expected range; measured
  double incidence_position_sigma_m{0.03};  ///< p (m); p = t = 0: the plain sigma; measured
  double incidence_tilt_sigma_rad{0.02};    ///< t (rad); measured
};

/// The usable readings of a scan under `source`: NaN and too-near ranges
/// dropped, every `point_step`-th kept, ranges above `max_range_m` (and +inf)
/// turned into +inf ("no return"), a cloud's thinned to one per voxel
/// (`voxel_size_m`, a reading beyond the cast range counted where its beam
/// leaves it), then thinned evenly to `max_readings`. `max_range_m` is set to
/// the source's effective cast range.
Readings select_readings(const Scan2D& scan, const SourceParams& source, float& max_range_m);
/// The same for a point cloud: direction p / |p|, range |p|.
Readings select_readings(const PointCloud& cloud, const SourceParams& source, float& max_range_m);

/// log p(measured | expected) per reading, tabulated over the normalised
/// error so that millions of readings cost a lookup each.
class BeamLikelihood {
 public:
  explicit BeamLikelihood(const BeamModelParams& params = {});

  /// Score of one reading: its log-likelihood (<= 0, relative to a perfect
  /// match) and whether it is a hit.
  struct Score {
    float log_p;
    bool hit;
  };

  /// `measured_m` is +inf for "no return"; `result` is the cast from the
  /// particle. `inv_sigma` = 1 / distance_perception_error; the score widens
  /// it at grazing incidence (BeamModelParams::incidence_position_sigma_m),
  /// the hit test does not. A particle whose sensor is outside the map, or an
  /// invalid cast, scores the floor.
  [[nodiscard]] Score score(float measured_m, const RayResult& result, float inv_sigma) const {
    float expected = result.range_m + surface_offset_;
    switch (result.status) {
      case RayStatus::kHit:
      case RayStatus::kOriginOccupied:
        break;
      case RayStatus::kNoHit:
        if (std::isinf(measured_m)) return {0.0F, true};  // both "nothing within range"
        return {log_floor_, false};
      default:
        return {log_floor_, false};
    }
    if (std::isinf(measured_m)) return {log_floor_, false};
    const float u = std::abs(measured_m - expected) * inv_sigma;
    if (!widens_ || !(result.incidence_cos >= 0.0F)) return {lookup(u), u < hit_sigmas_};
    // sigma^2 = s^2 + extra: u_eff = u / sqrt(1 + extra / s^2).
    const float c = std::max(result.incidence_cos, kMinIncidenceCos);
    const float c2 = c * c;
    const float r = result.range_m;
    const float extra = (position_var_ + r * r * tilt_var_ * (1.0F - c2)) / c2;
    const float u_eff = u / std::sqrt(1.0F + extra * inv_sigma * inv_sigma);
    return {lookup(u_eff), u < hit_sigmas_};
  }

  /// log((1 - f) exp(-u^2 / 2) + f) at normalised error u (exact, no table).
  [[nodiscard]] double exact(double u) const;
  [[nodiscard]] float log_floor() const { return log_floor_; }

 private:
  static constexpr int kSteps = 64;  // table entries per sigma
  static constexpr int kSigmas = 8;  // beyond, the floor term dominates
  [[nodiscard]] float lookup(float u) const {
    const float s = u * static_cast<float>(kSteps);
    if (!(s < static_cast<float>(kSteps * kSigmas))) return log_floor_;
    const auto i = static_cast<int>(s);
    const float t = s - static_cast<float>(i);
    return table_[static_cast<std::size_t>(i)] +
           t * (table_[static_cast<std::size_t>(i) + 1] - table_[static_cast<std::size_t>(i)]);
  }
  /// Incidences below this count as this: the widening stays finite.
  static constexpr float kMinIncidenceCos = 0.01F;
  std::array<float, kSteps * kSigmas + 1> table_{};
  float position_var_{0.0F};
  float tilt_var_{0.0F};
  bool widens_{false};
  float log_floor_;
  float hit_sigmas_;
  float surface_offset_{0.0F};
  double floor_;
};

}  // namespace incline
