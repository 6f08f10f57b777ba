#include "incline/core/pose.hpp"

#include <numbers>

#include <gtest/gtest.h>

namespace incline {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Pose3, RollPitchYawRoundTrip) {
  for (const double roll : {-0.4, 0.0, 0.3}) {
    for (const double pitch : {-1.2, -0.2, 0.0, 0.5}) {
      for (const double yaw : {-3.0, -1.0, 0.0, 2.0, kPi}) {
        const Rpy r = Pose3::from_xyz_rpy(1, 2, 3, roll, pitch, yaw).rpy();
        EXPECT_NEAR(r.roll_rad, roll, 1e-12);
        EXPECT_NEAR(r.pitch_rad, pitch, 1e-12);
        EXPECT_NEAR(std::abs(wrap_angle(r.yaw_rad - yaw)), 0.0, 1e-12);
      }
    }
  }
}

TEST(Pose3, ComposeAndInverse) {
  const Pose3 a = Pose3::from_xyz_rpy(1.0, -2.0, 0.5, 0.1, -0.2, 0.7);
  const Pose3 b = Pose3::from_xyz_rpy(-0.3, 0.4, 0.2, -0.05, 0.3, -1.9);
  const Eigen::Matrix4d ab = a.matrix() * b.matrix();
  EXPECT_TRUE((a * b).matrix().isApprox(ab, 1e-12));
  EXPECT_TRUE((a * a.inverse()).matrix().isApprox(Eigen::Matrix4d::Identity(), 1e-12));
  const Eigen::Vector3d p(0.3, 0.2, -1.0);
  EXPECT_TRUE((a * p).isApprox((a.matrix() * p.homogeneous()).head<3>(), 1e-12));
  EXPECT_TRUE(Pose3::from_matrix(ab).matrix().isApprox(ab, 1e-12));
}

TEST(Pose3, YawMovesForwardAlongHeading) {
  const Pose3 robot = Pose3::from_xyz_rpy(0, 0, 0, 0, 0, kPi / 2);
  const Pose3 moved = robot * Pose3::from_xyz_rpy(1, 0, 0, 0, 0, 0);
  EXPECT_NEAR(moved.x(), 0.0, 1e-12);
  EXPECT_NEAR(moved.y(), 1.0, 1e-12);
}

TEST(Pose3, InterpolateEndsAndMiddle) {
  const Pose3 a = Pose3::from_xyz_rpy(0, 0, 0, 0, 0, 0.2);
  const Pose3 b = Pose3::from_xyz_rpy(2, 4, 0, 0, 0, 0.6);
  EXPECT_TRUE(a.interpolate(b, 0.0).matrix().isApprox(a.matrix()));
  EXPECT_TRUE(a.interpolate(b, 1.0).matrix().isApprox(b.matrix()));
  const Pose3 m = a.interpolate(b, 0.5);
  EXPECT_NEAR(m.x(), 1.0, 1e-12);
  EXPECT_NEAR(m.y(), 2.0, 1e-12);
  EXPECT_NEAR(m.yaw(), 0.4, 1e-12);
}

TEST(Pose3, WrapAngle) {
  EXPECT_NEAR(wrap_angle(3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_angle(-kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_angle(-0.5 - 4 * kPi), -0.5, 1e-12);
}

}  // namespace
}  // namespace incline
