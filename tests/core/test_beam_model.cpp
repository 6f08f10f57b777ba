#include "incline/core/beam_model.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace incline {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

RayResult hit_at(float r) {
  RayResult out;
  out.status = RayStatus::kHit;
  out.range_m = r;
  return out;
}

RayResult no_hit(float max_range) {
  RayResult out;
  out.status = RayStatus::kNoHit;
  out.range_m = max_range;
  return out;
}

TEST(BeamLikelihood, TableMatchesTheExactLogLikelihood) {
  const BeamLikelihood model;
  for (float u = 0.0F; u < 9.0F; u += 0.013F) {
    const float measured = 5.0F + u * 0.1F;
    const auto s = model.score(measured, hit_at(5.0F), 10.0F);
    EXPECT_NEAR(s.log_p, model.exact(static_cast<double>(u)), 2e-4) << u;
  }
}

TEST(BeamLikelihood, FloorHitsAndNoReturns) {
  BeamModelParams params;
  params.likelihood_floor = 0.05;
  params.hit_threshold_sigmas = 2.0;
  const BeamLikelihood model(params);
  const float inv_sigma = 10.0F;  // sigma 0.1 m
  EXPECT_NEAR(model.score(5.0F, hit_at(5.0F), inv_sigma).log_p, 0.0, 1e-6);
  EXPECT_TRUE(model.score(5.19F, hit_at(5.0F), inv_sigma).hit);
  EXPECT_FALSE(model.score(5.21F, hit_at(5.0F), inv_sigma).hit);
  // Far off: the floor, never lower, so one bad reading cannot zero a particle.
  EXPECT_NEAR(model.score(9.0F, hit_at(5.0F), inv_sigma).log_p, std::log(0.05), 1e-6);
  // Both "nothing within range": a perfect match.
  const auto both = model.score(kInf, no_hit(10.0F), inv_sigma);
  EXPECT_TRUE(both.hit);
  EXPECT_EQ(both.log_p, 0.0F);
  // Exactly one side infinite: the floor.
  EXPECT_FALSE(model.score(kInf, hit_at(5.0F), inv_sigma).hit);
  EXPECT_NEAR(model.score(kInf, hit_at(5.0F), inv_sigma).log_p, std::log(0.05), 1e-6);
  EXPECT_NEAR(model.score(4.0F, no_hit(10.0F), inv_sigma).log_p, std::log(0.05), 1e-6);
  RayResult outside;
  outside.status = RayStatus::kOriginOutsideMap;
  EXPECT_NEAR(model.score(4.0F, outside, inv_sigma).log_p, std::log(0.05), 1e-6);
  // Monotone in the error.
  float prev = 1.0F;
  for (float e = 0.0F; e < 1.0F; e += 0.01F) {
    const float lp = model.score(5.0F + e, hit_at(5.0F), inv_sigma).log_p;
    EXPECT_LE(lp, prev + 1e-7F);
    prev = lp;
  }
}

// sigma^2 = s^2 + (p^2 + (r t sin)^2) / cos^2 with p = 0.02 m, t = 0.005 rad.
TEST(BeamLikelihood, GrazingReadingsAreScoredWithTheWidenedSigma) {
  BeamModelParams params;
  params.incidence_position_sigma_m = 0.02;
  params.incidence_tilt_sigma_rad = 0.005;
  const BeamLikelihood model(params);
  BeamModelParams off;  // both incidence terms 0
  off.incidence_position_sigma_m = 0.0;
  off.incidence_tilt_sigma_rad = 0.0;
  const BeamLikelihood plain(off);
  const float inv_sigma = 20.0F;  // s = 0.05 m
  const auto at = [](float range, float incidence) {
    RayResult r = hit_at(range);
    r.incidence_cos = incidence;
    return r;
  };
  const auto expected = [](double range, double c, double error) {
    const double var =
        0.05 * 0.05 + (0.02 * 0.02 + std::pow(range * 0.005, 2) * (1 - c * c)) / (c * c);
    return error / std::sqrt(var);
  };
  for (const float c : {1.0F, 0.5F, 0.1F, 0.03F}) {
    for (const float e : {0.0F, 0.05F, 0.2F, 1.0F}) {
      const auto s = model.score(10.0F + e, at(10.0F, c), inv_sigma);
      EXPECT_NEAR(s.log_p, model.exact(expected(10.0, c, e)), 2e-4) << c << " " << e;
      // The hit test keeps the source's own sigma.
      EXPECT_EQ(s.hit, e < 2.0F * 0.05F) << c << " " << e;
    }
  }
  // A reading 0.2 m off at 3 degrees scores almost perfectly; head-on it
  // costs what the plain sigma says, a little less.
  EXPECT_GT(model.score(10.2F, at(10.0F, 0.05F), inv_sigma).log_p, -0.05F);
  EXPECT_LT(model.score(10.2F, at(10.0F, 1.0F), inv_sigma).log_p, -1.5F);
  // Unknown incidence, or both parameters 0: the plain score.
  EXPECT_EQ(model.score(10.2F, hit_at(10.0F), inv_sigma).log_p,
            plain.score(10.2F, hit_at(10.0F), inv_sigma).log_p);
  EXPECT_EQ(plain.score(10.2F, at(10.0F, 0.05F), inv_sigma).log_p,
            plain.score(10.2F, hit_at(10.0F), inv_sigma).log_p);
  // Incidence 0 (a ray along the surface) is clamped: finite, near 0.
  const auto flat = model.score(10.5F, at(10.0F, 0.0F), inv_sigma);
  EXPECT_TRUE(std::isfinite(flat.log_p));
  EXPECT_GT(flat.log_p, -0.01F);
}

