// The localizer on the ramp world (tests/test_worlds.hpp), with both ray
// casters: correction ranking, convergence, determinism, rates and inputs.

#include "incline/core/localizer.hpp"

#include <malloc.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "incline/core/beam_pattern.hpp"
#include "incline/mapping/elevation_builder.hpp"
#include "incline/raycast/octree_ray_caster.hpp"
#include "test_worlds.hpp"

namespace incline {
namespace {

using testing::RampWorld;

const RampWorld& world() {
  static const RampWorld w = testing::make_ramp_world(0.1);
  return w;
}

std::vector<std::string> backends() { return raycast::caster_backends(); }

const Pose3 kLaserMount = Pose3::from_xyz_rpy(0.2, 0.0, 0.4, 0, 0, 0);
const Pose3 kLidarMount = Pose3::from_xyz_rpy(0.0, 0.0, 0.8, 0, 0, 0);

LocalizerParams base_params(int laser_step = 1) {
  LocalizerParams p;
  SourceParams laser;
  laser.name = "laser";
  laser.type = SourceParams::Type::kLaser;
  laser.point_step = laser_step;
  SourceParams lidar;
  lidar.name = "lidar";
  lidar.type = SourceParams::Type::kPointCloud;
  lidar.max_perception_distance = 10.0;  // the simulated clouds' range
  p.sources = {laser, lidar};
  return p;
}

Scan2D laser_scan(const raycast::OctreeRayCaster& caster, const Pose3& base, double stamp, Rng& rng,
                  double sigma = 0.02) {
  const BeamPattern pattern = beam_pattern("hokuyo-ut");
  Scan2D scan;
  scan.stamp_s = stamp;
  scan.sensor = "laser";
  scan.angle_min_rad = -0.75 * std::numbers::pi;
  scan.angle_increment_rad = 1.5 * std::numbers::pi / 1080.0;
  scan.range_min_m = 0.1F;
  scan.range_max_m = 10.0F;  // what simulate_ranges casts to
  scan.ranges_m =
      testing::simulate_ranges(caster, base * kLaserMount, pattern.directions, 10.0F, sigma, rng);
  return scan;
}

PointCloud lidar_cloud(const raycast::OctreeRayCaster& caster, const Pose3& base, double stamp,
                       Rng& rng, int step = 8) {
  const BeamPattern pattern = beam_pattern("vlp16");
  std::vector<Eigen::Vector3f> dirs;
  for (std::size_t i = 0; i < pattern.directions.size(); i += static_cast<std::size_t>(step)) {
    dirs.push_back(pattern.directions[i]);
  }
  const std::vector<float> ranges =
      testing::simulate_ranges(caster, base * kLidarMount, dirs, 10.0F, 0.03, rng);
  PointCloud cloud;
  cloud.stamp_s = stamp;
  cloud.sensor = "lidar";
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    if (std::isfinite(ranges[i])) cloud.points.push_back(dirs[i] * ranges[i]);
  }
  return cloud;
}

class LocalizerBackend : public ::testing::TestWithParam<std::string> {};

// Eq. 5-7: from the same scan, the true pose outweighs poses 0.15 m or
// 0.05 rad off, on the ramp (pitched 14 deg), with either backend.
TEST_P(LocalizerBackend, CorrectionRanksTheTruePoseFirst) {
  const auto caster = raycast::make_caster(GetParam(), *world().tree);
  const auto sim = raycast::make_caster(GetParam(), *world().tree);
  LocalizerParams params = base_params();
  params.reseed.min_particles = params.reseed.max_particles = 7;
  Localizer loc(params, *caster, world().grid);
  const Pose3 truth = settle_on_terrain(Pose3::from_xyz_rpy(4.0, 1.0, 0, 0, 0, 0.3), world().grid,
                                        {}, std::nullopt);
  // Seven particles by hand: the truth and six offsets.
  ParticleSet set;
  const double offsets[7][3] = {{0, 0, 0},     {0.15, 0, 0}, {-0.15, 0, 0}, {0, 0.15, 0},
                                {0, -0.15, 0}, {0, 0, 0.05}, {0, 0, -0.05}};
  for (const auto& o : offsets) {
    Pose3 p = Pose3::from_xyz_rpy(truth.x() + o[0], truth.y() + o[1], 0, 0, 0, truth.yaw() + o[2]);
    set.poses.push_back(settle_on_terrain(p, world().grid, {}, std::nullopt));
  }
  set.resize(7);
  set.set_uniform_weights();
  Rng rng(5);
  const Scan2D scan = laser_scan(*sim, truth, 1.0, rng);
  const PointCloud cloud = lidar_cloud(*sim, truth, 1.0, rng);
  for (const bool use_cloud : {false, true}) {
    Corrector corrector;
    ParticleSet p = set;
    SourceBatch batch;
    batch.source = params.source(use_cloud ? "lidar" : "laser");
    batch.base_to_sensor = use_cloud ? kLidarMount : kLaserMount;
    batch.readings = use_cloud ? select_readings(cloud, *batch.source, batch.max_range_m)
                               : select_readings(scan, *batch.source, batch.max_range_m);
    const CorrectionStats stats = corrector.correct(p, {&batch, 1}, *caster);
    EXPECT_EQ(stats.rays, 7 * batch.readings.ranges_m.size());
    for (std::size_t i = 1; i < 7; ++i) {
      EXPECT_GT(p.weights[0], 2.0 * p.weights[i]) << "offset " << i << " cloud " << use_cloud;
    }
    EXPECT_GE(stats.quality, 0.0);
    EXPECT_LE(stats.quality, 1.0);
    // The true particle matches nearly every reading.
    EXPECT_GT(p.hits[0] / p.possible_hits[0], 0.9F);
    EXPECT_LT(p.hits[1] / p.possible_hits[1], p.hits[0] / p.possible_hits[0]);
  }
}

/// Drives the robot up the ramp world and localizes it; returns the
/// translation error (3D) of the estimate after each correction.
struct RunResult {
  std::vector<double> errors_m;
  std::vector<double> yaw_errors_rad;
  std::vector<double> attitude_errors_rad;  ///< max of |roll| and |pitch| error
  std::vector<double> stamps_s;             ///< of each error
  std::vector<bool> confident;              ///< PoseEstimate::confident of each
  ParticleSet final_particles;
  std::size_t min_count{1000000}, max_count{0};  ///< after the second scan on
  std::vector<std::size_t> counts;               ///< after each scan
  std::size_t recoveries{0};
  std::vector<double> recovery_stamps_s;  ///< of the corrections that searched
};

/// A person carries the robot at `stamp_s` by (dx, dy) and turns it by dyaw.
struct Carry {
  double stamp_s{0.0};
  double dx{0.0}, dy{0.0}, dyaw{0.0};
};

RunResult drive(const raycast::OctreeRayCaster& filter_caster,
                const raycast::OctreeRayCaster& sim_caster, LocalizerParams params,
                double duration_s, bool with_cloud, bool with_imu = false,
                double imu_bias_rad = 0.0, std::optional<Carry> carry = std::nullopt) {
  const ElevationMap& ground = world().grid;
  const Pose3 start =
      settle_on_terrain(Pose3::from_xyz_rpy(-4.0, 0.5, 0, 0, 0, 0.05), ground, {}, std::nullopt);
  // The filter starts 0.3 m and 0.1 rad off.
  params.init_pose = Pose3::from_xyz_rpy(
      start.x() + 0.3 * std::cos(0.7), start.y() + 0.3 * std::sin(0.7), 0, 0, 0, start.yaw() + 0.1);
  params.init_error_x = params.init_error_y = 0.3;
  params.init_error_yaw = 0.1;
  Localizer loc(params, filter_caster, ground);
  Rng noise(params.seed + 1000);
  Pose3 truth = start;
  Pose3 odom;  // odom -> base, integrated with drift
  RunResult out;
  const double dt = 0.01;
  for (int k = 0; k * dt <= duration_s; ++k) {
    const double t = k * dt;
    if (carry && k == static_cast<int>(std::lround(carry->stamp_s / dt))) {
      const Rpy rpy = truth.rpy();
      truth = settle_on_terrain(Pose3::from_xyz_rpy(truth.x() + carry->dx, truth.y() + carry->dy, 0,
                                                    0, 0, rpy.yaw_rad + carry->dyaw),
                                ground, {}, std::nullopt);
    }
    if (k > 0) {
      const double v = 0.5;
      const double w = 0.15 * std::sin(0.3 * t);
      const Pose3 step = Pose3::from_xyz_rpy(v * dt, 0, 0, 0, 0, w * dt);
      truth = settle_on_terrain(truth * step, ground, {}, std::nullopt);
      // 3 % scale error and 0.5 deg/m heading drift.
      odom = odom * Pose3::from_xyz_rpy(1.03 * v * dt, 0, 0, 0, 0, w * dt + 0.0087 * v * dt);
    }
    EXPECT_TRUE(loc.add_odometry({t, odom}).accepted);
    if (with_imu) {
      const Rpy rpy = truth.rpy();
      loc.add_inclination({t, rpy.roll_rad + imu_bias_rad + 0.01 * noise.normal(),
                           rpy.pitch_rad - imu_bias_rad + 0.01 * noise.normal()});
    }
    if (k % 10 == 5) {
      // The laser when configured (the lidar-only runs leave it out).
      InputResult r;
      if (loc.params().source("laser") != nullptr) {
        r = loc.add_scan(laser_scan(sim_caster, truth, t, noise), kLaserMount);
        EXPECT_TRUE(r.accepted) << r.reason;
        if (r.recovered) out.recovery_stamps_s.push_back(t);
      }
      if (with_cloud) {
        const InputResult c = loc.add_cloud(lidar_cloud(sim_caster, truth, t, noise), kLidarMount);
        if (c.recovered) out.recovery_stamps_s.push_back(t);
        r.corrected = r.corrected || c.corrected;
      }
      if (r.corrected) {
        const PoseEstimate e = loc.estimate();
        out.errors_m.push_back((e.pose.translation() - truth.translation()).norm());
        out.stamps_s.push_back(t);
        out.confident.push_back(e.confident);
        out.yaw_errors_rad.push_back(std::abs(wrap_angle(e.pose.yaw() - truth.yaw())));
        const Rpy er = e.pose.rpy();
        const Rpy tr = truth.rpy();
        out.attitude_errors_rad.push_back(
            std::max(std::abs(er.roll_rad - tr.roll_rad), std::abs(er.pitch_rad - tr.pitch_rad)));
        EXPECT_GE(e.quality, 0.0);
        EXPECT_LE(e.quality, 1.0);
      }
      out.counts.push_back(loc.particles().size());
      if (out.counts.size() >= 2) {  // the first reseed trims a wide start's draw
        out.min_count = std::min(out.min_count, loc.particles().size());
        out.max_count = std::max(out.max_count, loc.particles().size());
      }
    }
  }
  out.final_particles = loc.particles();
  out.recoveries = loc.recoveries();
  return out;
}

/// The error of the first estimate at or after `stamp_s`.
double error_at(const RunResult& r, double stamp_s) {
  for (std::size_t i = 0; i < r.stamps_s.size(); ++i) {
    if (r.stamps_s[i] >= stamp_s) return r.errors_m[i];
  }
  return std::numeric_limits<double>::infinity();
}

double mean_tail(const std::vector<double>& v, std::size_t from) {
  double s = 0;
  for (std::size_t i = from; i < v.size(); ++i) s += v[i];
  return s / static_cast<double>(v.size() - from);
}

// From 0.3 m / 0.1 rad off, 2D laser only (every 3rd beam, to keep the
// OctoMap run short), 20 s up the ramp, default parameters: after 5 s the
// error stays under 5 cm on average and the last estimate is within 5 cm.
// Seeds 1-5 give 1.1-1.2 cm mean, 0.9-3.6 cm last (Embree).
TEST_P(LocalizerBackend, ConvergesOnTheRampFromAnOffset) {
  const auto caster = raycast::make_caster(GetParam(), *world().tree);
  const auto sim = raycast::make_caster(raycast::caster_backends().front(), *world().tree);
  const RunResult r = drive(*caster, *sim, base_params(3), 20.0, /*with_cloud=*/false);
  ASSERT_GT(r.errors_m.size(), 150U);
  EXPECT_LT(r.errors_m.back(), 0.05);
  EXPECT_LT(mean_tail(r.errors_m, r.errors_m.size() - 20), 0.05);  // the last 2 s
  EXPECT_LT(mean_tail(r.errors_m, 50), 0.05);
  EXPECT_LT(mean_tail(r.yaw_errors_rad, 50), 0.02);
  EXPECT_GE(r.min_count, 60U);
  EXPECT_LE(r.max_count, 200U);
}

INSTANTIATE_TEST_SUITE_P(Backends, LocalizerBackend, ::testing::ValuesIn(backends()),
                         [](const auto& param_info) { return param_info.param; });

// A start 0.3 m / 0.1 rad wide draws a particle per 5 cm x 5 cm x 0.02 rad
// of its +-1 sigma box, whatever the sources; the second correction's
// reseed brings the count within [min, max]. A narrow start keeps (min +
// max) / 2, a set count is taken as it is, a spread of metres stops at 4000.
TEST(Localizer, AWideStartDrawsAParticlePerCellOfItsSpreadAndTheReseedTrims) {
  LocalizerParams p = base_params();
  p.init_error_x = p.init_error_y = 0.3;
  p.init_error_yaw = 0.1;
  EXPECT_EQ(initial_particles(p), 12U * 12U * 10U);
  LocalizerParams short_y = p;
  short_y.init_error_y = 0.1;
  EXPECT_EQ(initial_particles(short_y), 12U * 4U * 10U);
  LocalizerParams narrow = base_params();
  narrow.init_error_x = narrow.init_error_y = 0.1;
  narrow.init_error_yaw = 0.05;
  EXPECT_EQ(initial_particles(narrow), 130U);
  LocalizerParams set = p;
  set.init_particles = 500;
  EXPECT_EQ(initial_particles(set), 500U);
  LocalizerParams wide = p;
  wide.init_error_x = wide.init_error_y = 10.0;
  EXPECT_EQ(initial_particles(wide), 4000U);
  const auto caster = raycast::make_caster(backends().front(), *world().tree);
  EXPECT_EQ(Localizer(p, *caster, world().grid).particles().size(), 1440U);
  const RunResult r = drive(*caster, *caster, base_params(), 3.0, /*with_cloud=*/false);
  ASSERT_GE(r.counts.size(), 3U);
  EXPECT_EQ(r.counts[0], 1440U);  // drive() starts 0.3 m / 0.1 rad off
  for (std::size_t i = 1; i < r.counts.size(); ++i) {
    EXPECT_GE(r.counts[i], 60U) << i;
    EXPECT_LE(r.counts[i], 200U) << i;
  }
}

TEST(Localizer, LaserAndLidarWithImuConverge) {
  const auto caster = raycast::make_caster(backends().front(), *world().tree);
  const RunResult r = drive(*caster, *caster, base_params(), 15.0, true, true);
  EXPECT_LT(r.errors_m.back(), 0.05);
  EXPECT_LT(mean_tail(r.errors_m, 50), 0.05);
}

// An IMU that reads roll 0.02 rad high and pitch 0.02 low (plus its 0.01 rad
// noise): the filter takes its roll/pitch as given unless the tilt search
// lets the scans correct them.
TEST(Localizer, TiltSearchCorrectsABiasedInclination) {
  const auto caster = raycast::make_caster(backends().front(), *world().tree);
  LocalizerParams p = base_params();
  p.tilt_search_step_rad = 0.0;
  const RunResult plain = drive(*caster, *caster, p, 10.0, true, true, 0.02);
  p.tilt_search_step_rad = 0.01;
  const RunResult searched = drive(*caster, *caster, p, 10.0, true, true, 0.02);
  const double plain_att = mean_tail(plain.attitude_errors_rad, 20);
  const double searched_att = mean_tail(searched.attitude_errors_rad, 20);
  EXPECT_GT(plain_att, 0.015);  // the bias, as given
  EXPECT_LT(searched_att, 0.5 * plain_att);
  // The tilt costs the position too: seed 1 read 0.53 m mean without the
  // search, 0.011 m with it.
  EXPECT_LT(mean_tail(searched.errors_m, 50), 0.05);
  EXPECT_GT(mean_tail(plain.errors_m, 50), 2.0 * mean_tail(searched.errors_m, 50));
}

/// A bowl, z = 0.05 (x^2 + y^2), traversable within 6 m of its centre:
/// every (x, y) has its own slope.
class BowlGround final : public ElevationMap {
 public:
  [[nodiscard]] GroundHeight ground_at(double x, double y) const override {
    if (std::hypot(x, y) > 6.0) return {GroundStatus::kOffMap, std::nanf("")};
    return {GroundStatus::kTraversable, static_cast<float>(0.05 * (x * x + y * y))};
  }
};

/// A map that holds one box 40 m away, beyond every sensor: the scans see
/// only sky.
octomap::OcTree sky_tree() {
  octomap::OcTree tree(0.1);
  raycast::add_box(tree, {40.0, 40.0, 40.0}, {40.2, 40.2, 40.2});
  raycast::finish_tree(tree);
  return tree;
}

/// The true pose on the bowl both sky tests use.
Pose3 bowl_truth(const BowlGround& bowl) {
  return settle_on_terrain(Pose3::from_xyz_rpy(2.0, 1.0, 0, 0, 0, 0.3), bowl, {}, {});
}

// The scans see nothing (one box far away): only the inclination can say
// where on the bowl the robot stands. Started 0.4 m off, the filter stays
// off without the slope term and finds the robot with it (slope_sigma).
TEST(Localizer, TheSlopeUnderTheRobotPlacesItWhenTheScansSeeOnlySky) {
  const octomap::OcTree tree = sky_tree();
  const auto caster = raycast::make_caster(backends().front(), tree);
  const BowlGround bowl;
  const Pose3 truth = bowl_truth(bowl);
  const auto final_error = [&](double sigma, std::uint64_t seed) {
    LocalizerParams p = base_params();
    p.seed = seed;
    p.sources.pop_back();  // the laser alone
    p.tilt_search_step_rad = 0.0;
    p.recovery.enabled = false;
    p.slope_sigma_rad = sigma;
    p.init_pose = Pose3::from_xyz_rpy(2.3, 1.25, 0, 0, 0, 0.3);
    p.init_error_x = p.init_error_y = 0.3;
    p.init_error_yaw = 0.02;
    Localizer loc(p, *caster, bowl);
    Rng noise(seed + 7);
    const Rpy at = truth.rpy();
    for (int k = 0; k <= 500; ++k) {
      const double t = k * 0.01;
      EXPECT_TRUE(loc.add_odometry({t, Pose3{}}).accepted);
      loc.add_inclination(
          {t, at.roll_rad + 0.01 * noise.normal(), at.pitch_rad + 0.01 * noise.normal()});
      if (k % 10 == 5) {
        const InputResult r = loc.add_scan(laser_scan(*caster, truth, t, noise), kLaserMount);
        EXPECT_TRUE(r.accepted) << r.reason;
      }
    }
    return (loc.estimate().pose.translation() - truth.translation()).head<2>().norm();
  };
  // Seeds 1-6 read 0.13-0.56 m without it (0.42 on average: wherever the
  // particles drift), 0.02-0.11 m with it.
  double off = 0.0, on = 0.0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const double e_off = final_error(0.0, seed);
    const double e_on = final_error(0.02, seed);
    off += e_off / 6.0;
    on = std::max(on, e_on);
  }
  EXPECT_GT(off, 0.3);
  EXPECT_LT(on, 0.15);
}

