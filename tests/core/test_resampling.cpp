#include "incline/core/resampling.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "incline/core/estimate.hpp"

namespace incline {
namespace {

/// n particles along x at x = i, weight growing with i.
ParticleSet ramp_of_weights(std::size_t n) {
  ParticleSet p;
  p.resize(n);
  double total = 0;
  for (std::size_t i = 0; i < n; ++i) {
    p.poses[i] = Pose3::from_xyz_rpy(static_cast<double>(i), 0, 0, 0, 0, 0);
    p.weights[i] = std::pow(1.2, static_cast<double>(i));
    total += p.weights[i];
  }
  for (double& w : p.weights) w /= total;
  return p;
}

TEST(Resampling, AdaptedCountStaysInBounds) {
  ReseedParams params;  // 60..200, step 30
  EXPECT_EQ(adapted_count(100, 0.1, params), 130U);
  EXPECT_EQ(adapted_count(190, 0.1, params), 200U);
  EXPECT_EQ(adapted_count(100, 0.9, params), 70U);
  EXPECT_EQ(adapted_count(70, 0.9, params), 60U);
  EXPECT_EQ(adapted_count(10, 0.9, params), 60U);  // upstream's unsigned underflow case
  EXPECT_EQ(adapted_count(100, 0.4, params), 100U);
  for (std::size_t n = 0; n < 400; n += 7) {
    for (const double q : {0.0, 0.3, 1.0}) {
      const std::size_t c = adapted_count(n, q, params);
      EXPECT_GE(c, params.min_particles);
      EXPECT_LE(c, params.max_particles);
    }
  }
}

// Paper reseed: the best (1 - losers) survive unchanged, the rest are noisy
// copies of the top `winners` (half-normal index), weights uniform after.
TEST(Resampling, ReseedKeepsTheBestAndCopiesWinners) {
  const ParticleSet before = ramp_of_weights(100);
  ParticleSet p = before;
  ReseedParams params;
  params.percentage_losers = 0.9;
  params.percentage_winners = 0.05;  // the top 5: x = 95..99
  renew(p, 100, params, 11, 0);
  ASSERT_EQ(p.size(), 100U);
  for (std::size_t i = 0; i < 10; ++i) {
    EXPECT_EQ(p.poses[i].x(), 99.0 - static_cast<double>(i));  // the ten best, in order
  }
  int near_best = 0;
  for (std::size_t i = 10; i < 100; ++i) {
    EXPECT_GT(p.poses[i].x(), 94.8);  // copies of x = 95..99 with 2 cm noise
    EXPECT_LT(p.poses[i].x(), 99.2);
    near_best += std::abs(p.poses[i].x() - 99.0) < 0.2 ? 1 : 0;
  }
  // Half-normal with std 2.5 over 5 winners: index 0 has P = 0.31.
  EXPECT_GT(near_best, 15);
  EXPECT_LT(near_best, 45);
  for (double w : p.weights) EXPECT_DOUBLE_EQ(w, 0.01);
}

TEST(Resampling, LowVarianceFollowsTheWeights) {
  ParticleSet p;
  p.resize(4);
  for (std::size_t i = 0; i < 4; ++i)
    p.poses[i] = Pose3::from_xyz_rpy(10.0 * static_cast<double>(i), 0, 0, 0, 0, 0);
  p.weights = {0.5, 0.25, 0.25, 0.0};
  ReseedParams params;
  params.method = ReseedParams::Method::kLowVariance;
  renew(p, 1000, params, 5, 0);
  int counts[4] = {0, 0, 0, 0};
  for (const Pose3& pose : p.poses) counts[std::lround(pose.x() / 10.0)]++;
  // Systematic resampling: each count is within one of N * w.
  EXPECT_NEAR(counts[0], 500, 1);
  EXPECT_NEAR(counts[1], 250, 1);
  EXPECT_NEAR(counts[2], 250, 1);
  EXPECT_EQ(counts[3], 0);
}

TEST(Resampling, SameSeedSameParticles) {
  ParticleSet a = ramp_of_weights(50);
  ParticleSet b = a;
  renew(a, 80, ReseedParams{}, 9, 3);
  renew(b, 80, ReseedParams{}, 9, 3);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.poses[i].x(), b.poses[i].x());
    EXPECT_EQ(a.poses[i].yaw(), b.poses[i].yaw());
  }
}

TEST(Estimate, WeightedMeanCircularYawAndCovariance) {
  ParticleSet p;
  p.resize(2);
  p.poses[0] = Pose3::from_xyz_rpy(0, 0, 0, 0, 0, std::numbers::pi - 0.1);
  p.poses[1] = Pose3::from_xyz_rpy(2, 4, 1, 0, 0, -std::numbers::pi + 0.1);
  p.weights = {0.75, 0.25};
  const PoseEstimate e = estimate(p);
  EXPECT_NEAR(e.pose.x(), 0.5, 1e-12);
  EXPECT_NEAR(e.pose.y(), 1.0, 1e-12);
  EXPECT_NEAR(e.pose.z(), 0.25, 1e-12);
  // Across +-pi the circular mean stays near pi, not near 0.
  EXPECT_GT(std::abs(e.pose.yaw()), std::numbers::pi - 0.1);
  EXPECT_NEAR(e.covariance(0, 0), 0.75 * 0.25 + 0.25 * 2.25, 1e-12);
  EXPECT_NEAR(e.covariance(0, 1), 0.75 * (-0.5) * (-1.0) + 0.25 * 1.5 * 3.0, 1e-12);
  EXPECT_LT(e.covariance(5, 5), 0.02);  // wrapped deviations: ~0.1 rad, not ~3
  EXPECT_TRUE(e.covariance.isApprox(e.covariance.transpose()));
}

// Renewal carries each particle's odometry scale with it: a copy of x = 99
// has x = 99's scale, under both methods.
TEST(Resampling, RenewalKeepsEachParticlesOdometryScale) {
  for (const auto method : {ReseedParams::Method::kReseed, ReseedParams::Method::kLowVariance}) {
    ParticleSet p = ramp_of_weights(100);
    for (std::size_t i = 0; i < p.size(); ++i)
      p.odom_scales[i] = 1.0 + 0.001 * static_cast<double>(i);
    ReseedParams params;
    params.method = method;
    renew(p, 80, params, 3, 0);
    ASSERT_EQ(p.odom_scales.size(), 80U);
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double source = std::round(p.poses[i].x());  // jitter is 2 cm
      EXPECT_DOUBLE_EQ(p.odom_scales[i], 1.0 + 0.001 * source);
    }
  }
}

}  // namespace
}  // namespace incline