TEST(SelectReadings, ScanSkipsNaNAndNearAndMarksNoReturns) {
  Scan2D scan;
  scan.angle_min_rad = -1.0;
  scan.angle_increment_rad = 0.5;
  scan.range_min_m = 0.1F;
  scan.range_max_m = 30.0F;
  scan.ranges_m = {1.0F, std::nanf(""), 0.05F, kInf, 12.0F, 2.0F};
  SourceParams source;
  source.max_perception_distance = 10.0;
  float max_range = 0;
  const Readings r = select_readings(scan, source, max_range);
  EXPECT_EQ(max_range, 10.0F);
  ASSERT_EQ(r.ranges_m.size(), 4U);
  EXPECT_EQ(r.ranges_m[0], 1.0F);
  EXPECT_EQ(r.ranges_m[1], kInf);
  EXPECT_EQ(r.ranges_m[2], kInf);  // 12 m is beyond the 10 m cast range: no return
  EXPECT_EQ(r.ranges_m[3], 2.0F);
  EXPECT_NEAR(r.directions[3].x(), std::cos(1.5), 1e-6);
  EXPECT_NEAR(r.directions[3].y(), std::sin(1.5), 1e-6);
  source.point_step = 2;
  EXPECT_EQ(select_readings(scan, source, max_range).ranges_m.size(), 2U);
}

TEST(SelectReadings, CloudDirectionsAndSkips) {
  PointCloud cloud;
  cloud.points = {{3, 4, 0}, {0, 0, 0}, {std::nanf(""), 1, 1}, {0.01F, 0, 0}, {0, 0, 20}};
  SourceParams source;
  source.type = SourceParams::Type::kPointCloud;
  source.min_perception_distance = 0.1;
  source.max_perception_distance = 10.0;
  float max_range = 0;
  const Readings r = select_readings(cloud, source, max_range);
  ASSERT_EQ(r.ranges_m.size(), 2U);
  EXPECT_NEAR(r.ranges_m[0], 5.0F, 1e-6);
  EXPECT_NEAR(r.directions[0].x(), 0.6F, 1e-6);
  EXPECT_EQ(r.ranges_m[1], kInf);
}

// use_no_return false: readings with no return (+inf, beyond the cast
// range) are skipped, not scored as "nothing there" (a driver's dropped
// readings, as the Neato's).
TEST(SelectReadings, NoReturnReadingsSkippedWhenAsked) {
  Scan2D scan;
  scan.angle_increment_rad = 0.1;
  scan.range_max_m = 30.0F;
  scan.ranges_m = {2.0F, kInf, 12.0F, 3.0F};
  PointCloud cloud;
  cloud.points = {{3, 4, 0}, {0, 0, 20}};
  SourceParams source;
  source.max_perception_distance = 10.0;
  float max_range = 0;
  EXPECT_EQ(select_readings(scan, source, max_range).ranges_m.size(), 4U);
  source.use_no_return = false;
  const Readings r = select_readings(scan, source, max_range);
  ASSERT_EQ(r.ranges_m.size(), 2U);
  EXPECT_EQ(r.ranges_m[0], 2.0F);
  EXPECT_EQ(r.ranges_m[1], 3.0F);
  EXPECT_NEAR(r.directions[1].x(), std::cos(0.3), 1e-6);  // the fourth beam's direction
  source.type = SourceParams::Type::kPointCloud;
  EXPECT_EQ(select_readings(cloud, source, max_range).ranges_m.size(), 1U);
}

