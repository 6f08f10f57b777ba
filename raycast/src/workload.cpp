#include "incline/raycast/workload.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "incline/core/random.hpp"

namespace incline::raycast {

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
  const KeyFrame& frame = grid.frame();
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

}  // namespace incline::raycast
