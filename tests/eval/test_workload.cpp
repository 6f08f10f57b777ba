#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include "incline/eval/workload.hpp"
#include "test_maps.hpp"

namespace incline::raycast {

using eval::make_rays;
using eval::PoseSamplingParams;
using eval::sample_sensor_poses;
namespace {

TEST(Workload, PosesStandInFreeSpaceAboveTheGround) {
  const auto tree = incline::testing::tree_with([](octomap::OcTree& t) {
    raycast::add_box(t, {-5, -5, -0.2}, {5, 5, 0});   // the ground, top at z = 0
    raycast::add_box(t, {-5, -5, 1.2}, {5, 0, 1.4});  // a low roof over half of it
  });
  const VoxelGrid grid(*tree);
  PoseSamplingParams p;
  p.count = 300;
  p.seed = 5;
  const auto poses = sample_sensor_poses(grid, p);
  ASSERT_EQ(poses.size(), 300U);
  for (const auto& pose : poses) {
    const Eigen::Vector3f t = pose.translation();
    // 0.5-1 m above the ground where it is open to the sky, or above the
    // roof's top; never under the roof (1.2 m of clearance < 1.5 m).
    const bool on_ground = t.z() >= 0.5F - 1e-4F && t.z() <= 1.0F + 1e-4F;
    const bool on_roof = t.z() >= 1.9F - 1e-4F && t.z() <= 2.4F + 1e-4F;
    EXPECT_TRUE(on_ground || on_roof) << t.transpose();
    if (on_roof) {
      EXPECT_LT(t.y(), 0.0F);
    }
    if (on_ground) {
      EXPECT_GE(t.y(), -1e-4F);
    }
    EXPECT_NEAR(pose.linear().determinant(), 1.0F, 1e-4F);
  }
  // Same seed, same poses; another seed, other poses.
  const auto again = sample_sensor_poses(grid, p);
  EXPECT_TRUE(again[17].isApprox(poses[17]));
  p.seed = 6;
  EXPECT_FALSE(sample_sensor_poses(grid, p)[17].isApprox(poses[17]));
}

TEST(Workload, RaysArePoseMajorWithThePatternRotated) {
  const std::vector<Eigen::Isometry3f> poses{
      Eigen::Isometry3f::Identity(),
      Eigen::Isometry3f(Eigen::Translation3f(1, 2, 3) *
                        Eigen::AngleAxisf(static_cast<float>(M_PI / 2), Eigen::Vector3f::UnitZ()))};
  const BeamPattern pattern = beam_pattern("hokuyo-ut");
  const auto rays = make_rays(poses, pattern, 12.0F);
  ASSERT_EQ(rays.size(), 2U * 1081U);
  EXPECT_EQ(rays[1081].origin, Eigen::Vector3f(1, 2, 3));
  // The middle beam looks along x in the sensor frame, along +y after the yaw.
  EXPECT_NEAR(rays[1081 + 540].direction.y(), 1.0F, 1e-6F);
  EXPECT_EQ(rays[5].max_range_m, 12.0F);
}

TEST(Workload, MapWithoutGroundIsAnError) {
  const auto tree = incline::testing::empty_tree();
  const VoxelGrid grid(*tree);
  EXPECT_THROW((void)sample_sensor_poses(grid, {}), std::runtime_error);
}

}  // namespace
}  // namespace incline::raycast
