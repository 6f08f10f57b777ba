#pragma once
/// \file
/// Realistic ray-casting workloads over a voxel map: sensor poses standing in
/// free space above the map's ground, and the rays of a beam pattern from
/// each. Used by `incline raycast verify|bench` and the benchmarks.

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <Eigen/Geometry>

#include "incline/core/beam_pattern.hpp"
#include "incline/core/correction.hpp"
#include "incline/core/ray_caster.hpp"
#include "incline/raycast/voxel_grid.hpp"

namespace incline::eval {

/// How sensor poses are drawn.
struct PoseSamplingParams {
  std::size_t count{200};         ///< poses (particles); 200 as in the paper's runs
  double min_height_m{0.5};       ///< sensor height above the ground voxel's top, lower bound
  double max_height_m{1.0};       ///< ... upper bound
  double clearance_m{1.5};        ///< free space required above a ground voxel
  double tilt_stddev_rad{0.035};  ///< roll and pitch standard deviation (about 2 deg)
  std::uint64_t seed{1};          ///< pose i uses random stream (seed, i)
};

/// Draws `params.count` sensor poses (map frame). A pose stands above a
/// "ground" voxel: an occupied voxel with `clearance_m` of non-occupied space
/// above it, chosen uniformly among all such voxels, at a uniform x, y within
/// its top face and a uniform height above it; yaw is uniform, roll and pitch
/// are normal. Throws std::runtime_error when the map has no such voxel.
std::vector<Eigen::Isometry3f> sample_sensor_poses(const raycast::VoxelGrid& grid,
                                                   const PoseSamplingParams& params);

/// The rays of `pattern` from every pose, pose-major (all beams of pose 0,
/// then pose 1, ...), each with max range `max_range_m`.
std::vector<Ray> make_rays(std::span<const Eigen::Isometry3f> poses, const BeamPattern& pattern,
                           float max_range_m);

/// A filter's state at one correction, for benchmarks: particles scattered
/// around a true sensor pose (0.1 m in x and y, 0.05 rad in yaw: upstream's
/// init errors) and the readings the sensor took there.
struct CorrectionWorkload {
  ParticleSet particles;  ///< sensor poses (the extrinsic is the identity)
  SourceParams source;
  SourceBatch batch;  ///< points at `source`: do not copy the workload
  CorrectionWorkload() = default;
  CorrectionWorkload(const CorrectionWorkload&) = delete;
  CorrectionWorkload& operator=(const CorrectionWorkload&) = delete;
};

/// Builds a correction workload on `grid`'s map: the true pose from
/// `sample_sensor_poses` (stream `seed`), every `point_step`-th beam of
/// `pattern`, ranges cast by `caster` with 3 cm Gaussian noise ("no return"
/// beyond `max_range_m`).
std::unique_ptr<CorrectionWorkload> make_correction_workload(const raycast::VoxelGrid& grid,
                                                             const RayCaster& caster,
                                                             const BeamPattern& pattern,
                                                             std::size_t particles, int point_step,
                                                             float max_range_m, std::uint64_t seed);

}  // namespace incline::eval