// max_readings thins a scan evenly after point_step: exactly the cap, the
// first reading kept, the kept ones spread over the whole scan in order.
TEST(SelectReadings, MaxReadingsThinsEvenly) {
  PointCloud cloud;
  for (int i = 0; i < 1000; ++i)
    cloud.points.emplace_back(1.0F + 0.01F * static_cast<float>(i), 0, 0);
  SourceParams source;
  source.type = SourceParams::Type::kPointCloud;
  source.max_perception_distance = 100.0;
  float max_range = 0;
  source.max_readings = 300;
  const Readings r = select_readings(cloud, source, max_range);
  ASSERT_EQ(r.ranges_m.size(), 300U);
  ASSERT_EQ(r.directions.size(), 300U);
  EXPECT_NEAR(r.ranges_m.front(), 1.0F, 1e-6);
  EXPECT_NEAR(r.ranges_m.back(), 1.0F + 0.01F * 996, 1e-4);  // floor(299 * 1000 / 300)
  for (std::size_t k = 1; k < r.ranges_m.size(); ++k) {
    const float gap = r.ranges_m[k] - r.ranges_m[k - 1];
    EXPECT_TRUE(gap > 0.025F && gap < 0.045F) << k;  // every 3rd or 4th point
  }
  // After point_step: 500 usable readings capped to 300.
  source.point_step = 2;
  const Readings stepped = select_readings(cloud, source, max_range);
  ASSERT_EQ(stepped.ranges_m.size(), 300U);
  EXPECT_NEAR(stepped.ranges_m[1], 1.02F, 1e-6);  // reading 1 of the 500 is point 2
  // A cap at or above the count, and 0, keep everything.
  source.point_step = 1;
  source.max_readings = 1000;
  EXPECT_EQ(select_readings(cloud, source, max_range).ranges_m.size(), 1000U);
  source.max_readings = 0;
  EXPECT_EQ(select_readings(cloud, source, max_range).ranges_m.size(), 1000U);
  // A laser scan is capped the same way.
  Scan2D scan;
  scan.angle_increment_rad = 0.01;
  scan.ranges_m.assign(1081, 5.0F);
  SourceParams laser;
  laser.max_readings = 100;
  const Readings l = select_readings(scan, laser, max_range);
  ASSERT_EQ(l.ranges_m.size(), 100U);
  EXPECT_NEAR(l.directions[1].y(), std::sin(0.10), 1e-5);  // beam floor(1081 / 100) = 10
}

// voxel_size_m keeps the first reading of each cube: a dense cluster near
// the sensor collapses, sparse far readings stay, no-returns thin by where
// their beam leaves the cast range, and the cap applies after.
TEST(SelectReadings, VoxelSizeKeepsOneReadingPerCube) {
  PointCloud cloud;
  for (int i = 0; i < 100; ++i)  // 100 points within one 1 m cube (x in [2.0, 2.99])
    cloud.points.emplace_back(2.0F + 0.0099F * static_cast<float>(i), 0.5F, 0.5F);
  for (int i = 0; i < 10; ++i)  // 10 points 5 m apart along y, each its own cube
    cloud.points.emplace_back(40.0F, 5.0F * static_cast<float>(i) + 0.5F, 0.5F);
  cloud.points.emplace_back(200.0F, 0.5F, 0.5F);  // beyond the cast range: +inf ...
  cloud.points.emplace_back(300.0F, 0.6F, 0.6F);  // ... leaving it in the same cube: dropped
  cloud.points.emplace_back(2.5F, 0.5F, 0.5F);    // in the first cube again: dropped
  SourceParams source;
  source.type = SourceParams::Type::kPointCloud;
  source.max_perception_distance = 100.0;
  float max_range = 0;
  EXPECT_EQ(select_readings(cloud, source, max_range).ranges_m.size(), cloud.points.size());
  source.voxel_size_m = 1.0;
  const Readings r = select_readings(cloud, source, max_range);
  ASSERT_EQ(r.ranges_m.size(), 12U);
  ASSERT_EQ(r.directions.size(), 12U);
  EXPECT_NEAR(r.ranges_m[0], std::sqrt(2.0F * 2.0F + 0.5F), 1e-5);  // the first of the cluster
  for (int i = 0; i < 10; ++i) {                                    // the far points, in scan order
    const float y = 5.0F * static_cast<float>(i) + 0.5F;
    EXPECT_NEAR(r.ranges_m[1 + i], std::sqrt(40.0F * 40.0F + y * y + 0.25F), 1e-4) << i;
  }
  EXPECT_EQ(r.ranges_m[11], kInf);
  // Coarser cubes merge more; the cap thins what is left.
  source.voxel_size_m = 10.0;
  EXPECT_EQ(select_readings(cloud, source, max_range).ranges_m.size(), 7U);  // 2, 40 x 5, inf
  source.voxel_size_m = 1.0;
  source.max_readings = 6;
  EXPECT_EQ(select_readings(cloud, source, max_range).ranges_m.size(), 6U);
}

}  // namespace
}  // namespace incline