/// Flat ground along a corridor, x in [-2, 45] m, |y| <= 1.4 m.
class CorridorGround final : public ElevationMap {
 public:
  [[nodiscard]] GroundHeight ground_at(double x, double y) const override {
    if (x < -2.0 || x > 45.0 || std::abs(y) > 1.4) return {GroundStatus::kOffMap, std::nanf("")};
    return {GroundStatus::kTraversable, 0.0F};
  }
};

/// A corridor 3 m wide and 47 m long, pillars along its first 12 m, plain
/// walls after: past them the laser cannot tell where along it it is.
octomap::OcTree corridor_tree() {
  octomap::OcTree tree(0.1);
  raycast::add_box(tree, {-2.2, 1.5, 0.0}, {45.2, 1.7, 1.0});
  raycast::add_box(tree, {-2.2, -1.7, 0.0}, {45.2, -1.5, 1.0});
  raycast::add_box(tree, {-2.2, -1.7, 0.0}, {-2.0, 1.7, 1.0});
  raycast::add_box(tree, {45.0, -1.7, 0.0}, {45.2, 1.7, 1.0});
  for (double x = 1.0; x < 12.0; x += 2.0) {
    raycast::add_box(tree, {x, 1.2, 0.0}, {x + 0.3, 1.5, 1.0});
    raycast::add_box(tree, {x + 1.0, -1.5, 0.0}, {x + 1.3, -1.2, 1.0});
  }
  raycast::finish_tree(tree);
  return tree;
}

