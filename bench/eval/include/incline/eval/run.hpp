#pragma once
/// \file
/// A run: what a robot recorded (odometry, IMU, scans) and, optionally, the
/// truth, in a folder a user can fill from their own robot:
///
///     run.yaml            sensors (names, types, beam patterns, extrinsics,
///                         rates), units, the files below
///     odometry.csv        t,x,y,z,qx,qy,qz,qw   odom -> base_footprint
///     imu.csv             t,roll,pitch          (optional) base inclination, rad
///     ground_truth.tum    t x y z qx qy qz qw   (optional) map -> base, TUM format
///     scans.csv           t,sensor,file         one row per scan, time order
///     scans/<sensor>/N.bin
///         laser: float32 little-endian ranges, one per beam (NaN: no reading,
///                +inf: no return); beam i at angle_min + i * angle_increment
///         pointcloud: float32 x, y, z, intensity per point (KITTI .bin), sensor frame
///
/// Times are seconds, lengths metres, angles radians. Readers reject
/// malformed files naming the file and the line.

#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "incline/core/beam_model.hpp"
#include "incline/core/pose.hpp"
#include "incline/core/sensor_data.hpp"

namespace incline::eval {

/// A malformed run file: names the file and, where it applies, the line.
class RunError : public std::runtime_error {
 public:
  RunError(const std::filesystem::path& file, const std::string& what)
      : std::runtime_error(file.string() + ": " + what) {}
  RunError(const std::filesystem::path& file, std::size_t line, const std::string& what)
      : std::runtime_error(file.string() + ":" + std::to_string(line) + ": " + what) {}
};

/// One sensor of a run.
struct SensorSpec {
  std::string name;
  SourceParams::Type type{SourceParams::Type::kLaser};
  std::string pattern;  ///< beam pattern name ("hokuyo-ut", "vlp16"), for reference
  double rate_hz{10.0};
  Pose3 base_to_sensor;  ///< extrinsic
  // Lasers:
  double angle_min_rad{0.0};
  double angle_increment_rad{0.0};
  std::size_t beams{0};
  float range_min_m{0.0F};
  float range_max_m{30.0F};
};

/// A laser scan of `sensor` at `stamp_s` with the sensor's geometry and no
/// ranges yet.
Scan2D empty_scan(const SensorSpec& sensor, double stamp_s);

/// A pose at a time (ground truth, estimates).
struct StampedPose {
  double stamp_s{0.0};
  Pose3 pose;
};

/// One scan of the run; its data lives in `file` (relative to the run
/// folder) or, for simulated runs, is made on demand.
struct ScanRecord {
  double stamp_s{0.0};
  std::size_t sensor{0};  ///< index into Run::sensors
  std::string file;
};

/// Everything but the scans' data.
struct Run {
  std::string world;  ///< where it came from ("builtin", a mesh path, a robot)
  std::vector<SensorSpec> sensors;
  std::vector<Odometry> odometry;
  std::vector<Inclination> imu;
  std::vector<StampedPose> ground_truth;
  std::vector<ScanRecord> scans;
  [[nodiscard]] double duration_s() const;
};

/// Gives the data of a run's scans.
class ScanSource {
 public:
  virtual ~ScanSource() = default;
  /// The scan of record `index` of a laser sensor.
  [[nodiscard]] virtual Scan2D laser(std::size_t index) const = 0;
  /// The points of record `index` of a point-cloud sensor.
  [[nodiscard]] virtual PointCloud cloud(std::size_t index) const = 0;
};

/// Reads a run folder (everything but the scans' data, which `DiskScans`
/// reads when asked). Throws RunError.
Run read_run(const std::filesystem::path& dir);

/// Writes `run` into `dir` (created), each scan's data from `scans`; sets
/// the records' `file`. Throws RunError when a file cannot be written.
void write_run(Run& run, const ScanSource& scans, const std::filesystem::path& dir);

/// The scans of a run folder, read from its .bin files.
class DiskScans final : public ScanSource {
 public:
  DiskScans(const Run& run, std::filesystem::path dir) : run_(run), dir_(std::move(dir)) {}
  [[nodiscard]] Scan2D laser(std::size_t index) const override;
  [[nodiscard]] PointCloud cloud(std::size_t index) const override;

 private:
  const Run& run_;
  std::filesystem::path dir_;
};

/// TUM trajectories (`t x y z qx qy qz qw`, '#' comments), as evo reads them.
std::vector<StampedPose> read_tum(const std::filesystem::path& path);
void write_tum(const std::vector<StampedPose>& poses, const std::filesystem::path& path);

/// The pose at `stamp_s` interpolated between the two nearest samples of
/// `trajectory` (sorted by time); nothing when outside its time span.
std::optional<Pose3> interpolate(const std::vector<StampedPose>& trajectory, double stamp_s);

}  // namespace incline::eval
