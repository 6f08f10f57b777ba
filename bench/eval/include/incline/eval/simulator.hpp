#pragma once
/// \file
/// The simulator: a differential-drive robot follows a route over a world
/// mesh; its true 6-DoF pose sits on the surface under its wheels; a 2D lidar
/// and a 3D lidar are cast against the mesh (never the voxel map) with noise
/// and dropouts; odometry integrates the true motion with drift; an IMU
/// reports roll and pitch with noise. All noise is seeded.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "incline/core/mesh.hpp"
#include "incline/eval/run.hpp"

namespace incline::eval {

/// A person carries the robot: at data time `stamp_s` its true pose moves by
/// (`dx_m`, `dy_m`) in the world frame and turns by `dyaw_rad`, and the
/// odometry sees none of it. The robot then drives on to the waypoint it was
/// heading for.
struct Kidnap {
  double stamp_s{0.0};
  double dx_m{0.0};
  double dy_m{0.0};
  double dyaw_rad{0.0};
};

/// The names of the simulated sensors in a run (and so of the sources that
/// an evaluation's localizer gets for them).
inline constexpr const char* kSimulatedLaser = "laser";
inline constexpr const char* kSimulatedLidar = "lidar";

/// What is simulated. Defaults from the evaluation issue.
struct SimulationParams {
  double speed_mps{1.0};  ///< cruise speed over the ground
  double max_turn_rate_rad_s{0.8};
  double waypoint_tolerance_m{0.2};
  bool laser{true};  ///< hokuyo-ut (1,081 beams, 270 deg), mounted on the base
  bool lidar{true};  ///< a 3D lidar, `lidar_pattern`
  /// beam_pattern() name of the 3D lidar: "vlp16" (28,800 beams) or another
  /// 3D pattern such as "os1-64" (65,536 beams)
  std::string lidar_pattern{"vlp16"};
  double laser_rate_hz{10.0};
  double lidar_rate_hz{10.0};
  double laser_noise_m{0.02};  ///< range std
  double lidar_noise_m{0.03};
  double dropout{0.01};  ///< fraction of readings lost
  float laser_max_range_m{30.0F};
  float lidar_max_range_m{100.0F};  ///< capped by the pattern's rated range
  Pose3 laser_mount{Pose3::from_xyz_rpy(0.2, 0.0, 0.35, 0, 0, 0)};
  Pose3 lidar_mount{Pose3::from_xyz_rpy(0.0, 0.0, 0.7, 0, 0, 0)};
  double odometry_rate_hz{50.0};
  /// Odometry drift, drawn once per run: the wheel distance is scaled by
  /// 1 + N(0, distance_error), turns by 1 + N(0, rotation_error), and the
  /// heading drifts by N(0, heading_drift) rad per metre travelled.
  double odometry_distance_error{0.05};
  double odometry_rotation_error{0.05};
  double odometry_heading_drift_rad_per_m{0.5 * 3.14159265358979 / 180.0};
  double imu_rate_hz{50.0};
  double imu_noise_rad{0.01};        ///< roll and pitch std
  double wheel_half_length_m{0.25};  ///< footprint used to find roll and pitch
  double wheel_half_width_m{0.2};
  double step_s{0.01};  ///< truth integration step
  double max_duration_s{3600.0};
  std::uint64_t seed{1};
  std::vector<Kidnap> kidnaps;  ///< in any order; each must land on the world's ground
};

/// A simulated run: its odometry, IMU and ground truth are made at
/// construction, its scans on demand (deterministic by seed and index).
class Simulation final : public ScanSource {
 public:
  /// Drives from `start` (x, y, yaw) through `route`. Throws
  /// std::invalid_argument when the route leaves the world, runs into a
  /// wall (anything solid 0.6 m above the ground) or never ends,
  /// or a kidnap is not finite or lands off the world.
  Simulation(const TriangleMesh& world, const std::vector<Eigen::Vector2d>& route,
             const Eigen::Vector3d& start, const SimulationParams& params = {});
  ~Simulation() override;
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  [[nodiscard]] const Run& run() const { return run_; }
  [[nodiscard]] Run& run() { return run_; }
  [[nodiscard]] Scan2D laser(std::size_t index) const override;
  [[nodiscard]] PointCloud cloud(std::size_t index) const override;
  /// The odometry drift this run drew (for tests).
  [[nodiscard]] const Eigen::Vector3d& drift() const { return drift_; }

 private:
  [[nodiscard]] const Pose3& truth_at(double stamp_s) const;

  struct Impl;
  std::unique_ptr<Impl> impl_;
  Run run_;
  Eigen::Vector3d drift_{Eigen::Vector3d::Zero()};
};

/// Waypoints from a CSV of `x,y` rows (an optional header). Throws RunError
/// naming the file and line.
std::vector<Eigen::Vector2d> read_route(const std::filesystem::path& path);

}  // namespace incline::eval