// Odometry 8 % long: along the pillars the scans hold the track and the
// calibration learns the scale, so along the plain walls the track runs
// ahead by the scale's remaining error, not the odometry's.
TEST(Localizer, TheOdometrysScaleLearnedAlongFeaturesHoldsTheTrackWhereThereAreNone) {
  const octomap::OcTree tree = corridor_tree();
  const auto caster = raycast::make_caster(backends().front(), tree);
  const CorridorGround ground;
  const auto run = [&](double memory_m) {
    LocalizerParams p = base_params(4);
    p.sources.pop_back();  // the laser alone
    p.odom_calibration.memory_m = memory_m;
    p.init_pose = Pose3::from_xyz_rpy(0.0, 0.0, 0, 0, 0, 0);
    Localizer loc(p, *caster, ground);
    Rng noise(11);
    Pose3 truth = p.init_pose, odom;
    double worst_ahead = 0.0;
    for (int k = 0; k <= 3000; ++k) {  // 30 s at 1 m/s
      const double t = k * 0.01;
      if (k > 0) {
        truth = truth * Pose3::from_xyz_rpy(0.01, 0, 0, 0, 0, 0);
        odom = odom * Pose3::from_xyz_rpy(1.08 * 0.01, 0, 0, 0, 0, 0);
      }
      EXPECT_TRUE(loc.add_odometry({t, odom}).accepted);
      if (k % 10 == 5) {
        const InputResult r = loc.add_scan(laser_scan(*caster, truth, t, noise), kLaserMount);
        EXPECT_TRUE(r.accepted) << r.reason;
        worst_ahead = std::max(worst_ahead, loc.estimate().pose.x() - truth.x());
      }
    }
    return std::pair{worst_ahead, loc.odometry_scale().scale()};
  };
  const auto [plain, plain_scale] = run(0.0);
  const auto [calibrated, scale] = run(30.0);
  EXPECT_EQ(plain_scale, 1.0);
  EXPECT_LT(scale, 0.97);  // toward 1 / 1.08 = 0.926
  EXPECT_GT(scale, 0.9);
  EXPECT_GT(plain, 0.8);  // 8 % of the 18 m past the pillars, less what the filter's spread hides
  EXPECT_LT(calibrated, 0.5 * plain);
}

/// Flat ground over a 120 m x 60 m yard, x in [-10, 110] m, |y| <= 30 m.
class YardGround final : public ElevationMap {
 public:
  [[nodiscard]] GroundHeight ground_at(double x, double y) const override {
    if (x < -10.0 || x > 110.0 || std::abs(y) > 30.0) {
      return {GroundStatus::kOffMap, std::nanf("")};
    }
    return {GroundStatus::kTraversable, 0.0F};
  }
};

// Odometry whose heading drifts 0.01 rad (0.6 deg) per metre, a robot that
// drives straight along a row of pillars for 30 m, then 20 m onto open
// ground where its 10 m laser sees nothing. Along the pillars the scans hold
// the heading and the calibration learns the drift, so on the open ground
// the track bends away by what is left of it, not by the odometry's arc.
TEST(Localizer, TheOdometrysHeadingDriftLearnedAlongFeaturesHoldsTheTrackWhereThereAreNone) {
  octomap::OcTree tree(0.1);
  for (double x = 0.0; x < 30.0; x += 2.0) {
    raycast::add_box(tree, {x, 2.0, 0.0}, {x + 0.3, 2.3, 1.0});
    raycast::add_box(tree, {x + 1.0, -2.3, 0.0}, {x + 1.3, -2.0, 1.0});
  }
  raycast::finish_tree(tree);
  const auto caster = raycast::make_caster(backends().front(), tree);
  const YardGround ground;
  const auto run = [&](double memory_m) {
    LocalizerParams p = base_params(4);
    p.sources.pop_back();  // the laser alone
    p.odom_heading_calibration.memory_m = memory_m;
    // The cloud's own heading walk kept small, so that the arc is what is measured.
    p.motion.heading_noise_per_m = 0.005;
    p.init_pose = Pose3::from_xyz_rpy(0.0, 0.0, 0, 0, 0, 0);
    Localizer loc(p, *caster, ground);
    Rng noise(13);
    Pose3 truth = p.init_pose, odom;
    for (int k = 0; k <= 5000; ++k) {  // 50 s at 1 m/s
      const double t = k * 0.01;
      if (k > 0) {
        truth = truth * Pose3::from_xyz_rpy(0.01, 0, 0, 0, 0, 0);
        odom = odom * Pose3::from_xyz_rpy(0.01, 0, 0, 0, 0, 0.01 * 0.01);
      }
      EXPECT_TRUE(loc.add_odometry({t, odom}).accepted);
      if (k % 10 == 5) {
        const InputResult r = loc.add_scan(laser_scan(*caster, truth, t, noise), kLaserMount);
        EXPECT_TRUE(r.accepted) << r.reason;
      }
    }
    return std::pair{std::abs(loc.estimate().pose.y() - truth.y()),
                     loc.odometry_heading().drift_rad_per_m()};
  };
  const auto [plain, plain_drift] = run(0.0);
  const auto [calibrated, drift] = run(30.0);
  EXPECT_EQ(plain_drift, 0.0);
  EXPECT_LT(drift, -0.006);  // toward -0.01
  EXPECT_GT(drift, -0.013);
  // Uncalibrated: 0.01 rad/m over the last 10 m blind (behind the pillars' last 10 m, some
  // still seen) is 0.5 m at least; what the calibration leaves is a fraction of it.
  EXPECT_GT(plain, 0.4) << calibrated;
  EXPECT_LT(calibrated, 0.5 * plain) << plain;
}

