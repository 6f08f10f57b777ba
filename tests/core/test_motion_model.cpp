#include "incline/core/motion_model.hpp"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace incline {
namespace {

struct Spread {
  double mean_x, mean_y, std_x, std_y, mean_yaw, std_yaw;
};

/// The odometry of a robot driving 2 m along an arc that turns 0.5 rad, at
/// fraction s of the way.
Pose3 arc(double s) {
  const double radius = 2.0 / 0.5;
  const double yaw = 0.5 * s;
  return Pose3::from_xyz_rpy(radius * std::sin(yaw), radius * (1.0 - std::cos(yaw)), 0, 0, 0, yaw);
}

/// Drives `particles` copies of the robot along the arc, predicting `steps`
/// times (Eq. 3: u = odom(t-1)^-1 odom(t)), and measures the spread.
Spread drive(int steps, const MotionParams& params, int particles = 4000) {
  std::vector<double> xs, ys, yaws;
  for (int i = 0; i < particles; ++i) {
    Rng rng(7, static_cast<std::uint64_t>(i));
    Pose3 p;
    for (int s = 0; s < steps; ++s) {
      const Pose3 u = arc(s / static_cast<double>(steps)).inverse() * arc((s + 1.0) / steps);
      p = sample_motion(p, u, params, rng);
    }
    xs.push_back(p.x());
    ys.push_back(p.y());
    yaws.push_back(p.yaw());
  }
  const auto stats = [](const std::vector<double>& v, double& mean, double& sd) {
    mean = 0;
    for (double x : v) mean += x;
    mean /= static_cast<double>(v.size());
    sd = 0;
    for (double x : v) sd += (x - mean) * (x - mean);
    sd = std::sqrt(sd / static_cast<double>(v.size() - 1));
  };
  Spread s{};
  stats(xs, s.mean_x, s.std_x);
  stats(ys, s.mean_y, s.std_y);
  stats(yaws, s.mean_yaw, s.std_yaw);
  return s;
}

TEST(MotionModel, StandingStillAddsNoNoise) {
  const Pose3 start = Pose3::from_xyz_rpy(1, 2, 0, 0, 0, 0.3);
  Rng rng(1);
  const Pose3 after = sample_motion(start, Pose3(), MotionParams{}, rng);
  EXPECT_TRUE(after.matrix().isApprox(start.matrix(), 1e-15));
}

TEST(MotionModel, MovesInTheParticleFrame) {
  MotionParams quiet;
  quiet.translation_noise = quiet.rotation_noise = quiet.heading_noise_per_m = 0.0;
  Rng rng(1);
  const Pose3 start = Pose3::from_xyz_rpy(1, 1, 0, 0, 0, std::numbers::pi / 2);
  const Pose3 after = sample_motion(start, Pose3::from_xyz_rpy(1, 0, 0, 0, 0, 0.1), quiet, rng);
  EXPECT_NEAR(after.x(), 1.0, 1e-12);
  EXPECT_NEAR(after.y(), 2.0, 1e-12);
  EXPECT_NEAR(after.yaw(), std::numbers::pi / 2 + 0.1, 1e-12);
}

// The paper's predict runs at 100 Hz; the same path at 10 Hz must spread the
// particles the same (seed 7, 4000 particles: std within 5 %, mean within
// 3 mm / 1 mrad).
TEST(MotionModel, SameDistributionAt10HzAnd100Hz) {
  const MotionParams params;
  const Spread slow = drive(20, params);   // 2 m at 1 m/s, 10 Hz
  const Spread fast = drive(200, params);  // the same at 100 Hz
  EXPECT_NEAR(slow.mean_x, fast.mean_x, 0.003);
  EXPECT_NEAR(slow.mean_y, fast.mean_y, 0.003);
  EXPECT_NEAR(slow.mean_yaw, fast.mean_yaw, 0.001);
  EXPECT_NEAR(slow.std_x / fast.std_x, 1.0, 0.05);
  EXPECT_NEAR(slow.std_y / fast.std_y, 1.0, 0.05);
  EXPECT_NEAR(slow.std_yaw / fast.std_yaw, 1.0, 0.05);
}

// A straight 1 m step: the position std is translation_noise * sqrt(1 m) in
// both axes and the heading std heading_noise_per_m * sqrt(1 m).
TEST(MotionModel, SpreadMatchesItsParameters) {
  MotionParams params;
  params.translation_noise = 0.05;
  params.heading_noise_per_m = 0.02;
  std::vector<double> x, y, yaw;
  for (int i = 0; i < 20000; ++i) {
    Rng rng(3, static_cast<std::uint64_t>(i));
    const Pose3 p = sample_motion(Pose3(), Pose3::from_xyz_rpy(1, 0, 0, 0, 0, 0), params, rng);
    x.push_back(p.x() - 1.0);
    y.push_back(p.y());
    yaw.push_back(p.yaw());
  }
  const auto rms = [](const std::vector<double>& v) {
    double s = 0;
    for (double e : v) s += e * e;
    return std::sqrt(s / static_cast<double>(v.size()));
  };
  // y also picks up x * yaw-noise, a second-order term (< 0.1 %).
  EXPECT_NEAR(rms(x), 0.05, 0.05 * 0.03);
  EXPECT_NEAR(rms(y), 0.05, 0.05 * 0.03);
  EXPECT_NEAR(rms(yaw), 0.02, 0.02 * 0.03);
}

// A particle's odometry scale multiplies the step, and walks by
// odom_scale_walk * sqrt(distance) per step.
TEST(MotionModel, OdometryScaleStretchesTheStepAndWalks) {
  MotionParams quiet;
  quiet.translation_noise = quiet.rotation_noise = quiet.heading_noise_per_m = 0.0;
  Rng rng(1);
  double scale = 1.1;
  const Pose3 after =
      sample_motion(Pose3(), Pose3::from_xyz_rpy(2, 0, 0, 0, 0, 0), quiet, rng, &scale);
  EXPECT_NEAR(after.x(), 2.2, 1e-12);
  EXPECT_EQ(scale, 1.1);  // no walk asked for
  quiet.odom_scale_walk = 0.01;
  std::vector<double> change;
  for (int i = 0; i < 20000; ++i) {
    Rng r(5, static_cast<std::uint64_t>(i));
    double s = 1.0;
    (void)sample_motion(Pose3(), Pose3::from_xyz_rpy(4, 0, 0, 0, 0, 0), quiet, r, &s);
    change.push_back(s - 1.0);
  }
  double ss = 0;
  for (double c : change) ss += c * c;
  EXPECT_NEAR(std::sqrt(ss / static_cast<double>(change.size())), 0.02,
              0.02 * 0.03);  // 0.01 sqrt(4)
}

}  // namespace
}  // namespace incline
