// The simulator: exact ranges, poses on the surface, drift statistics.

#include "incline/eval/simulator.hpp"

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "incline/eval/evaluate.hpp"
#include "incline/eval/run.hpp"

#include "test_eval_world.hpp"

namespace incline::eval {
namespace {

SimulationParams noiseless() {
  SimulationParams p;
  p.laser_noise_m = p.lidar_noise_m = 0.0;
  p.dropout = 0.0;
  p.imu_noise_rad = 0.0;
  p.odometry_distance_error = p.odometry_rotation_error = 0.0;
  p.odometry_heading_drift_rad_per_m = 0.0;
  return p;
}

// A wall at x = 5 seen by the laser 0.2 m ahead of the base, from the
// standing start: the straight-ahead beam reads exactly 4.8 m.
TEST(Simulator, LaserReadsTheExactRangeToAPlane) {
  TriangleMesh world;
  world.add_box({-10, -10, -0.5F}, {10, 10, 0});
  world.add_box({5, -10, 0}, {6, 10, 3});
  const Simulation sim(world, {{0.5, 0.0}}, {0.0, 0.0, 0.0}, noiseless());
  const eval::Run& run = sim.run();
  std::size_t laser = 0;
  while (run.sensors[run.scans[laser].sensor].type != SourceParams::Type::kLaser) ++laser;
  const Scan2D scan = sim.laser(laser);
  ASSERT_EQ(scan.ranges_m.size(), 1081U);
  const std::size_t ahead = 540;  // -135 deg + 540 * 0.25 deg = 0
  EXPECT_NEAR(scan.angle_min_rad + ahead * scan.angle_increment_rad, 0.0, 1e-12);
  const Pose3& base =
      run.ground_truth[static_cast<std::size_t>(std::lround(scan.stamp_s / 0.01))].pose;
  EXPECT_NEAR(scan.ranges_m[ahead], 5.0 - base.x() - 0.2, 1e-4);
  // 30 deg off axis the range is 1 / cos(30 deg) longer.
  const std::size_t off = ahead + 120;
  EXPECT_NEAR(scan.ranges_m[off], (5.0 - base.x() - 0.2) / std::cos(M_PI / 6), 1e-3);
  // The lidar's points lie on the floor or the wall.
  std::size_t lidar = 0;
  while (run.sensors[run.scans[lidar].sensor].type != SourceParams::Type::kPointCloud) ++lidar;
  const PointCloud cloud = sim.cloud(lidar);
  ASSERT_GT(cloud.points.size(), 5000U);
  const Pose3& b2 =
      run.ground_truth[static_cast<std::size_t>(std::lround(cloud.stamp_s / 0.01))].pose;
  const Pose3 sensor = b2 * run.sensors[run.scans[lidar].sensor].base_to_sensor;
  for (const Eigen::Vector3f& p : cloud.points) {
    const Eigen::Vector3d w = sensor * p.cast<double>();
    const bool on_floor = std::abs(w.z()) < 1e-3;
    const bool on_wall = std::abs(w.x() - 5.0) < 1e-3;
    const bool on_edge = std::abs(std::abs(w.y()) - 10.0) < 1e-3 || std::abs(w.x() + 10.0) < 1e-3;
    ASSERT_TRUE(on_floor || on_wall || on_edge) << w.transpose();
  }
}

// Sensors by beam-pattern name: the cloud has that pattern's beams (an
// OS1-64 inside four 8 m walls: every one of its 65,536 beams returns);
// "hokuyo-ut" is the 2D laser; two 3D lidars, a planar pattern as the
// simulated lidar, or an unknown name are errors naming the known ones.
TEST(Simulator, LidarPatternByName) {
  const SimulationParams p = simulation_params("2d,os1-64", 1.0, 3);
  EXPECT_TRUE(p.laser);
  EXPECT_TRUE(p.lidar);
  EXPECT_EQ(p.lidar_pattern, "os1-64");
  EXPECT_EQ(simulation_params("3d", 1.0, 3).lidar_pattern, "vlp16");
  EXPECT_THROW(simulation_params("3d,os1-64", 1.0, 3), std::invalid_argument);
  const SimulationParams h = simulation_params("hokuyo-ut,helios-32", 1.0, 3);
  EXPECT_TRUE(h.laser);  // the 2D laser by its pattern's name
  EXPECT_EQ(h.lidar_pattern, "helios-32");
  EXPECT_THROW(simulation_params("os1-64,vlp16", 1.0, 3), std::invalid_argument);
  try {
    simulation_params("hdl-32", 1.0, 3);
    FAIL() << "an unknown lidar was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("os1-64"), std::string::npos) << e.what();
  }
  TriangleMesh world;
  world.add_box({-10, -10, -0.5F}, {10, 10, 0});  // floor
  world.add_box({-11, -11, -1}, {-10, 11, 8});    // four walls
  world.add_box({10, -11, -1}, {11, 11, 8});
  world.add_box({-11, -11, -1}, {11, -10, 8});
  world.add_box({-11, 10, -1}, {11, 11, 8});
  SimulationParams q = noiseless();
  q.laser = false;
  q.lidar_pattern = "os1-64";
  const Simulation sim(world, {{0.5, 0.0}}, {0.0, 0.0, 0.0}, q);
  ASSERT_EQ(sim.run().sensors.size(), 1U);
  EXPECT_EQ(sim.run().sensors[0].pattern, "os1-64");
  EXPECT_EQ(sim.cloud(0).points.size(), 65536U);
  q.lidar_pattern = "hokuyo-ut";
  EXPECT_THROW(Simulation(world, {{0.5, 0.0}}, {0.0, 0.0, 0.0}, q), std::invalid_argument);
}

TEST(Simulator, TruthSitsOnTheRamp) {
  const TriangleMesh world = testing::small_world();
  const Simulation sim(world, {{6.0, 0.0}}, {-2.0, 0.0, 0.0}, noiseless());
  int checked = 0;
  for (const StampedPose& s : sim.run().ground_truth) {
    const double x = s.pose.x();
    if (x > 0.6 && x < 3.4) {  // all four wheels on the slope
      EXPECT_NEAR(s.pose.z(), 0.125 * x, 1e-3);
      EXPECT_NEAR(s.pose.rpy().pitch_rad, -std::atan(0.125), 1e-3);
      EXPECT_NEAR(s.pose.rpy().roll_rad, 0.0, 1e-3);
      ++checked;
    }
    if (x > 4.5) {
      EXPECT_NEAR(s.pose.z(), 0.5, 1e-3);  // on the platform
    }
  }
  EXPECT_GT(checked, 100);
}

// Drift drawn once per run: over 300 seeds the relative distance error has
// std distance_error (5 %) and the heading drift std 0.5 deg/m, within 15 %.
TEST(Simulator, OdometryDriftMatchesItsParameters) {
  TriangleMesh world;
  world.add_box({-5, -5, -0.5F}, {25, 5, 0});
  std::vector<double> scale, drift;
  SimulationParams p = noiseless();
  p.laser = false;
  p.lidar = true;
  p.odometry_distance_error = 0.05;
  p.odometry_heading_drift_rad_per_m = 0.5 * M_PI / 180.0;
  for (std::uint64_t seed = 1; seed <= 300; ++seed) {
    p.seed = seed;
    const Simulation sim(world, {{10.0, 0.0}}, {0.0, 0.0, 0.0}, p);
    const Pose3& odom = sim.run().odometry.back().odom_to_base;
    const double true_dist = sim.run().ground_truth.back().pose.x();
    // Straight ahead: the odometry's distance and heading give the drift.
    scale.push_back(odom.translation().norm() / true_dist - 1.0);
    drift.push_back(odom.yaw() / true_dist);
  }
  const auto sd = [](const std::vector<double>& v) {
    double m = 0, s = 0;
    for (double x : v) m += x;
    m /= static_cast<double>(v.size());
    for (double x : v) s += (x - m) * (x - m);
    return std::sqrt(s / static_cast<double>(v.size() - 1));
  };
  EXPECT_NEAR(sd(scale), 0.05, 0.05 * 0.15);
  EXPECT_NEAR(sd(drift), 0.5 * M_PI / 180.0, 0.5 * M_PI / 180.0 * 0.15);
}

// The IMU's roll/pitch error has the std `simulation_params` was given
// (evaluate's --imu-noise), and the option is range-checked.
TEST(Simulator, ImuNoiseMatchesItsParameter) {
  TriangleMesh world;
  world.add_box({-5, -5, -0.5F}, {25, 5, 0});
  for (const double sigma : {0.0, 0.003, 0.01}) {
    SimulationParams p = simulation_params("3d", 1.0, 7, sigma);
    const Simulation sim(world, {{15.0, 0.0}}, {0.0, 0.0, 0.0}, p);
    const eval::Run& run = sim.run();
    double sum2 = 0.0;
    for (const Inclination& m : run.imu) {
      const std::optional<Pose3> truth = interpolate(run.ground_truth, m.stamp_s);
      ASSERT_TRUE(truth);
      const Rpy r = truth->rpy();
      sum2 += std::pow(m.roll_rad - r.roll_rad, 2) + std::pow(m.pitch_rad - r.pitch_rad, 2);
    }
    ASSERT_GT(run.imu.size(), 500U);
    const double rms = std::sqrt(sum2 / (2.0 * static_cast<double>(run.imu.size())));
    EXPECT_NEAR(rms, sigma, 0.1 * sigma + 1e-9) << sigma;
  }
  EXPECT_THROW(simulation_params("3d", 1.0, 7, -0.01), std::invalid_argument);
  EXPECT_THROW(simulation_params("3d", 1.0, 7, std::nan("")), std::invalid_argument);
}

// evaluate's --odometry-error sets both scale errors and scales the heading
// drift with them; out of range is an error naming it.
TEST(Simulator, OdometryErrorOptionScalesTheDrift) {
  const SimulationParams d = simulation_params("3d", 1.0, 7);
  const SimulationParams p = simulation_params("3d", 1.0, 7, 0.01, 0.01);
  EXPECT_DOUBLE_EQ(p.odometry_distance_error, 0.01);
  EXPECT_DOUBLE_EQ(p.odometry_rotation_error, 0.01);
  EXPECT_NEAR(p.odometry_heading_drift_rad_per_m, d.odometry_heading_drift_rad_per_m / 5.0, 1e-15);
  const SimulationParams z = simulation_params("3d", 1.0, 7, 0.01, 0.0);
  EXPECT_EQ(z.odometry_heading_drift_rad_per_m, 0.0);
  for (const double bad : {-0.01, 0.6, std::nan("")}) {
    try {
      (void)simulation_params("3d", 1.0, 7, 0.01, bad);
      FAIL() << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("odometry error"), std::string::npos) << e.what();
    }
  }
}

TEST(Simulator, RouteOffTheWorldIsAnError) {
  TriangleMesh open_floor;  // no walls: the route drives off the edge
  open_floor.add_box({-10, -10, -0.5F}, {10, 10, 0});
  try {
    const Simulation sim(open_floor, {{30.0, 0.0}}, {0.0, 0.0, 0.0});
    FAIL() << "a route off the world was driven";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("the route leaves the world at (10.0"), std::string::npos)
        << e.what();
  }
  const TriangleMesh world = testing::small_world();
  EXPECT_THROW(Simulation(world, {}, {0.0, 0.0, 0.0}), std::invalid_argument);
}