// min_scan_match: a laser scan whose returns are mostly a thing the map
// does not have (70 % of them 0.3 m short: a person at the robot) is left
// out of the weights while the lidar, corrected 0.05 s before, matched; the
// same scan with the laser alone, or with the key at 0, still weighs the
// particles by the 30 % that match. Its statistics are recorded either way.
TEST(Localizer, AScanThatNoParticleExplainsIsLeftOutWhileAnotherSourceMatches) {
  const auto caster = raycast::make_caster(backends().front(), *world().tree);
  const Pose3 truth = settle_on_terrain(Pose3::from_xyz_rpy(-3.0, 0.5, 0, 0, 0, 0.1), world().grid,
                                        {}, std::nullopt);
  struct Outcome {
    bool weights_held{false};
    double scan_match{0.0};
    double quality{0.0};
  };
  const auto run = [&](double min_match, bool with_lidar) {
    LocalizerParams p = base_params(4);
    if (!with_lidar) p.sources.pop_back();
    p.min_scan_match = min_match;
    p.recovery.enabled = false;
    p.reseed.ess_fraction = 0.0;
    p.reseed_rate_hz = 0.01;  // no reseed in the 0.2 s
    p.init_pose = truth;
    Localizer loc(p, *caster, world().grid);
    Rng noise(3);
    EXPECT_TRUE(loc.add_odometry({0.0, Pose3{}}).accepted);
    EXPECT_TRUE(loc.add_odometry({0.2, Pose3{}}).accepted);
    if (with_lidar) {
      EXPECT_TRUE(loc.add_cloud(lidar_cloud(*caster, truth, 0.10, noise), kLidarMount).corrected);
      EXPECT_GE(loc.estimate().scan_match, 0.8);
    }
    Scan2D scan = laser_scan(*caster, truth, 0.15, noise);
    std::size_t returns = 0;
    for (std::size_t i = 0; i < scan.ranges_m.size(); ++i) {
      if (!std::isfinite(scan.ranges_m[i])) continue;
      if (returns++ % 10 < 7) scan.ranges_m[i] -= 0.3F;
    }
    const std::vector<double> before = loc.particles().weights;
    EXPECT_TRUE(loc.add_scan(scan, kLaserMount).corrected);
    const PoseEstimate e = loc.estimate();
    return Outcome{loc.particles().weights == before, e.scan_match, e.quality};
  };
  const Outcome gated = run(0.4, true);
  EXPECT_TRUE(gated.weights_held);
  EXPECT_LT(gated.scan_match, 0.4);
  EXPECT_GT(gated.scan_match, 0.2);  // the 30 % that match
  EXPECT_LT(gated.quality, 0.5);     // what the recovery watches still sees the scan
  EXPECT_FALSE(run(0.0, true).weights_held);
  EXPECT_FALSE(run(0.4, false).weights_held);
}

// A healthy run (from the usual 0.3 m / 0.1 rad offset, laser and lidar)
// never starts a recovery: the quality never stays below its threshold.
TEST(Localizer, HealthyRunNeverRecovers) {
  const auto caster = raycast::make_caster(backends().front(), *world().tree);
  const RunResult r = drive(*caster, *caster, base_params(), 15.0, true);
  EXPECT_EQ(r.recoveries, 0U) << "first at "
                              << (r.recovery_stamps_s.empty() ? -1.0 : r.recovery_stamps_s[0]);
  EXPECT_LT(mean_tail(r.errors_m, 50), 0.05);
}

// The claim (PoseEstimate::confident): made through most of a healthy run
// once converged, never while more than 0.5 m off after a kidnap, and
// never on scans that see nothing (every "no return" is a hit of Eq. 9
// there, so the quality alone is high anywhere).
TEST(Localizer, ClaimsConfidenceOnlyWhenTheReturnsFitAndOneModeHoldsTheWeight) {
  const auto caster = raycast::make_caster(backends().front(), *world().tree);
  const RunResult healthy = drive(*caster, *caster, base_params(), 15.0, true);
  std::size_t claimed = 0, scored = 0;
  for (std::size_t i = 0; i < healthy.stamps_s.size(); ++i) {
    if (healthy.stamps_s[i] < 5.0) continue;
    ++scored;
    claimed += healthy.confident[i] ? 1 : 0;
    EXPECT_FALSE(healthy.confident[i] && healthy.errors_m[i] > 0.5) << healthy.stamps_s[i];
  }
  EXPECT_GT(static_cast<double>(claimed), 0.8 * static_cast<double>(scored));
  const RunResult kidnapped =
      drive(*caster, *caster, base_params(), 14.0, true, false, 0.0, Carry{8.0, 0.4, -1.2, 0.3});
  for (std::size_t i = 0; i < kidnapped.stamps_s.size(); ++i) {
    EXPECT_FALSE(kidnapped.confident[i] && kidnapped.errors_m[i] > 0.5) << kidnapped.stamps_s[i];
  }
  // Sky: the scans see nothing; quality 1, no claim.
  const octomap::OcTree tree = sky_tree();
  const auto sky = raycast::make_caster(backends().front(), tree);
  const BowlGround bowl;
  const Pose3 truth = bowl_truth(bowl);
  LocalizerParams p = base_params();
  p.sources.pop_back();  // the laser alone
  p.init_pose = truth;
  Localizer loc(p, *sky, bowl);
  Rng noise(3);
  for (int k = 0; k <= 200; ++k) {
    const double t = k * 0.01;
    ASSERT_TRUE(loc.add_odometry({t, Pose3{}}).accepted);
    if (k % 10 == 5) {
      ASSERT_TRUE(loc.add_scan(laser_scan(*sky, truth, t, noise), kLaserMount).accepted);
      const PoseEstimate e = loc.estimate();
      EXPECT_GT(e.quality, 0.9);
      EXPECT_EQ(e.return_quality, 0.0);
      EXPECT_FALSE(e.confident);
    }
  }
}

// Carried 1.2 m sideways and turned 0.3 rad at 8 s: with recovery the
// filter is back under 0.1 m 2 s later; without it, still over 0.5 m off.
TEST(Localizer, RecoversFromAKidnap) {
  const auto caster = raycast::make_caster(backends().front(), *world().tree);
  const Carry carry{8.0, 0.4, -1.2, 0.3};
  LocalizerParams p = base_params();
  const RunResult on = drive(*caster, *caster, p, 14.0, true, false, 0.0, carry);
  p.recovery.enabled = false;
  const RunResult off = drive(*caster, *caster, p, 14.0, true, false, 0.0, carry);
  EXPECT_LT(error_at(on, 7.9), 0.05);  // well localized before
  EXPECT_GT(error_at(on, 8.05), 1.0);  // the kidnap, not yet noticed
  EXPECT_GE(on.recoveries, 1U);
  EXPECT_LT(error_at(on, 10.0), 0.1);
  EXPECT_LT(mean_tail(on.errors_m, on.errors_m.size() - 20), 0.05);
  EXPECT_EQ(off.recoveries, 0U);
  EXPECT_GT(error_at(off, 10.0), 0.5);
}

