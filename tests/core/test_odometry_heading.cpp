// The odometry's heading calibration (odometry_heading.hpp): a fit of the
// estimate's yaw change on the odometry's turn and travel, its prior,
// forgetting, gate and bounds.

#include "incline/core/odometry_heading.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "incline/core/random.hpp"

namespace incline {
namespace {

OdometryHeadingParams params(double memory_m) {
  OdometryHeadingParams p;
  p.memory_m = memory_m;
  return p;
}

// A route of 10 m straights and quarter turns (left and right, turning while
// driving), 0.1 m steps. The odometry's turns read `turn_error` long and it
// drifts `drift` rad per metre; the estimate's yaw is the truth plus a
// 0.003 rad jitter. Feeds `laps` of it to `h`.
void drive(OdometryHeading& h, double turn_error, double drift, int laps, Rng& rng) {
  double jitter = 0.0;
  for (int lap = 0; lap < laps; ++lap) {
    for (int leg = 0; leg < 4; ++leg) {
      const double turn = (leg % 2 == 0 ? 1.0 : -1.0) * 1.5707963267948966;
      for (int k = 0; k < 120; ++k) {
        const double true_yaw = k < 100 ? 0.0 : turn / 20.0;  // 10 m straight, then 2 m turning
        const double odometry_yaw = (1.0 + turn_error) * true_yaw + drift * 0.1;
        const double next_jitter = 0.003 * rng.normal();
        ASSERT_TRUE(h.add(true_yaw + next_jitter - jitter, odometry_yaw, 0.1));
        jitter = next_jitter;
      }
    }
  }
}

// Turns 6 % long and a drift of 0.01 rad/m (0.57 deg/m): the fit finds the
// turn scale 1 / 1.06 and the drift, so that the corrected odometry turns
// as the truth does.
TEST(OdometryHeading, FindsTheTurnScaleAndTheDriftPerMetre) {
  OdometryHeading h(params(30.0));
  Rng rng(5);
  drive(h, 0.06, 0.01, 4, rng);  // 192 m
  EXPECT_NEAR(h.turn_scale(), 1.0 / 1.06, 0.01);
  EXPECT_NEAR(h.drift_rad_per_m(), -0.01 / 1.06, 0.001);
  // A straight metre: the odometry reads 0.01 rad, the truth is 0.
  EXPECT_NEAR(h.corrected_yaw(0.01, 1.0), 0.0, 0.001);
  // The same drift, driving backwards, bends the other way.
  EXPECT_NEAR(h.corrected_yaw(-0.01, -1.0), 0.0, 0.001);
}

// The prior: at the start the odometry is taken as it reads; a first
// metre's drift moves the fit a little (the prior's 5 m still weigh), and
// after many memories the prior is forgotten and the fit is the data's.
TEST(OdometryHeading, StartsAtTheOdometryAndForgetsThePrior) {
  OdometryHeading h(params(30.0));
  EXPECT_EQ(h.turn_scale(), 1.0);
  EXPECT_EQ(h.drift_rad_per_m(), 0.0);
  EXPECT_EQ(h.corrected_yaw(0.3, 0.5), 0.3);
  for (int k = 0; k < 10; ++k) ASSERT_TRUE(h.add(0.002, 0.0, 0.1));  // 1 m at 0.02 rad/m
  EXPECT_GT(h.drift_rad_per_m(), 0.002);  // 0.02 x 1 / (1 + 4.85 m of prior)
  EXPECT_LT(h.drift_rad_per_m(), 0.005);
  for (int k = 0; k < 3000; ++k) ASSERT_TRUE(h.add(0.002, 0.0, 0.1));
  EXPECT_NEAR(h.drift_rad_per_m(), 0.02, 1e-4);
}

// Where the estimate turns as the calibrated odometry does (the scans see
// nothing), the fit holds what it learned.
TEST(OdometryHeading, HoldsWhereTheEstimateFollowsTheCalibratedOdometry) {
  OdometryHeading h(params(30.0));
  Rng rng(7);
  drive(h, -0.05, -0.008, 3, rng);
  const double scale = h.turn_scale();
  const double drift = h.drift_rad_per_m();
  for (int k = 0; k < 1000; ++k) {
    const double t = k % 50 < 40 ? 0.0 : 0.08;  // straights and left turns
    const double odometry_yaw = 0.95 * t - 0.008 * 0.1;
    ASSERT_TRUE(h.add(h.corrected_yaw(odometry_yaw, 0.1), odometry_yaw, 0.1));
  }
  EXPECT_NEAR(h.turn_scale(), scale, 1e-6);
  EXPECT_NEAR(h.drift_rad_per_m(), drift, 1e-6);
}

// What is not travel is left out: a jump of the estimate, standing still,
// a non-finite step; calibration off adds nothing and corrects nothing;
// the fit stays within its bounds.
TEST(OdometryHeading, LeavesOutJumpsStillnessAndNonFiniteStepsAndKeepsItsBounds) {
  OdometryHeading h(params(30.0));
  for (int k = 0; k < 100; ++k) ASSERT_TRUE(h.add(0.0, 0.0, 0.1));
  EXPECT_FALSE(h.add(0.2, 0.0, 0.1));  // a mode change of 0.2 rad on a straight step
  EXPECT_FALSE(h.add(0.0, 0.0, 0.0));
  EXPECT_FALSE(h.add(std::numeric_limits<double>::quiet_NaN(), 0.0, 0.1));
  EXPECT_FALSE(h.add(0.0, std::numeric_limits<double>::infinity(), 0.1));
  EXPECT_FALSE(h.add(0.0, 0.0, std::numeric_limits<double>::quiet_NaN()));
  EXPECT_EQ(h.steps(), 100U);
  EXPECT_EQ(h.drift_rad_per_m(), 0.0);
  // An estimate that keeps turning 0.04 rad more than the odometry each
  // 0.1 m (under the gate every step): the drift stops at its bound.
  for (int k = 0; k < 2000; ++k) (void)h.add(h.corrected_yaw(0.0, 0.1) + 0.04, 0.0, 0.1);
  EXPECT_EQ(h.drift_rad_per_m(), OdometryHeadingParams{}.max_drift_rad_per_m);
  // Turns the estimate makes twice as large: the scale stops at 1.25.
  for (int k = 0; k < 4000; ++k) {
    (void)h.add(h.corrected_yaw(0.05, 0.0) + 0.04, 0.05, 0.0);
  }
  EXPECT_EQ(h.turn_scale(), 1.25);
  OdometryHeading off(params(0.0));
  EXPECT_FALSE(off.enabled());
  EXPECT_FALSE(off.add(0.01, 0.0, 0.1));
  EXPECT_EQ(off.corrected_yaw(0.3, 0.5), 0.3);
}

}  // namespace
}  // namespace incline