// A route whose leg crosses the 1 m box at x 2..3.5, y -5..-4 is refused,
// naming where and which waypoint; beside the box, and sideways over the
// ramp's 0.25 m edge (a step the wheels climb), it drives.
TEST(Simulator, RouteThroughAWallIsAnError) {
  const TriangleMesh world = testing::small_world();
  try {
    const Simulation sim(world, {{5.0, -4.5}}, {0.0, -4.5, 0.0}, noiseless());
    FAIL() << "a route through the box was driven";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("runs into something solid at (2.00, -4.50)"), std::string::npos) << what;
    EXPECT_NE(what.find("waypoint (5.00, -4.50)"), std::string::npos) << what;
  }
  EXPECT_NO_THROW(Simulation(world, {{5.0, -6.0}}, {0.0, -6.0, 0.0}, noiseless()));
  EXPECT_NO_THROW(Simulation(world, {{2.0, 3.0}}, {2.0, -3.0, 1.5707963}, noiseless()));
}

// A kidnap moves the truth by its offset at its time and turns it; the
// odometry goes on as if nothing happened; bad kidnaps name themselves.
TEST(Simulator, KidnapMovesTheTruthNotTheOdometry) {
  const TriangleMesh world = testing::small_world();
  SimulationParams p = noiseless();
  p.kidnaps = {{2.0, -1.5, 2.0, 0.4}};
  const Simulation sim(world, {{-8.0, -6.0}}, {-1.0, -6.0, 3.14159}, p);
  const Simulation plain(world, {{-8.0, -6.0}}, {-1.0, -6.0, 3.14159}, noiseless());
  const auto truth_at = [](const Simulation& s, double t) {
    return *interpolate(s.run().ground_truth, t);
  };
  const Pose3 before = truth_at(sim, 1.99);
  const Pose3 after = truth_at(sim, 2.0);
  EXPECT_NEAR(after.x() - before.x(), -1.5 - 0.01, 0.01);  // and one step of driving
  EXPECT_NEAR(after.y() - before.y(), 2.0, 0.01);
  EXPECT_NEAR(wrap_angle(after.yaw() - before.yaw()), 0.4, 0.01);
  // Until then the two runs agree; the odometry never jumps.
  EXPECT_LT((truth_at(plain, 1.9).translation() - truth_at(sim, 1.9).translation()).norm(), 1e-9);
  for (std::size_t i = 1; i < sim.run().odometry.size(); ++i) {
    const Odometry& a = sim.run().odometry[i - 1];
    const Odometry& b = sim.run().odometry[i];
    ASSERT_LT((b.odom_to_base.translation() - a.odom_to_base.translation()).norm(), 0.05) << i;
  }
  p.kidnaps = {{2.0, 40.0, 0.0, 0.0}};
  try {
    const Simulation off(world, {{-8.0, -6.0}}, {-1.0, -6.0, 3.14159}, p);
    FAIL() << "a kidnap off the world was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("the kidnap at 2.0"), std::string::npos) << e.what();
  }
  p.kidnaps = {{2.0, std::nan(""), 0.0, 0.0}};
  EXPECT_THROW(Simulation(world, {{-8.0, -6.0}}, {-1.0, -6.0, 3.14159}, p), std::invalid_argument);
}

}  // namespace
}  // namespace incline::eval