// The recovery searches a laser-only filter starts in 6 s standing still on
// the ramp world, its scans changed by `edit(scan, stamp, rng)` first.
std::size_t searches_on_edited_scans(std::size_t min_readings,
                                     const std::function<void(Scan2D&, double, Rng&)>& edit) {
  const auto caster = raycast::make_caster(backends().front(), *world().tree);
  LocalizerParams p = base_params();
  p.sources.pop_back();  // the laser alone
  p.recovery.min_readings = min_readings;
  const Pose3 at =
      settle_on_terrain(Pose3::from_xyz_rpy(-4.0, 0.5, 0, 0, 0, 0.05), world().grid, {}, {});
  p.init_pose = at;
  Localizer loc(p, *caster, world().grid);
  Rng noise(3);
  for (int k = 0; k <= 600; ++k) {
    const double t = k * 0.01;
    EXPECT_TRUE(loc.add_odometry({t, Pose3{}}).accepted);
    if (k % 10 != 5) continue;
    Scan2D scan = laser_scan(*caster, at, t, noise);
    edit(scan, t, noise);
    EXPECT_TRUE(loc.add_scan(scan, kLaserMount).accepted);
  }
  return loc.recovery_searches();
}

// A laser that keeps only 10 readings (a driver dropping the rest, as the
// Neato bag's does next to a wall), all of them wrong (someone stands in
// front of it): such scans are no evidence either way, and with the
// default `recovery_min_readings` no search starts; counted as evidence,
// the same scans start searches.
TEST(Localizer, ScansOfAFewReadingsStartNoSearch) {
  const auto ten_wrong = [](Scan2D& scan, double t, Rng&) {
    if (t <= 2.0) return;
    for (std::size_t i = 0; i < scan.ranges_m.size(); ++i) {
      scan.ranges_m[i] = i % 100 == 0 ? 0.4F : std::numeric_limits<float>::quiet_NaN();
    }
  };
  EXPECT_EQ(searches_on_edited_scans(16, ten_wrong), 0U);
  EXPECT_GE(searches_on_edited_scans(0, ten_wrong), 1U);
}

// A laser that keeps 21 readings (the Neato bag's), from 2 s on at random
// ranges: each scan counts (21 >= `recovery_min_readings`), but a search
// would be judged on the 10 it did not score, too few to tell a place from
// chance, so none runs; with the minimum at 8, searches run.
TEST(Localizer, NoSearchWhereTooFewReadingsWouldJudgeIt) {
  const auto twenty_one_random = [](Scan2D& scan, double t, Rng& rng) {
    for (std::size_t i = 0; i < scan.ranges_m.size(); ++i) {
      if (i % 54 != 0) {
        scan.ranges_m[i] = std::numeric_limits<float>::quiet_NaN();
      } else if (t > 2.0) {
        scan.ranges_m[i] = static_cast<float>(rng.uniform(0.3, 8.0));
      }
    }
  };
  EXPECT_EQ(searches_on_edited_scans(16, twenty_one_random), 0U);
  EXPECT_GE(searches_on_edited_scans(8, twenty_one_random), 1U);
}

// Scans that match nowhere (every range drawn at random: the robot carried
// out of its map): the searches widen 0.5 s apart (2, 4, 8 m, then the
// whole map), then each further one waits twice as long as the last (1, 2,
// 4, 8, 8 s): 7 searches in the first 10 s and 9 in 30 s, not 59.
TEST(Localizer, SearchesThatFindNothingBackOff) {
  const auto caster = raycast::make_caster(backends().front(), *world().tree);
  LocalizerParams p = base_params();
  p.sources.pop_back();  // the laser alone
  const Pose3 at =
      settle_on_terrain(Pose3::from_xyz_rpy(-4.0, 0.5, 0, 0, 0, 0.05), world().grid, {}, {});
  p.init_pose = at;
  Localizer loc(p, *caster, world().grid);
  Rng noise(5);
  std::size_t searches_at_10s = 0;
  for (int k = 0; k <= 3000; ++k) {
    const double t = k * 0.01;
    ASSERT_TRUE(loc.add_odometry({t, Pose3{}}).accepted);
    if (k == 1000) searches_at_10s = loc.recovery_searches();
    if (k % 10 != 5) continue;
    Scan2D scan = laser_scan(*caster, at, t, noise);
    for (float& r : scan.ranges_m) r = static_cast<float>(noise.uniform(0.3, 8.0));
    ASSERT_TRUE(loc.add_scan(scan, kLaserMount).accepted);
  }
  EXPECT_GE(searches_at_10s, 5U);
  EXPECT_LE(loc.recovery_searches(), 12U) << "the searches did not back off";
  EXPECT_GE(loc.recovery_searches(), searches_at_10s + 2U) << "the searches stopped";
}

// Told nothing (init: global: drive()'s initial pose is ignored), the filter
// finds the robot on the ramp world from its first scans, with the laser and lidar and with either
// alone: the estimate is under 0.1 m a second later and stays there.
TEST(Localizer, GlobalLocalizationFindsTheRobot) {
  const auto caster = raycast::make_caster(backends().front(), *world().tree);
  for (const char* sensors : {"both", "laser", "lidar"}) {
    LocalizerParams p = base_params();
    p.init = LocalizerParams::Init::kGlobal;
    if (std::string(sensors) == "laser") p.sources.pop_back();
    if (std::string(sensors) == "lidar") p.sources.erase(p.sources.begin());
    const RunResult r = drive(*caster, *caster, p, 6.0, std::string(sensors) != "laser");
    // The search runs on the first scans of every source.
    ASSERT_GE(r.recoveries, 1U) << sensors;
    EXPECT_LT(r.recovery_stamps_s.front(), 0.1) << sensors;
    for (std::size_t i = 0; i < r.stamps_s.size(); ++i) {
      if (r.stamps_s[i] >= 1.0) {
        ASSERT_LT(r.errors_m[i], 0.1) << sensors << " at " << r.stamps_s[i];
      }
    }
  }
}

/// Two 5 x 5 m rooms 7 m apart, alike but for a pillar in the second, 1.5 m
/// west of its centre: from the first room's centre facing east, the laser
/// (270 degrees) cannot tell them apart; turned past 45 degrees, it can.
struct TwinRooms {
  std::unique_ptr<octomap::OcTree> tree = std::make_unique<octomap::OcTree>(0.1);
  mapping::ElevationGrid grid;
  TwinRooms() {
    octomap::OcTree& t = *tree;
    for (const double cx : {-3.5, 3.5}) {
      raycast::add_box(t, {cx - 2.5, -2.5, -0.3}, {cx + 2.5, 2.5, 0.0});  // floor
      raycast::add_box(t, {cx - 2.7, -2.7, -0.3}, {cx - 2.5, 2.7, 2.0});  // walls
      raycast::add_box(t, {cx + 2.5, -2.7, -0.3}, {cx + 2.7, 2.7, 2.0});
      raycast::add_box(t, {cx - 2.5, -2.7, -0.3}, {cx + 2.5, -2.5, 2.0});
      raycast::add_box(t, {cx - 2.5, 2.5, -0.3}, {cx + 2.5, 2.7, 2.0});
      raycast::add_box(t, {cx + 1.0, 1.0, 0.0}, {cx + 1.4, 1.4, 1.0});  // a box in each
    }
    raycast::add_box(t, {1.6, -0.2, 0.0}, {2.0, 0.2, 2.0});  // the second room's pillar
    raycast::finish_tree(t);
    mapping::GridGeometry& g = grid.geometry;
    g.resolution_m = 0.1;
    g.origin_x_m = -7.0;
    g.origin_y_m = -3.0;
    g.width = 140;
    g.height = 60;
    grid.elevation_m.assign(g.cells(), std::numeric_limits<float>::quiet_NaN());
    grid.occupancy.assign(g.cells(), mapping::kUnknown);
    for (int row = 0; row < g.height; ++row) {
      for (int col = 0; col < g.width; ++col) {
        const Eigen::Vector2d c = g.cell_centre(col, row);
        const double dx = std::abs(c.x()) - 3.5;  // from either room's centre
        if (std::abs(dx) > 2.2 || std::abs(c.y()) > 2.2) continue;
        grid.elevation_m[grid.index(col, row)] = 0.0F;
        grid.occupancy[grid.index(col, row)] = mapping::kFree;
      }
    }
  }
};

