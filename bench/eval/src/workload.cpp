#include "incline/eval/workload.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "incline/core/random.hpp"

namespace incline::eval {

using raycast::KeySpace;
using raycast::VoxelGrid;
using raycast::VoxelKey;

std::vector<Eigen::Isometry3f> sample_sensor_poses(const VoxelGrid& grid,
                                                   const PoseSamplingParams& params) {
  if (!(params.min_height_m >= 0.0) || !(params.max_height_m >= params.min_height_m)) {
    throw std::invalid_argument("pose sampling: need 0 <= min_height_m <= max_height_m");
  }
  const double res = grid.resolution();
  const int clear_voxels =
      static_cast<int>(std::ceil(std::max(params.clearance_m, params.max_height_m) / res)) + 1;
  std::vector<VoxelKey> ground;
  grid.for_each_occupied([&](const VoxelKey& k) {
    for (int dz = 1; dz <= clear_voxels; ++dz) {
      if (grid.occupied(k[0], k[1], k[2] + dz)) return;
    }
    ground.push_back(k);
  });
  if (ground.empty()) {
    throw std::runtime_error("the map has no occupied voxel with free space above it to stand on");
  }
  const KeySpace& frame = grid.key_space();
  std::vector<Eigen::Isometry3f> poses;
  poses.reserve(params.count);
  for (std::size_t i = 0; i < params.count; ++i) {
    Rng rng(params.seed, i);
    const auto pick = static_cast<std::size_t>(rng.uniform() * static_cast<double>(ground.size()));
    const VoxelKey& k = ground[std::min(pick, ground.size() - 1)];
    const double x = frame.lower(k[0]) + rng.uniform() * res;
    const double y = frame.lower(k[1]) + rng.uniform() * res;
    const double z = frame.lower(k[2] + 1) + rng.uniform(params.min_height_m, params.max_height_m);
    const double yaw = rng.uniform(-std::numbers::pi, std::numbers::pi);
    const double pitch = rng.normal(0.0, params.tilt_stddev_rad);
    const double roll = rng.normal(0.0, params.tilt_stddev_rad);
    Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();
    pose.translation() = Eigen::Vector3d(x, y, z).cast<float>();
    pose.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                     Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                     Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                        .toRotationMatrix()
                        .cast<float>();
    poses.push_back(pose);
  }
  return poses;
}

std::vector<Ray> make_rays(std::span<const Eigen::Isometry3f> poses, const BeamPattern& pattern,
                           float max_range_m) {
  std::vector<Ray> rays;
  rays.reserve(poses.size() * pattern.directions.size());
  for (const Eigen::Isometry3f& pose : poses) {
    for (const Eigen::Vector3f& d : pattern.directions) {
      rays.push_back(Ray{pose.translation(), pose.linear() * d, max_range_m});
    }
  }
  return rays;
}

std::unique_ptr<CorrectionWorkload> make_correction_workload(
    const VoxelGrid& grid, const RayCaster& caster, const BeamPattern& pattern,
    std::size_t particles, int point_step, float max_range_m, std::uint64_t seed) {
  PoseSamplingParams sampling;
  sampling.count = 1;
  sampling.seed = seed;
  const Eigen::Isometry3f truth = sample_sensor_poses(grid, sampling)[0];
  auto w = std::make_unique<CorrectionWorkload>();
  w->source.name = pattern.name;
  w->source.point_step = point_step;
  w->source.max_perception_distance = max_range_m;
  w->batch.source = &w->source;
  w->batch.max_range_m = max_range_m;
  std::vector<Eigen::Vector3f>& dirs = w->batch.readings.directions;
  for (std::size_t i = 0; i < pattern.directions.size();
       i += static_cast<std::size_t>(std::max(1, point_step))) {
    dirs.push_back(pattern.directions[i]);
  }
  SensorFrame frame;
  frame.rotation = truth.linear();
  frame.position = truth.translation();
  std::vector<float>& ranges = w->batch.readings.ranges_m;
  ranges.resize(dirs.size());
  caster.cast_beams({&frame, 1}, dirs, max_range_m,
                    [&](std::size_t, std::size_t first, std::span<const RayResult> rs) {
                      for (std::size_t b = 0; b < rs.size(); ++b) {
                        ranges[first + b] = rs[b].status == RayStatus::kHit
                                                ? rs[b].range_m
                                                : std::numeric_limits<float>::infinity();
                      }
                    });
  Rng noise(seed, 1ULL << 40U);
  for (float& r : ranges) {
    if (std::isfinite(r)) r += static_cast<float>(0.03 * noise.normal());
  }
  const Pose3 sensor(truth.translation().cast<double>(),
                     Eigen::Quaterniond(Eigen::Matrix3d(truth.linear().cast<double>())));
  w->particles.resize(particles);
  for (std::size_t i = 0; i < particles; ++i) {
    Rng rng(seed, i);
    const Pose3 offset =
        Pose3::from_xyz_rpy(0.1 * rng.normal(), 0.1 * rng.normal(), 0, 0, 0, 0.05 * rng.normal());
    w->particles.poses[i] = offset * sensor;  // jitter in the map frame
  }
  w->particles.set_uniform_weights();
  return w;
}

}  // namespace incline::eval
