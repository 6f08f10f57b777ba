// The odometry's scale calibration (odometry_scale.hpp): the ratio of the
// estimate's travel to the odometry's, its prior, forgetting and gate.

#include "incline/core/odometry_scale.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "incline/core/random.hpp"

namespace incline {
namespace {

OdometryScaleParams params(double memory_m) {
  OdometryScaleParams p;
  p.memory_m = memory_m;
  return p;
}

// Odometry that reads 8 % long, estimates that jitter by 2 cm: the scale
// comes to 1 / 1.08 within 0.5 %, driving forwards or backwards.
TEST(OdometryScale, FindsTheRatioOfTheEstimatesTravelToTheOdometrys) {
  for (const double direction : {1.0, -1.0}) {
    OdometryScale scale(params(30.0));
    Rng rng(3);
    double jitter = 0.0;
    for (int k = 0; k < 1000; ++k) {  // 100 m in 0.1 m steps
      const double truth = 0.1 * direction;
      const double next_jitter = 0.02 * rng.normal();
      // The estimate's step: the true one, its jitter's change.
      ASSERT_TRUE(scale.add(truth + next_jitter - jitter, 1.08 * truth));
      jitter = next_jitter;
    }
    EXPECT_NEAR(scale.scale(), 1.0 / 1.08, 0.005) << direction;
  }
}

// The prior: a first metre moves the scale a little; the prior is
// forgotten like any travel, so after 100 m it is the data's.
TEST(OdometryScale, StartsAtOneAndForgetsThePrior) {
  OdometryScale scale(params(30.0));
  EXPECT_EQ(scale.scale(), 1.0);
  for (int k = 0; k < 10; ++k) ASSERT_TRUE(scale.add(0.09, 0.1));  // 1 m at 0.9
  EXPECT_GT(scale.scale(), 0.97);  // (4.8 + 0.9) / (4.8 + 1): the prior's 5 m still weigh
  EXPECT_LT(scale.scale(), 0.99);
  for (int k = 0; k < 1000; ++k) ASSERT_TRUE(scale.add(0.09, 0.1));
  EXPECT_NEAR(scale.scale(), 0.9, 1e-3);
}

// Where the estimate travels as the scaled odometry does (the scans see
// nothing along the track), the scale holds; it follows a change of the
// wheels' scale within a few memories.
TEST(OdometryScale, HoldsWhereTheEstimateFollowsTheOdometryAndForgetsOldTravel) {
  OdometryScale scale(params(10.0));
  for (int k = 0; k < 500; ++k) ASSERT_TRUE(scale.add(0.095, 0.1));
  const double learned = scale.scale();
  EXPECT_NEAR(learned, 0.95, 1e-3);
  for (int k = 0; k < 500; ++k) ASSERT_TRUE(scale.add(scale.scale() * 0.1, 0.1));
  EXPECT_NEAR(scale.scale(), learned, 1e-9);
  for (int k = 0; k < 500; ++k) ASSERT_TRUE(scale.add(0.105, 0.1));  // 50 m: 5 memories
  EXPECT_NEAR(scale.scale(), 1.05, 0.01);
}

// What is not travel is left out: a jump of the estimate, standing still,
// a non-finite step; calibration off adds nothing and reads 1; the scale
// stays within its bounds.
TEST(OdometryScale, LeavesOutJumpsStillnessAndNonFiniteStepsAndKeepsItsBounds) {
  OdometryScale scale(params(30.0));
  for (int k = 0; k < 100; ++k) ASSERT_TRUE(scale.add(0.1, 0.1));
  EXPECT_FALSE(scale.add(0.1 + 0.5, 0.1));  // a mode change of 0.5 m
  EXPECT_FALSE(scale.add(0.0, 0.0));
  EXPECT_FALSE(scale.add(std::numeric_limits<double>::quiet_NaN(), 0.1));
  EXPECT_FALSE(scale.add(0.1, std::numeric_limits<double>::infinity()));
  EXPECT_EQ(scale.steps(), 100U);
  EXPECT_NEAR(scale.scale(), 1.0, 1e-12);
  // Estimates that run twice as far as the odometry, just under the gate
  // every step: the scale stops at its bound, 1.25.
  for (int k = 0; k < 2000; ++k) (void)scale.add(scale.scale() * 0.1 + 0.2, 0.1);
  EXPECT_EQ(scale.scale(), 1.25);
  OdometryScale off(params(0.0));
  EXPECT_FALSE(off.enabled());
  EXPECT_FALSE(off.add(0.09, 0.1));
  EXPECT_EQ(off.scale(), 1.0);
}

}  // namespace
}  // namespace incline