// Global localization in the first room facing east: two modes, one per
// room, until the robot turns and the second room's pillar (or its
// absence) tells them apart: at 0.8 s both are there, at 8 s the first.
TEST(Localizer, TwinRoomsKeepTwoModesUntilTheScansDiffer) {
  const TwinRooms rooms;
  const auto caster = raycast::make_caster(backends().front(), *rooms.tree);
  LocalizerParams p = base_params();
  p.sources.pop_back();  // the laser alone
  p.init = LocalizerParams::Init::kGlobal;
  Localizer loc(p, *caster, rooms.grid);
  Rng noise(9);
  const Pose3 at = Pose3::from_xyz_rpy(-3.5, 0.0, 0.0, 0, 0, 0);
  std::vector<Mode> early;
  for (int k = 0; k <= 800; ++k) {
    const double t = k * 0.01;
    // Still for 1 s, then a half turn at 1 rad/s, then still.
    const double yaw = std::clamp(t - 1.0, 0.0, std::numbers::pi);
    const Pose3 truth = Pose3::from_xyz_rpy(-3.5, 0.0, 0.0, 0, 0, yaw);
    ASSERT_TRUE(loc.add_odometry({t, Pose3::from_xyz_rpy(0, 0, 0, 0, 0, yaw)}).accepted);
    if (k % 10 == 5) {
      const InputResult r = loc.add_scan(laser_scan(*caster, truth, t, noise), kLaserMount);
      ASSERT_TRUE(r.accepted) << r.reason;
    }
    if (k == 80) early = loc.modes();
  }

  ASSERT_GE(early.size(), 2U);
  const auto in_room = [](const Mode& m, double cx) {
    return std::abs(m.estimate.pose.x() - cx) < 0.3 && std::abs(m.estimate.pose.y()) < 0.3;
  };
  // The two heaviest: one in each room, neither negligible.
  EXPECT_TRUE((in_room(early[0], -3.5) && in_room(early[1], 3.5)) ||
              (in_room(early[0], 3.5) && in_room(early[1], -3.5)))
      << early[0].estimate.pose.x() << " " << early[1].estimate.pose.x();
  EXPECT_GT(early[1].weight, 0.05);
  const std::vector<Mode> late = loc.modes();
  ASSERT_FALSE(late.empty());
  EXPECT_TRUE(in_room(late[0], -3.5)) << late[0].estimate.pose.x();
  EXPECT_GT(late[0].weight, 0.95);
  EXPECT_LT((loc.estimate().pose.translation() - at.translation()).norm(), 0.1);
}

/// A 4 x 4 m room open to the east on a 30 x 30 m open floor, searched on
/// a lattice about 3 m apart (a small `global_candidates`): the nearest
/// lattice poses lie a metre or more off the robot, in the room.
struct RoomInTheOpen {
  std::unique_ptr<octomap::OcTree> tree = std::make_unique<octomap::OcTree>(0.1);
  mapping::ElevationGrid grid;
  RoomInTheOpen() {
    octomap::OcTree& t = *tree;
    raycast::add_box(t, {-2.2, -2.2, 0.0}, {-2.0, 2.2, 2.0});  // west wall
    raycast::add_box(t, {-2.0, -2.2, 0.0}, {2.0, -2.0, 2.0});  // south
    raycast::add_box(t, {-2.0, 2.0, 0.0}, {2.0, 2.2, 2.0});    // north
    raycast::add_box(t, {-1.0, 1.2, 0.0}, {-0.6, 1.6, 1.0});   // a box in it
    raycast::finish_tree(t);
    mapping::GridGeometry& g = grid.geometry;
    g.resolution_m = 0.1;
    g.origin_x_m = g.origin_y_m = -15.0;
    g.width = g.height = 300;
    grid.elevation_m.assign(g.cells(), 0.0F);
    grid.occupancy.assign(g.cells(), mapping::kFree);
    for (int row = 0; row < g.height; ++row) {
      for (int col = 0; col < g.width; ++col) {
        const Eigen::Vector2d c = g.cell_centre(col, row);
        const bool wall = c.x() > -2.3 && c.x() < 2.1 && c.y() > -2.3 && c.y() < 2.3 &&
                          !(c.x() > -1.9 && c.y() > -1.9 && c.y() < 1.9);
        if (wall) grid.occupancy[grid.index(col, row)] = mapping::kOccupied;
      }
    }
  }
};

// Global localization with the laser alone, the robot in the room facing
// its open side: in the open every reading is "no return" wherever the
// robot stands, so a sharp range model on the coarse lattice, whose nearest
// poses sit a metre off the robot and fit none of its returns, ranks the
// open floor with the room; the search's coarse rounds score with a sigma
// of half the step and find the room on every seed.
TEST(Localizer, GlobalSearchFindsARoomInTheOpenFromACoarseLattice) {
  const RoomInTheOpen room;
  const auto caster = raycast::make_caster(backends().front(), *room.tree);
  const Pose3 truth = Pose3::from_xyz_rpy(0.3, -0.4, 0.0, 0, 0, 0.2);
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    LocalizerParams p = base_params();
    p.sources.pop_back();  // the laser alone
    p.init = LocalizerParams::Init::kGlobal;
    p.seed = seed;
    p.recovery.global_candidates = 3000;
    Localizer loc(p, *caster, room.grid);
    Rng noise(seed + 20);
    for (int k = 0; k <= 100; ++k) {
      const double t = k * 0.01;
      ASSERT_TRUE(loc.add_odometry({t, Pose3{}}).accepted);
      if (k % 10 == 5) {
        const InputResult r = loc.add_scan(laser_scan(*caster, truth, t, noise), kLaserMount);
        ASSERT_TRUE(r.accepted) << r.reason;
      }
    }
    const Pose3 e = loc.estimate().pose;
    EXPECT_LT((e.translation() - truth.translation()).head<2>().norm(), 0.3)
        << "seed " << seed << ": " << e.x() << " " << e.y();
  }
}

/// The bridge world (tests/test_worlds.hpp) and the grid the builder makes
/// of it: with every level, or the first the fill reaches (the deck cut).
struct BridgeMap {
  testing::BridgeWorld world = testing::make_bridge_world(0.1);
  mapping::ElevationGrid grid;
  explicit BridgeMap(bool multi_level) {
    mapping::ElevationBuildParams p;
    p.seed_x_m = 0.0;
    p.seed_y_m = -5.0;
    p.multi_level = multi_level;
    grid = mapping::build_elevation(*world.tree, p);
  }
};

const BridgeMap& bridge(bool multi_level) {
  static const BridgeMap levels(true);
  static const BridgeMap one(false);
  return multi_level ? levels : one;
}

/// The largest height and (x, y) errors of the estimate over a straight
/// drive at 1 m/s from (x0, y0) heading `yaw` (on the level nearest
/// `z_hint`), the truth on the bridge world's levels, the filter on
/// `filter_ground`, started at the truth.
struct LevelErrors {
  double dz_m{0.0}, dxy_m{0.0};
};
LevelErrors drive_on_levels(const ElevationMap& filter_ground, double x0, double y0, double yaw,
                            double z_hint, double duration_s) {
  const BridgeMap& map = bridge(true);
  const auto caster = raycast::make_caster(backends().front(), *map.world.tree);
  const ElevationMap& ground = map.grid;
  Pose3 truth =
      settle_on_terrain(Pose3::from_xyz_rpy(x0, y0, z_hint, 0, 0, yaw), ground, {}, std::nullopt);
  LocalizerParams params = base_params();
  params.init_pose = truth;
  params.init_error_x = params.init_error_y = 0.1;
  params.init_error_yaw = 0.05;
  Localizer loc(params, *caster, filter_ground);
  Rng noise(7);
  Pose3 odom;
  LevelErrors out;
  const double dt = 0.01;
  for (int k = 0; k * dt <= duration_s; ++k) {
    const double t = k * dt;
    if (k > 0) {
      const Pose3 step = Pose3::from_xyz_rpy(1.0 * dt, 0, 0, 0, 0, 0);
      truth = settle_on_terrain(truth * step, ground, {}, std::nullopt);
      odom = odom * step;
    }
    EXPECT_TRUE(loc.add_odometry({t, odom}).accepted);
    if (k % 10 != 5) continue;
    const InputResult r = loc.add_scan(laser_scan(*caster, truth, t, noise), kLaserMount);
    const InputResult c = loc.add_cloud(lidar_cloud(*caster, truth, t, noise), kLidarMount);
    if (!r.corrected && !c.corrected) continue;
    const Pose3 e = loc.estimate().pose;
    out.dz_m = std::max(out.dz_m, std::abs(e.z() - truth.z()));
    out.dxy_m = std::max(out.dxy_m, (e.translation() - truth.translation()).head<2>().norm());
  }
  return out;
}

// A map with two levels at one (x, y): over the bridge, up one ramp, along
// the deck 2 m above the road and down the other, the filter stays on the
// deck; along the road under it, on the road. With one level per cell (the
// grid before levels) the deck is not in the map and the particles, put on
// the road, are 2 m below the robot there.
TEST(Localizer, StaysOnTheDeckOverTheRoadAndOnTheRoadUnderIt) {
  const double pi = std::numbers::pi;
  const LevelErrors over = drive_on_levels(bridge(true).grid, 8.0, 0.0, pi, 1.0, 16.0);
  EXPECT_LT(over.dz_m, 0.15);
  EXPECT_LT(over.dxy_m, 0.3);
  const LevelErrors under = drive_on_levels(bridge(true).grid, 0.3, -6.0, pi / 2, 0.0, 12.0);
  EXPECT_LT(under.dz_m, 0.15);
  EXPECT_LT(under.dxy_m, 0.3);
  const LevelErrors cut = drive_on_levels(bridge(false).grid, 8.0, 0.0, pi, 1.0, 16.0);
  EXPECT_GT(cut.dz_m, 1.0);
}

