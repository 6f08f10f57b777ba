// The run format: round trips and malformed files.

#include "incline/eval/run.hpp"

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "incline/eval/simulator.hpp"
#include "test_eval_world.hpp"

namespace incline::eval {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("incline_test_run_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write(const fs::path& p, const std::string& text) {
  std::ofstream out(p);
  out << text;
}

std::string error_of(const fs::path& dir) {
  try {
    const eval::Run run = read_run(dir);
    const DiskScans scans(run, dir);
    for (std::size_t i = 0; i < run.scans.size(); ++i) {
      if (run.sensors[run.scans[i].sensor].type == SourceParams::Type::kLaser) {
        (void)scans.laser(i);
      } else {
        (void)scans.cloud(i);
      }
    }
  } catch (const RunError& e) {
    return e.what();
  }
  return "";
}

/// A short simulated run written to `dir`.
Simulation& simulated() {
  static const TriangleMesh world = testing::small_world();
  static Simulation sim(world, {{-2.0, -3.0}, {-2.0, 2.0}}, {-6.0, -3.0, 0.0}, [] {
    SimulationParams p;
    p.lidar_max_range_m = 20.0F;
    return p;
  }());
  return sim;
}

TEST(RunFormat, WrittenRunReadsBackTheSame) {
  const fs::path dir = temp_dir("roundtrip");
  Simulation& sim = simulated();
  eval::Run run = sim.run();
  write_run(run, sim, dir);
  const eval::Run back = read_run(dir);
  ASSERT_EQ(back.sensors.size(), 2U);
  EXPECT_EQ(back.sensors[0].name, "laser");
  EXPECT_EQ(back.sensors[0].beams, 1081U);
  EXPECT_NEAR(back.sensors[0].angle_increment_rad, run.sensors[0].angle_increment_rad, 1e-12);
  EXPECT_TRUE(back.sensors[1].base_to_sensor.matrix().isApprox(
      run.sensors[1].base_to_sensor.matrix(), 1e-9));
  ASSERT_EQ(back.odometry.size(), run.odometry.size());
  ASSERT_EQ(back.imu.size(), run.imu.size());
  ASSERT_EQ(back.ground_truth.size(), run.ground_truth.size());
  ASSERT_EQ(back.scans.size(), run.scans.size());
  for (std::size_t i = 0; i < run.odometry.size(); i += 37) {
    EXPECT_NEAR(back.odometry[i].stamp_s, run.odometry[i].stamp_s, 1e-9);
    EXPECT_TRUE(back.odometry[i].odom_to_base.matrix().isApprox(
        run.odometry[i].odom_to_base.matrix(), 1e-7));
  }
  const DiskScans disk(back, dir);
  for (std::size_t i = 0; i < 6; ++i) {
    if (back.sensors[back.scans[i].sensor].type == SourceParams::Type::kLaser) {
      const Scan2D a = sim.laser(i);
      const Scan2D b = disk.laser(i);
      ASSERT_EQ(a.ranges_m.size(), b.ranges_m.size());
      for (std::size_t k = 0; k < a.ranges_m.size(); ++k) {
        if (std::isnan(a.ranges_m[k])) {
          EXPECT_TRUE(std::isnan(b.ranges_m[k]));
        } else {
          EXPECT_EQ(a.ranges_m[k], b.ranges_m[k]);
        }
      }
    } else {
      const PointCloud a = sim.cloud(i);
      const PointCloud b = disk.cloud(i);
      ASSERT_EQ(a.points.size(), b.points.size());
      EXPECT_EQ(a.points.front(), b.points.front());
    }
  }
  // TUM round trip.
  write_tum(run.ground_truth, dir / "gt.tum");
  const auto gt = read_tum(dir / "gt.tum");
  ASSERT_EQ(gt.size(), run.ground_truth.size());
  EXPECT_TRUE(gt.back().pose.matrix().isApprox(run.ground_truth.back().pose.matrix(), 1e-7));
}

TEST(RunFormat, MalformedRunsNameTheFileAndLine) {
  const fs::path dir = temp_dir("bad");
  Simulation& sim = simulated();
  eval::Run run = sim.run();
  write_run(run, sim, dir);
  ASSERT_EQ(error_of(dir), "");
  const auto expect = [&](const std::string& file, const std::string& text,
                          const std::string& needle) {
    const fs::path d = temp_dir("bad_case");
    fs::copy(dir, d, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
    write(d / file, text);
    const std::string e = error_of(d);
    EXPECT_NE(e.find(needle), std::string::npos) << "wanted '" << needle << "' in: " << e;
  };
  expect("odometry.csv", "t,x,y,z,qx,qy,qz,qw\n0,0,0,0,0,0,0,1\n0.02,0,0,0,0,0,0\n",
         "odometry.csv:3: expected 8 columns, found 7");
  expect("odometry.csv", "t,x,y,z,qx,qy,qz,qw\n0,0,0,0,0,0,0,1\n0.02,abc,0,0,0,0,0,1\n",
         "odometry.csv:3: value 'abc' is not a number");
  expect("odometry.csv", "0.1,0,0,0,0,0,0,1\n0.05,0,0,0,0,0,0,1\n",
         "odometry.csv:2: time does not increase");
  expect("odometry.csv", "0,0,0,0,0,0,0,2\n", "odometry.csv:1: quaternion is not unit length");
  expect("odometry.csv", "t,x,y,z,qx,qy,qz,qw\n", "odometry.csv: no odometry rows");
  expect("imu.csv", "t,roll,pitch\n0,0.1\n", "imu.csv:2: expected 3 columns");
  expect("scans.csv", "t,sensor,file\n0,sonar,scans/x.bin\n",
         "scans.csv:2: unknown sensor 'sonar'");
  expect("scans.csv", "t,sensor,file\n0.05,laser,scans/laser/missing.bin\n",
         "missing.bin: file not found");
  expect("scans.csv",
         "t,sensor,file\n0.2,laser,scans/laser/000001.bin\n0.1,lidar,scans/lidar/000000.bin\n",
         "scans.csv:3: scans are not in time order");
  expect("scans/laser/000001.bin", "abc", "000001.bin: size is not a whole number of float32");
  expect("scans/laser/000001.bin", std::string(16, '\0'),
         "holds 4 ranges, run.yaml says 1081 beams");
  expect("run.yaml", "format: incline-run/1\nsensors: []\n", "'sensors' must list at least one");
  expect("run.yaml", "format: other\n", "key 'format' must be 'incline-run/1'");
  expect("run.yaml", "format: incline-run/1\nspeed: 3\n", "unknown key 'speed'");
  expect("run.yaml", "format: [\n", "invalid YAML");
  // A map where text belongs, or as a key: yaml-cpp's bad conversion used
  // to escape with no file named.
  expect("run.yaml", "format: incline-run/1\nworld: {a: 1}\n", "key 'world' must be text");
  expect("run.yaml", "format: incline-run/1\n? {a: 1}\n: 2\n", "a key that is not a name");
  // A file cut inside its sensor list (the run-folder fuzz target, under
  // ASan): an entry that is a word, or a list.
  expect("run.yaml", "format: incline-run/1\nsensors:\n  - na",
         "run.yaml: key 'sensors': entry 0 must be a map of the sensor's keys");
  expect("run.yaml", "format: incline-run/1\nsensors:\n  - [a, b]\n", "entry 0 must be a map");
  expect("ground_truth.tum", "0 0 0 0 0 0 0 1\n0.01 0 0 0 0 0 1\n",
         "ground_truth.tum:2: expected 8 columns");
  fs::remove(dir / "run.yaml");
  EXPECT_NE(error_of(dir).find("run.yaml: file not found"), std::string::npos);
}

TEST(RunFormat, InterpolatesTrajectories) {
  const std::vector<StampedPose> traj{{1.0, Pose3::from_xyz_rpy(0, 0, 0, 0, 0, 0)},
                                      {2.0, Pose3::from_xyz_rpy(2, 4, 0, 0, 0, 0.5)}};
  EXPECT_FALSE(interpolate(traj, 0.5));
  EXPECT_FALSE(interpolate(traj, 2.5));
  const Pose3 mid = *interpolate(traj, 1.25);
  EXPECT_NEAR(mid.x(), 0.5, 1e-12);
  EXPECT_NEAR(mid.y(), 1.0, 1e-12);
  EXPECT_NEAR(mid.yaw(), 0.125, 1e-12);
}

}  // namespace
}  // namespace incline::eval
