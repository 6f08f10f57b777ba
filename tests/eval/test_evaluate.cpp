// End to end on a small world: simulate, build the map from the mesh,
// localize with each backend, score.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "incline/eval/evaluate.hpp"
#include "incline/eval/replay.hpp"
#include "incline/eval/simulator.hpp"
#include "incline/eval/world.hpp"
#include "incline/mapping/elevation_builder.hpp"
#include "incline/mapping/map_casters.hpp"
#include "incline/raycast/mesh_caster.hpp"
#include "incline/raycast/octree_ray_caster.hpp"
#include "test_eval_world.hpp"

namespace incline::eval {
namespace {

class EvaluateBackend : public ::testing::TestWithParam<std::string> {};

// From 0.3 m / 0.1 rad off, 2D laser (every 4th beam), 35 s around the
// yard, up the ramp onto the platform and back: mean error after 5 s under
// 10 cm, max under 30 cm (seed 1: 7.6 cm and 12.5 cm with either backend).
TEST_P(EvaluateBackend, SmallWorldMeetsALooseBound) {
  static const TriangleMesh world = testing::small_world();
  static const mapping::Map map = mapping::build_map_from_mesh(world, 0.1, -6.0, -5.0);
  SimulationParams sp;
  sp.lidar = false;
  const Simulation sim(world, {{-6.0, 0.0}, {-1.0, 0.0}, {5.5, 0.0}, {-1.0, 0.0}, {-1.0, -6.0}},
                       {-6.0, -5.0, 1.57}, sp);
  LocalizerParams params;
  SourceParams laser;
  laser.name = "laser";
  laser.point_step = 4;
  params.sources = {laser};
  const Pose3& start = sim.run().ground_truth.front().pose;
  params.init_pose =
      Pose3::from_xyz_rpy(start.x() + 0.21, start.y() + 0.21, 0, 0, 0, start.yaw() + 0.1);
  params.init_error_x = params.init_error_y = 0.3;
  params.init_error_yaw = 0.1;
  const auto caster = mapping::make_map_caster(GetParam(), map, {});
  const Replay r = replay(sim.run(), sim, *caster, map.grid, params);
  const Metrics m = score(r, sim.run().ground_truth, 5.0);
  ASSERT_GT(m.samples, 150U);
  EXPECT_LT(m.translation_3d.mean, 0.10);
  EXPECT_LT(m.translation_3d.max, 0.30);
  EXPECT_LT(m.yaw.mean, 0.03);
  EXPECT_EQ(r.rejected, 0U);
  EXPECT_GT(m.realtime_factor, 0.0);
}

INSTANTIATE_TEST_SUITE_P(Backends, EvaluateBackend, ::testing::ValuesIn(mapping::map_backends()),
                         [](const auto& param_info) { return param_info.param; });

/// The mean range error against the mesh `world` of each caster in
/// `casters`, over the same beams: from 0.7 m above the traversable ground
/// of the small world, all around and 5-25 degrees down, counting only the
/// beams every caster and the mesh hit.
std::vector<double> range_errors(const TriangleMesh& world, const mapping::Map& map,
                                 const std::vector<const RayCaster*>& casters) {
  const raycast::MeshCaster exact(world);
  std::vector<Ray> rays;
  for (double x = -8.0; x <= 6.0; x += 0.37) {
    for (double y = -6.0; y <= 6.0; y += 1.1) {
      const GroundHeight g = map.grid.ground_at(x, y);
      if (g.status != GroundStatus::kTraversable) continue;
      for (int k = 0; k < 36; ++k) {
        const double az = k * 0.1745;
        const double el = -(5.0 + 20.0 * (k % 5) / 4.0) * 0.01745;
        rays.push_back({Eigen::Vector3f(static_cast<float>(x), static_cast<float>(y), g.z_m + 0.7F),
                        Eigen::Vector3f(static_cast<float>(std::cos(az) * std::cos(el)),
                                        static_cast<float>(std::sin(az) * std::cos(el)),
                                        static_cast<float>(std::sin(el))),
                        15.0F});
      }
    }
  }
  EXPECT_GT(rays.size(), 5000U);
  std::vector<RayResult> truth(rays.size());
  exact.cast(rays, truth);
  std::vector<std::vector<RayResult>> got(casters.size(), std::vector<RayResult>(rays.size()));
  for (std::size_t c = 0; c < casters.size(); ++c) casters[c]->cast(rays, got[c]);
  std::vector<double> err(casters.size(), 0.0);
  std::size_t n = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    bool all = truth[i].status == RayStatus::kHit;
    for (const auto& g : got) all = all && g[i].status == RayStatus::kHit;
    if (!all) continue;
    for (std::size_t c = 0; c < casters.size(); ++c)
      err[c] += std::abs(got[c][i].range_m - truth[i].range_m);
    ++n;
  }
  EXPECT_GT(n, rays.size() / 2);
  for (double& e : err) e /= static_cast<double>(std::max<std::size_t>(n, 1));
  return err;
}

// The terrain caster reads the ramp's slope and the walls closer to the
// world's own geometry than the voxels do: beams from 0.7 m above the ramp
// and the yard, all around and 5-25 degrees down, against the mesh's ranges.
// A map built from the mesh knows where in each voxel the surface is
// (Map::centroids): its faces there read closer still than at the
// mid-plane (0.033 against 0.045 m mean; the voxels: 0.41).
TEST(TerrainCaster, RangesCloserToTheWorldThanVoxels) {
  const TriangleMesh world = testing::small_world();
  const mapping::Map map = mapping::build_map_from_mesh(world, 0.1, -6.0, -5.0);
  ASSERT_NE(map.centroids, nullptr);
  EXPECT_GT(map.centroids->size(), 10000U);
  mapping::Map without = map;
  without.centroids.reset();
  const auto voxels = mapping::make_map_caster("embree", map, {});
  const auto terrain = mapping::make_map_caster("terrain", map, {});
  const auto mid_plane = mapping::make_map_caster("terrain", without, {});
  EXPECT_NE(terrain->build_info().representation.find("+surface"), std::string::npos);
  const std::vector<double> err =
      range_errors(world, map, {voxels.get(), terrain.get(), mid_plane.get()});
  EXPECT_LT(err[1], 0.5 * err[0]) << "voxels " << err[0] << " m, terrain " << err[1] << " m";
  EXPECT_LT(err[1], 0.8 * err[2]) << "mid-plane " << err[2] << " m, at the centroids " << err[1]
                                  << " m";
}

// A map built from a point cloud (the small world's surface sampled as a
// survey would, one point per ~3 cm on average, 1 cm of noise) keeps each
// voxel's mean point, and its faces there read closer to the world than at
// the mid-plane, as a map built from the mesh does.
TEST(TerrainCaster, APointCloudMapsWallsSitWhereItsPointsAre) {
  const TriangleMesh world = testing::small_world();
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.0F, 1.0F);
  std::normal_distribution<float> noise(0.0F, 0.01F);
  std::vector<Eigen::Vector3f> points;
  for (const auto& t : world.triangles) {
    const Eigen::Vector3f a = world.vertices[t[0]];
    const Eigen::Vector3f b = world.vertices[t[1]];
    const Eigen::Vector3f c = world.vertices[t[2]];
    const float area = 0.5F * (b - a).cross(c - a).norm();
    const auto n = static_cast<int>(std::ceil(area / 0.001F));
    for (int i = 0; i < n; ++i) {
      float s = u(rng);
      float r = u(rng);
      if (s + r > 1.0F) {
        s = 1.0F - s;
        r = 1.0F - r;
      }
      const Eigen::Vector3f p = a + s * (b - a) + r * (c - a);
      points.push_back(p + Eigen::Vector3f(noise(rng), noise(rng), noise(rng)));
    }
  }
  ASSERT_GT(points.size(), 100000U);
  mapping::ElevationBuildParams bp;
  bp.seed_x_m = -6.0;
  bp.seed_y_m = -5.0;
  const mapping::Map map = mapping::build_map(points, 0.1, bp);
  ASSERT_NE(map.centroids, nullptr);
  EXPECT_GT(map.centroids->size(), 10000U);
  mapping::Map without = map;
  without.centroids.reset();
  const auto terrain = mapping::make_map_caster("terrain", map, {});
  const auto mid_plane = mapping::make_map_caster("terrain", without, {});
  const std::vector<double> err = range_errors(world, map, {terrain.get(), mid_plane.get()});
  EXPECT_LT(err[0], 0.95 * err[1])
      << "mid-plane " << err[1] << " m, at the mean points " << err[0] << " m";
  // The ground lies at the points' mean height, not 2-3 sigma above it at
  // the highest of their noise: over the yard, against the mesh.
  const raycast::MeshCaster exact(world);
  double off = 0.0;
  int cells = 0;
  for (double x = -7.95; x < -2.0; x += 0.5) {
    for (double y = -4.95; y < 4.0; y += 0.5) {
      const GroundHeight g = map.grid.ground_at(x, y);
      if (g.status != GroundStatus::kTraversable) continue;
      const std::vector<Ray> down{
          {Eigen::Vector3f(static_cast<float>(x), static_cast<float>(y), 9.0F),
           Eigen::Vector3f(0.0F, 0.0F, -1.0F), 20.0F}};
      std::vector<RayResult> hit(1);
      exact.cast(down, hit);
      if (hit[0].status != RayStatus::kHit) continue;
      off += std::abs(g.z_m - (9.0 - hit[0].range_m));
      ++cells;
    }
  }
  ASSERT_GT(cells, 50);
  EXPECT_LT(off / cells, 0.01) << "mean ground height error over " << cells << " cells";
}