// Global localization on the bridge world: the lattice covers both levels,
// and the scans tell the deck (open sky, the railings) from the road under
// it (the deck overhead): found on the level the robot is on.
TEST(Localizer, GlobalSearchFindsTheLevelTheRobotIsOn) {
  const BridgeMap& map = bridge(true);
  const auto caster = raycast::make_caster(backends().front(), *map.world.tree);
  for (const double z : {0.0, 2.0}) {
    const Pose3 truth =
        settle_on_terrain(Pose3::from_xyz_rpy(0.4, 0.2, z, 0, 0, 0.3), map.grid, {}, std::nullopt);
    ASSERT_NEAR(truth.z(), z, 1e-6);
    LocalizerParams p = base_params();
    p.init = LocalizerParams::Init::kGlobal;
    Localizer loc(p, *caster, map.grid);
    Rng noise(3);
    for (int k = 0; k <= 100; ++k) {
      const double t = k * 0.01;
      ASSERT_TRUE(loc.add_odometry({t, Pose3{}}).accepted);
      if (k % 10 == 5) {
        (void)loc.add_scan(laser_scan(*caster, truth, t, noise), kLaserMount);
        (void)loc.add_cloud(lidar_cloud(*caster, truth, t, noise), kLidarMount);
      }
    }
    const Pose3 e = loc.estimate().pose;
    EXPECT_LT((e.translation() - truth.translation()).head<2>().norm(), 0.3)
        << "z " << z << ": " << e.x() << " " << e.y() << " " << e.z();
    EXPECT_NEAR(e.z(), z, 0.15);
  }
}

// Same seed, 1 thread or 2 in the caster: bit-identical particles.
TEST(Localizer, OneThreadAndManyGiveIdenticalParticles) {
  raycast::CasterParams one;
  one.threads = 1;
  raycast::CasterParams many;
  many.threads = 4;
  const auto c1 = raycast::make_caster(backends().front(), *world().tree, one);
  const auto c4 = raycast::make_caster(backends().front(), *world().tree, many);
  // A kidnap at 2 s: the recovery's search is deterministic too.
  const Carry carry{2.0, 0.4, -1.2, 0.3};
  const RunResult a = drive(*c1, *c1, base_params(), 4.0, true, false, 0.0, carry);
  const RunResult b = drive(*c4, *c1, base_params(), 4.0, true, false, 0.0, carry);
  EXPECT_GE(a.recoveries, 1U);
  ASSERT_EQ(a.final_particles.size(), b.final_particles.size());
  for (std::size_t i = 0; i < a.final_particles.size(); ++i) {
    ASSERT_EQ(a.final_particles.poses[i].matrix(), b.final_particles.poses[i].matrix()) << i;
    ASSERT_EQ(a.final_particles.weights[i], b.final_particles.weights[i]) << i;
  }
}

TEST(Localizer, RatesFollowTheTimestamps) {
  const auto caster = raycast::make_caster(backends().front(), *world().tree);
  LocalizerParams params = base_params();
  params.reseed_rate_hz = 0.5;
  params.reseed.ess_fraction = 0.0;  // the fixed rate only
  Localizer loc(params, *caster, world().grid);
  Rng rng(1);
  const Pose3 truth = loc.estimate().pose;
  int predicted = 0, corrected = 0, reseeded = 0, scans = 0;
  // Odometry at 400 Hz, scans at 40 Hz, for 10 s of data.
  for (int k = 0; k <= 4000; ++k) {
    const double t = k / 400.0;
    const Pose3 odom = Pose3::from_xyz_rpy(0.001 * k, 0, 0, 0, 0, 0);
    predicted += loc.add_odometry({t, odom}).predicted ? 1 : 0;
    if (k % 10 == 0) {
      const InputResult r = loc.add_scan(laser_scan(*caster, truth, t, rng), kLaserMount);
      ++scans;
      ASSERT_TRUE(r.accepted) << r.reason;
      corrected += r.corrected ? 1 : 0;
      reseeded += r.reseeded ? 1 : 0;
    }
  }
  EXPECT_NEAR(predicted, 1000, 2);  // 100 Hz of 400 Hz odometry
  EXPECT_NEAR(corrected, 100, 1);   // 10 Hz of 40 Hz scans
  EXPECT_EQ(reseeded, 5);           // every 2 s of 10 s, the first at 2 s
  EXPECT_EQ(loc.timings().correct.count, static_cast<std::size_t>(corrected));
  EXPECT_EQ(loc.timings().reseed.count, 5U);
}

// Odometry that leaps 10^6 m (issue "hostile input"): one such sample is a
// glitch, rejected, and the particles stay; two that agree are a reset of
// the odometry frame: accepted, and the particles move only by the steps
// after it.
TEST(Localizer, OdometryJumpIsAGlitchOrAFrameReset) {
  const auto caster = raycast::make_caster(backends().front(), *world().tree);
  Localizer loc(base_params(), *caster, world().grid);
  const Eigen::Vector3d start = loc.estimate().pose.translation();
  const auto at = [](double x) {
    return Pose3(Eigen::Vector3d(x, 0, 0), Eigen::Quaterniond::Identity());
  };
  EXPECT_TRUE(loc.add_odometry({0.0, at(0.0)}).accepted);
  EXPECT_TRUE(loc.add_odometry({0.1, at(0.1)}).accepted);
  InputResult r = loc.add_odometry({0.2, at(1e6)});
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("max_odometry_speed"), std::string::npos) << r.reason;
  EXPECT_TRUE(loc.add_odometry({0.3, at(0.3)}).accepted);  // the glitch is over
  EXPECT_NEAR(loc.estimate().pose.x() - start.x(), 0.3, 0.1);
  // A reset: 1e6 and then 1e6 + 0.1.
  EXPECT_FALSE(loc.add_odometry({0.4, at(1e6)}).accepted);
  EXPECT_TRUE(loc.add_odometry({0.5, at(1e6 + 0.1)}).accepted);
  EXPECT_TRUE(loc.add_odometry({0.6, at(1e6 + 0.2)}).accepted);
  EXPECT_NEAR(loc.estimate().pose.x() - start.x(), 0.5, 0.15);
  for (const Pose3& p : loc.particles().poses) ASSERT_TRUE(p.all_finite());
}

