#pragma once
/// \file
/// The ray-cast contract: the one interface through which the filter asks
/// "how far is the map along this beam?". `core` declares it; the `raycast`
/// module implements it (Embree BVH and the OctoMap reference).

#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <span>
#include <string_view>

#include <Eigen/Core>

namespace incline {

/// What happened to one ray.
enum class RayStatus : std::uint8_t {
  kHit = 0,               ///< entered an occupied voxel whose centre is within max range
  kNoHit = 1,             ///< nothing occupied within max range
  kOriginOccupied = 2,    ///< the origin lies inside an occupied voxel (range 0)
  kOriginOutsideMap = 3,  ///< the origin lies outside the map's addressable volume
  kInvalidRay = 4,        ///< NaN/inf origin, zero/NaN direction, or max range not > 0
};

/// A short lower-case name for a status ("hit", "no_hit", ...), for reports.
std::string_view to_string(RayStatus status);

/// One ray of a batch.
struct Ray {
  Eigen::Vector3f origin{0.0F, 0.0F, 0.0F};     ///< map frame, metres
  Eigen::Vector3f direction{1.0F, 0.0F, 0.0F};  ///< need not be unit; must be finite, non-zero
  float max_range_m{30.0F};                     ///< > 0; +inf means unlimited
};

/// The answer for one ray.
struct RayResult {
  RayStatus status{RayStatus::kInvalidRay};
  /// kHit: distance from the origin to where the ray enters the first
  /// occupied voxel (its surface, not its centre). kNoHit: the ray's max range.
  /// kOriginOccupied: 0. Otherwise NaN.
  float range_m{0.0F};
  /// kHit and kOriginOccupied: centre of that voxel at the map's finest
  /// resolution (what OctoMap's castRay returns as `end`). Otherwise NaN.
  Eigen::Vector3f voxel_centre{0.0F, 0.0F, 0.0F};
  /// kHit: |cos| of the angle between the ray and the normal of the surface
  /// where it enters the hit (the voxel face it crosses, or a mesh's
  /// triangle): 1 head-on, towards 0 grazing. NaN for the other statuses.
  /// The beam model uses it to trust grazing readings less.
  float incidence_cos{std::numeric_limits<float>::quiet_NaN()};
};

/// Where a sensor is in the map frame: its beams start at `position` and a
/// beam direction d (sensor frame) points along `rotation * d`.
struct SensorFrame {
  Eigen::Matrix3f rotation{Eigen::Matrix3f::Identity()};
  Eigen::Vector3f position{0.0F, 0.0F, 0.0F};
};

/// A batch of rays as parallel arrays, as numpy and other column stores hold
/// them. The batch has `directions.size()` rays; `origins` and
/// `max_ranges_m` hold one element per ray, or one for all.
struct RayColumns {
  std::span<const Eigen::Vector3f> origins;
  std::span<const Eigen::Vector3f> directions;
  std::span<const float> max_ranges_m;
  [[nodiscard]] std::size_t size() const { return directions.size(); }
  /// Ray `i`, its origin and max range broadcast when given once.
  [[nodiscard]] Ray ray(std::size_t i) const {
    return {origins[origins.size() == 1 ? 0 : i], directions[i],
            max_ranges_m[max_ranges_m.size() == 1 ? 0 : i]};
  }
};

/// Where a column cast writes, one element per ray; `voxel_centres` may be
/// empty (not wanted).
struct ResultColumns {
  std::span<RayStatus> statuses;
  std::span<float> ranges_m;
  std::span<Eigen::Vector3f> voxel_centres;
  /// Stores `result` as ray `i`'s answer.
  void set(std::size_t i, const RayResult& result) const {
    statuses[i] = result.status;
    ranges_m[i] = result.range_m;
    if (!voxel_centres.empty()) voxel_centres[i] = result.voxel_centre;
  }
};

/// Throws std::invalid_argument naming the column whose length does not fit.
void check_columns(const RayColumns& rays, const ResultColumns& results);

/// Receives the results of beams `first_beam ..` of sensor frame `frame`.
using BeamSink =
    std::function<void(std::size_t frame, std::size_t first_beam, std::span<const RayResult>)>;

/// Casts batches of rays against an occupancy map.
///
/// Occupied means OctoMap's `isNodeOccupied`; unknown space counts as free.
/// A hit counts only when the hit voxel's centre lies within `max_range_m` of
/// the origin (OctoMap's castRay rule, so that backends agree ray for ray).
/// `cast` is const and safe to call from many threads at once; it spreads one
/// batch over the caster's own threads and never prints.
class RayCaster {
 public:
  virtual ~RayCaster() = default;

  /// Casts `rays[i]` into `results[i]`. Throws std::invalid_argument when the
  /// spans differ in length; per-ray problems are reported in the status.
  virtual void cast(std::span<const Ray> rays, std::span<RayResult> results) const = 0;

  /// Casts every beam of `directions` (sensor frame, unit or not) from every
  /// frame of `frames`, all with `max_range_m`: frames x directions rays in
  /// one batch, as the filter's correction needs them. Results arrive in
  /// blocks, each inside one frame, through `sink`; blocks may arrive in any
  /// order and from several threads at once, so `sink` must only write to
  /// places that belong to its block. Every beam is delivered exactly once.
  /// Same answers as `cast` on the equivalent rays. The default builds rays
  /// block by block and calls `cast`; backends override it to build the
  /// rays on their own threads.
  virtual void cast_beams(std::span<const SensorFrame> frames,
                          std::span<const Eigen::Vector3f> directions, float max_range_m,
                          const BeamSink& sink) const;

  /// Casts the rays of `rays` into `results`: the same answers as `cast`,
  /// without an array of `Ray` ever built for the batch (the rays are built
  /// block by block on the caster's threads), so a caller holding columns,
  /// as the Python module does, passes them as they are. Throws
  /// std::invalid_argument (`check_columns`) when the lengths disagree. The
  /// default casts block by block through `cast`; backends override it.
  virtual void cast_columns(const RayColumns& rays, const ResultColumns& results) const;

  /// The backend's name as the factory knows it ("embree", "octomap").
  [[nodiscard]] virtual std::string_view name() const = 0;
};

}  // namespace incline