TEST(Metrics, StatsAndWrappedYaw) {
  const ErrorStats s = stats({0.1, 0.2, 0.3, 0.4});
  EXPECT_NEAR(s.mean, 0.25, 1e-12);
  EXPECT_NEAR(s.rmse, std::sqrt(0.075), 1e-12);
  EXPECT_NEAR(s.max, 0.4, 1e-12);
  EXPECT_NEAR(s.p95, 0.4, 1e-12);
  Replay r;
  r.steps.push_back({1.0, Pose3::from_xyz_rpy(1, 0, 0, 0, 0, 3.1), 0.5, 0.0, 10, 0, 1.0, "l"});
  const std::vector<StampedPose> truth{{0.0, Pose3::from_xyz_rpy(0, 0, 0, 0, 0, -3.1)},
                                       {2.0, Pose3::from_xyz_rpy(0, 0, 0, 0, 0, -3.1)}};
  const Metrics m = score(r, truth);
  ASSERT_EQ(m.samples, 1U);
  EXPECT_NEAR(m.translation_2d.mean, 1.0, 1e-12);
  EXPECT_NEAR(m.yaw.mean, 2 * M_PI - 6.2, 1e-9);  // wrapped, not 6.2
  // No estimate to score is an error, never a perfect score of 0 m.
  const auto message_of = [&](const Replay& replay, double settle) {
    try {
      (void)score(replay, truth, settle);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(
      message_of(r, 1.5).find("nothing to score: 1 corrections, none within the ground truth"),
      std::string::npos);  // inside the settling time
  Replay none;
  none.ignored_sensors = {"front_laser", "lidar"};
  EXPECT_NE(message_of(none, 0.0).find("names none of the run's sensors (front_laser, lidar)"),
            std::string::npos);
  EXPECT_NE(message_of(Replay{}, 0.0).find("made no correction"), std::string::npos);
}

// Kidnap scoring on a made-up replay: the robot jumps 1 m at 10 s; the
// estimate follows at 11 s. Quality falls at 10.2 s, the trace passes 3x its
// median at 10.5 s, the error is under 0.2 m from 11 s on.
TEST(Metrics, KidnapDetectionAndRecovery) {
  std::vector<StampedPose> truth;
  Replay r;
  for (int k = 0; k <= 200; ++k) {
    const double t = 0.1 * k;
    const double x = t < 10.0 ? 0.0 : 1.0;
    truth.push_back({t, Pose3::from_xyz_rpy(x, 0, 0, 0, 0, 0)});
    const double est = t < 11.0 ? 0.0 : 1.05;
    const double quality = t >= 10.15 && t < 11.0 ? 0.1 : 0.8;
    const double trace = t >= 10.45 && t < 11.0 ? 0.05 : 0.01;
    r.steps.push_back(
        {t, Pose3::from_xyz_rpy(est, 0, 0, 0, 0, 0), quality, trace, 100, 0, 1.0, "laser"});
    // The claim: as the quality, but withdrawn from 10.05 s on.
    r.steps.back().confident = quality > 0.5 && t < 10.05;
  }
  const std::vector<KidnapOutcome> out = score_kidnaps(r, truth, {10.0});
  ASSERT_EQ(out.size(), 1U);
  ASSERT_TRUE(out[0].detect_quality_s);
  EXPECT_NEAR(*out[0].detect_quality_s, 0.2, 1e-9);
  ASSERT_TRUE(out[0].detect_trace_s);
  EXPECT_NEAR(*out[0].detect_trace_s, 0.5, 1e-9);
  ASSERT_TRUE(out[0].recovery_s);
  EXPECT_NEAR(*out[0].recovery_s, 1.0, 1e-9);
  EXPECT_NEAR(out[0].error_after_m, 1.0, 1e-9);
  // A recovery must last recovered_hold_s: from 11 s to the end (20 s) is
  // 9 s, so a hold of 9.5 s is never met.
  KidnapRules strict;
  strict.recovered_hold_s = 9.5;
  EXPECT_FALSE(score_kidnaps(r, truth, {10.0}, strict)[0].recovery_s);
  // Never noticed: a threshold below every quality.
  KidnapRules blind;
  blind.low_quality = 0.05;
  EXPECT_FALSE(score_kidnaps(r, truth, {10.0}, blind)[0].detect_quality_s);
  // Outside the replay: nothing to measure it by.
  EXPECT_THROW((void)score_kidnaps(r, truth, {25.0}), std::invalid_argument);
  EXPECT_THROW((void)score_kidnaps(Replay{}, truth, {5.0}), std::invalid_argument);
  // Quality 0.8 (> 0.5) while 1 m off from 10.0 to 10.1: 2 of 201 estimates;
  // claimed at 10.0 alone: 1 of 201; nothing is more than 1.5 m off.
  EXPECT_NEAR(false_good_quality(r, truth, 0.5), 2.0 / 201.0, 1e-12);
  EXPECT_NEAR(false_confidence(r, truth), 1.0 / 201.0, 1e-12);
  EXPECT_EQ(false_confidence(r, truth, 1.5), 0.0);
  EXPECT_THROW((void)false_confidence(Replay{}, truth), std::invalid_argument);
  EXPECT_THROW((void)false_good_quality(Replay{}, truth, 0.5), std::invalid_argument);
}

TEST(Evaluate, ParsesKidnaps) {
  const Kidnap k = parse_kidnap("12.5:1,-2.5,0.3");
  EXPECT_DOUBLE_EQ(k.stamp_s, 12.5);
  EXPECT_DOUBLE_EQ(k.dx_m, 1.0);
  EXPECT_DOUBLE_EQ(k.dy_m, -2.5);
  EXPECT_DOUBLE_EQ(k.dyaw_rad, 0.3);
  for (const char* bad :
       {"12.5", "12.5:1,2", "12.5:1,2,3,4", "x:1,2,3", "1:nan,0,0", "1:1e999,0,0", "1:1,2,3abc"}) {
    try {
      (void)parse_kidnap(bad);
      FAIL() << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("kidnap '") + bad + "'"), std::string::npos)
          << e.what();
    }
  }
}

}  // namespace
}  // namespace incline::eval