// A million inputs, odometry 10 us apart (the 5 s history would hold all of
// them), an IMU averaged over 1 s at the same rate, one in twenty-five
// rejected (NaN, out of order) and a scan every 20,000: the heap in use
// grows no more over the last 800,000 inputs than 1 MB (the samples are
// capped: 21 MB -> 47 MB without the cap).
TEST(Localizer, AMillionInputsWithRejectionsKeepMemoryBounded) {
  const auto caster = raycast::make_caster(backends().front(), *world().tree);
  LocalizerParams params = base_params(8);
  params.inclination_window_s = 1.0;
  Localizer loc(params, *caster, world().grid);
  const Pose3 start = loc.estimate().pose;
  Rng rng(7);
  std::size_t rejected = 0, corrected = 0;
  std::size_t heap_at_200k = 0;
  double t = 0.0;
  const auto odometry_at = [&](double s) {
    return Pose3(Eigen::Vector3d(0.05 * s, 0, 0), Eigen::Quaterniond::Identity());
  };
  for (int i = 0; i < 1'000'000; ++i) {
    if (i == 200'000) heap_at_200k = mallinfo2().uordblks;
    const int kind = static_cast<int>(rng.uniform(0.0, 100.0));
    InputResult r;
    if (kind < 2) {
      r = loc.add_odometry(
          {t, Pose3(Eigen::Vector3d(std::nan(""), 0, 0), Eigen::Quaterniond::Identity())});
    } else if (kind < 4) {
      r = loc.add_odometry({t - 1.0, odometry_at(t - 1.0)});  // out of order
    } else if (kind < 8) {
      r = loc.add_inclination({t, kind == 4 ? std::nan("") : 0.0, 0.0});
    } else {
      t += 1e-5;
      r = loc.add_odometry({t, odometry_at(t)});
    }
    if (i % 20'000 == 19'999) {
      const Pose3 truth =
          Pose3::from_xyz_rpy(start.x() + 0.05 * t, start.y(), start.z(), 0.0, 0.0, start.yaw());
      const InputResult s = loc.add_scan(laser_scan(*caster, truth, t, rng), kLaserMount);
      corrected += s.corrected ? 1 : 0;
    }
    rejected += r.accepted ? 0 : 1;
  }
  const std::size_t heap_at_end = mallinfo2().uordblks;
  EXPECT_GT(rejected, 35'000U);
  EXPECT_GT(corrected, 40U);
  EXPECT_TRUE(loc.estimate().pose.all_finite());
  EXPECT_NEAR(loc.estimate().pose.x() - start.x(), 0.05 * t, 0.2);
  EXPECT_LT(static_cast<double>(heap_at_end), static_cast<double>(heap_at_200k) + 1e6)
      << "heap in use " << heap_at_200k << " -> " << heap_at_end << " bytes";
}

TEST(Localizer, RejectsBadAndLateInputsWithAReason) {
  const auto caster = raycast::make_caster(backends().front(), *world().tree);
  Localizer loc(base_params(), *caster, world().grid);
  Rng rng(1);
  EXPECT_TRUE(loc.add_odometry({1.0, Pose3()}).accepted);
  InputResult r = loc.add_odometry({0.5, Pose3()});
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("out of order"), std::string::npos) << r.reason;
  r = loc.add_odometry({std::nan(""), Pose3()});
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("not finite"), std::string::npos);
  r = loc.add_odometry(
      {2.0, Pose3(Eigen::Vector3d(std::nan(""), 0, 0), Eigen::Quaterniond::Identity())});
  EXPECT_FALSE(r.accepted);
  EXPECT_TRUE(loc.add_odometry({3.0, Pose3()}).accepted);

  Scan2D scan = laser_scan(*caster, loc.estimate().pose, 1.0, rng);
  r = loc.add_scan(scan, kLaserMount);  // 2 s older than the odometry
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("too old"), std::string::npos) << r.reason;
  scan.stamp_s = 3.0;
  EXPECT_TRUE(loc.add_scan(scan, kLaserMount).corrected);
  r = loc.add_scan(scan, kLaserMount);  // the same stamp again
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("out of order"), std::string::npos);
  Scan2D empty = scan;
  empty.stamp_s = 3.2;
  empty.ranges_m.clear();
  r = loc.add_scan(empty, kLaserMount);
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("empty"), std::string::npos);
  Scan2D all_nan = scan;
  all_nan.stamp_s = 3.3;
  std::fill(all_nan.ranges_m.begin(), all_nan.ranges_m.end(), std::nanf(""));
  r = loc.add_scan(all_nan, kLaserMount);
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("no usable reading"), std::string::npos);
  Scan2D unknown = scan;
  unknown.sensor = "rear_laser";
  EXPECT_THROW(
      {
        try {
          loc.add_scan(unknown, kLaserMount);
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("rear_laser"), std::string::npos);
          EXPECT_NE(std::string(e.what()).find("laser, lidar"), std::string::npos);
          throw;
        }
      },
      std::invalid_argument);
  PointCloud as_cloud;
  as_cloud.sensor = "laser";
  as_cloud.points = {{1, 0, 0}};
  EXPECT_THROW(loc.add_cloud(as_cloud, kLaserMount), std::invalid_argument);
  EXPECT_FALSE(loc.add_inclination({3.0, std::nan(""), 0.0}).accepted);
  r = loc.add_inclination({3.0, 100.0, 0.0});  // degrees, or nonsense
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("beyond +-pi/2"), std::string::npos) << r.reason;
  EXPECT_TRUE(loc.add_inclination({3.0, 0.1, -0.2}).accepted);
  r = loc.add_odometry({3.5, Pose3(Eigen::Vector3d(1e300, 0, 0), Eigen::Quaterniond::Identity())});
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("beyond 1e7 m"), std::string::npos) << r.reason;
  EXPECT_TRUE(loc.add_odometry({3.6, Pose3()}).accepted);
  EXPECT_TRUE(loc.estimate().pose.all_finite());
  // Weights stay a distribution through it all.
  double total = 0;
  for (double w : loc.particles().weights) total += w;
  EXPECT_NEAR(total, 1.0, 1e-9);
}

// Roll and pitch come from the mean of the last inclination_window seconds of
// samples: a sample's noise averages out, and a real change is followed
// once the window has passed it.
TEST(Localizer, InclinationIsAveragedOverItsWindow) {
  const auto caster = raycast::make_caster(backends().front(), *world().tree);
  // A particle's roll and pitch after feeding `samples` at 50 Hz (odometry
  // alongside, so each sample is recent and the particles are re-settled).
  const auto attitude = [&](double window_s,
                            const std::vector<std::pair<double, double>>& samples) {
    LocalizerParams p = base_params();
    p.inclination_window_s = window_s;
    Localizer loc(p, *caster, world().grid);
    for (std::size_t k = 0; k < samples.size(); ++k) {
      const double t = 0.02 * static_cast<double>(k);
      EXPECT_TRUE(loc.add_inclination({t, samples[k].first, samples[k].second}).accepted);
      EXPECT_TRUE(
          loc.add_odometry({t, Pose3::from_xyz_rpy(0.001 * static_cast<double>(k), 0, 0, 0, 0, 0)})
              .accepted);
    }
    const Rpy r = loc.particles().poses.front().rpy();
    return std::pair{r.roll_rad, r.pitch_rad};
  };
  // Noise: +-0.02 rad alternating about roll 0, pitch 0.05.
  std::vector<std::pair<double, double>> noisy;
  for (int k = 0; k < 51; ++k) noisy.emplace_back(k % 2 ? -0.02 : 0.02, k % 2 ? 0.03 : 0.07);
  const auto [roll_latest, pitch_latest] = attitude(0.0, noisy);
  EXPECT_NEAR(roll_latest, 0.02, 1e-9);  // the last sample alone
  EXPECT_NEAR(pitch_latest, 0.07, 1e-9);
  const auto [roll_mean, pitch_mean] = attitude(0.2, noisy);
  EXPECT_NEAR(roll_mean, 0.0, 0.002);  // 11 samples in 0.2 s: one +-0.02 left over
  EXPECT_NEAR(pitch_mean, 0.05, 0.002);
  // A step to 0.1 rad, 0.3 s before the end: past the window, fully followed.
  std::vector<std::pair<double, double>> step(36, {0.0, 0.0});
  step.resize(51, {0.1, -0.1});
  const auto [roll_step, pitch_step] = attitude(0.2, step);
  EXPECT_NEAR(roll_step, 0.1, 1e-9);
  EXPECT_NEAR(pitch_step, -0.1, 1e-9);
}

TEST(Localizer, InvalidParametersNameTheKey) {
  const auto caster = raycast::make_caster(backends().front(), *world().tree);
  LocalizerParams p = base_params();
  p.reseed.min_particles = 300;
  try {
    Localizer loc(p, *caster, world().grid);
    FAIL() << "accepted min > max";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("max_particles"), std::string::npos) << e.what();
  }
  p = base_params();
  p.sources[0].distance_perception_error = 0.0;
  EXPECT_THROW(Localizer(p, *caster, world().grid), std::invalid_argument);
  p = base_params();
  p.sources.clear();
  EXPECT_THROW(Localizer(p, *caster, world().grid), std::invalid_argument);
  p = base_params();
  p.tilt_search_step_rad = std::nan("");
  EXPECT_THROW(Localizer(p, *caster, world().grid), std::invalid_argument);
  p = base_params();
  p.inclination_window_s = -0.1;
  try {
    Localizer loc(p, *caster, world().grid);
    FAIL() << "accepted a negative inclination window";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("inclination_window"), std::string::npos) << e.what();
  }
  for (const auto& [key, edit] :
       std::vector<std::pair<std::string, std::function<void(LocalizerParams&)>>>{
           {"recovery_max_radius", [](LocalizerParams& q) { q.recovery.max_radius_m = 1.0; }},
           {"recovery_radius", [](LocalizerParams& q) { q.recovery.radius_m = 0.0; }},
           {"recovery_quality_drop", [](LocalizerParams& q) { q.recovery.quality_drop = 1.5; }},
           {"recovery_yaw_bins", [](LocalizerParams& q) { q.recovery.yaw_bins = 0; }},
           {"recovery_readings", [](LocalizerParams& q) { q.recovery.readings = 0; }}}) {
    p = base_params();
    edit(p);
    try {
      Localizer loc(p, *caster, world().grid);
      FAIL() << "accepted a bad " << key;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("'" + key + "'"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace incline
