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

/// One correction source (mh_amcl's `correction_sources` entry).
struct SourceParams {
  enum class Type { kLaser, kPointCloud };
  std::string name;  ///< as named in the inputs
  Type type{Type::kLaser};
  /// Range std sigma (m) of the Gaussian. Upstream's default; the paper's
  /// simulation config uses 0.15, which converged 1.5x worse on the ramp
  /// test world (tests/core/test_localizer.cpp).
  double distance_perception_error{0.05};
  /// Max range (m) of the expected-range casts; a laser uses the smaller of
  /// this and its scan's range_max. The paper's configs use 10 m, which
  /// castRay's cost forced; with Embree 30 m costs about 2x and cut the
  /// built-in world's mean error (2D + 3D) from 0.34 m to 0.08 m, the open
  /// terrain holding few features within 10 m.
  double max_perception_distance{30.0};
  /// Point clouds: nearer points (the robot's own body) are skipped.
  double min_perception_distance{0.0};
  /// Use every k-th usable reading (upstream `point_step`).
  int point_step{1};
  /// Neighbouring beams are not independent measurements (Probabilistic
  /// Robotics, section 6.3.4): one correction of this source counts as at
  /// most this many, its log-likelihood scaled by min(1, effective_readings
  /// / readings used). Nav2 AMCL reaches the same end by subsampling to
  /// `max_beams` = 60; here every reading still averages the noise. 0: no
  /// scaling (the plain product over all readings).
  double effective_readings{60.0};
};

/// Settings of the per-reading likelihood shared by all sources.
struct BeamModelParams {
  /// Weight of a uniform term mixed into the Gaussian, p = (1 - f) N + f
  /// (relative to the Gaussian's peak), so that one bad reading (a person,
  /// a map error) cannot zero a particle.
  double likelihood_floor{0.05};
  /// A reading is a hit (Algorithm 1) when its error is below this many
  /// sigma; both "no return" is a hit too.
  double hit_threshold_sigmas{2.0};
  /// Added to every expected range (m). The cast's range is where the ray
  /// enters the first occupied voxel; the surface that made it occupied lies
  /// inside it, on average half a voxel deeper. 0.05 (half of 0.1 m voxels)
  /// cut the small-world evaluation's mean error by only 7 %
  /// (tests/eval/test_evaluate.cpp), so the default leaves ranges as cast.
  double surface_offset_m{0.0};
  /// How uncertain the particle's pose is along the normal of the surface a
  /// beam hits (m), and in its tilt (rad): a particle's z and roll/pitch come
  /// from the map and the IMU, not from the scan, and are a few mm and a few
  /// mrad off. Along a beam that meets its surface at incidence theta
  /// (RayResult::incidence_cos), that shifts the expected range r by
  /// position / cos(theta) and by r * tilt * tan(theta), so the reading is
  /// scored with sigma^2 = s^2 + (position^2 + (r tilt sin theta)^2) /
  /// cos^2 theta (s = the source's distance_perception_error). A lidar's far
  /// ground returns meet the ground at 2-5 degrees: with the plain sigma a
  /// 5 mm change of z moves them by 2-3 sigma, and their scores, not the
  /// features, decide between particles. 0 and 0 (the default): sigma = s.
  double incidence_position_sigma_m{0.0};
  double incidence_tilt_sigma_rad{0.0};
};

/// The usable readings of a scan under `source`: NaN and too-near ranges
/// dropped, every `point_step`-th kept, ranges above `max_range_m` (and +inf)
/// turned into +inf ("no return"). `max_range_m` is set to the source's
/// effective cast range.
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
