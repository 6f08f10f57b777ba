#include "incline/eval/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "incline/core/beam_pattern.hpp"
#include "incline/core/random.hpp"
#ifdef INCLINE_HAVE_EMBREE
#include "incline/raycast/mesh_caster.hpp"
#endif

namespace incline::eval {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
/// Where the body is checked against walls: above the highest step the
/// wheels climb between two truth steps (on_ground's 0.5 m).
constexpr double kBodyHeight_m = 0.6;

}  // namespace

struct Simulation::Impl {
#ifdef INCLINE_HAVE_EMBREE
  explicit Impl(const TriangleMesh& world) : caster(world) {}
  raycast::MeshCaster caster;
#else
  explicit Impl(const TriangleMesh&) {
    throw std::runtime_error("the simulator needs the Embree backend (INCLINE_WITH_EMBREE)");
  }
#endif
  SimulationParams params;
  BeamPattern laser_pattern{beam_pattern("hokuyo-ut")};
  BeamPattern lidar_pattern;  ///< SimulationParams::lidar_pattern, set by the constructor

  /// The range to the first surface along `dir` (unit) from `origin`
  /// within `max_range`, or nothing.
  [[nodiscard]] std::optional<double> first_hit(const Eigen::Vector3d& origin,
                                                const Eigen::Vector3d& dir,
                                                double max_range) const {
#ifdef INCLINE_HAVE_EMBREE
    const Ray ray{origin.cast<float>(), dir.cast<float>(), static_cast<float>(max_range)};
    RayResult r;
    caster.cast({&ray, 1}, {&r, 1});
    if (r.status == RayStatus::kHit) return static_cast<double>(r.range_m);
#else
    (void)origin, (void)dir, (void)max_range;
#endif
    return std::nullopt;
  }

  /// The ground height under (x, y), searched downward from `from_z`.
  [[nodiscard]] std::optional<double> ground(double x, double y, double from_z) const {
    const auto range = first_hit({x, y, from_z}, -Eigen::Vector3d::UnitZ(), 200.0);
    if (!range) return std::nullopt;
    return from_z - *range;
  }

  /// Whether the straight segment from `a` to `b` meets a surface.
  [[nodiscard]] bool blocked(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
    const double length = (b - a).norm();
    return length > 0.0 && first_hit(a, (b - a) / length, length).has_value();
  }

  /// The pose of a robot at (x, y, yaw) standing on the surface near z_hint.
  /// Throws std::invalid_argument saying that `what` leaves the world.
  [[nodiscard]] Pose3 on_ground(double x, double y, double yaw, double z_hint,
                                const std::string& what = "the route") const {
    const double from = z_hint + 0.5;  // climbs steps of up to 0.5 m between calls
    const auto centre = ground(x, y, from);
    if (!centre) {
      throw std::invalid_argument(what + " leaves the world at (" + std::to_string(x) + ", " +
                                  std::to_string(y) + ")");
    }
    const double c = std::cos(yaw);
    const double s = std::sin(yaw);
    const double l = params.wheel_half_length_m;
    const double w = params.wheel_half_width_m;
    const auto at = [&](double fwd, double left) {
      return ground(x + fwd * c - left * s, y + fwd * s + left * c, from).value_or(*centre);
    };
    const double fl = at(l, w), fr = at(l, -w), bl = at(-l, w), br = at(-l, -w);
    const double pitch = -std::atan2(0.5 * (fl + fr) - 0.5 * (bl + br), 2.0 * l);
    const double roll = std::atan2(0.5 * (fl + bl) - 0.5 * (fr + br), 2.0 * w);
    return Pose3::from_xyz_rpy(x, y, *centre, roll, pitch, yaw);
  }

  /// Ranges along `dirs` from `sensor` on the mesh, +inf beyond max range.
  [[nodiscard]] std::vector<float> cast(const Pose3& sensor,
                                        const std::vector<Eigen::Vector3f>& dirs,
                                        float max_range) const {
    std::vector<float> ranges(dirs.size(), kInf);
#ifdef INCLINE_HAVE_EMBREE
    SensorFrame frame;
    frame.rotation = sensor.rotation().toRotationMatrix().cast<float>();
    frame.position = sensor.translation().cast<float>();
    caster.cast_beams({&frame, 1}, dirs, max_range,
                      [&](std::size_t, std::size_t first, std::span<const RayResult> rs) {
                        for (std::size_t b = 0; b < rs.size(); ++b) {
                          if (rs[b].status == RayStatus::kHit) ranges[first + b] = rs[b].range_m;
                        }
                      });
#else
    (void)sensor, (void)max_range;
#endif
    return ranges;
  }
};

Simulation::~Simulation() = default;

Simulation::Simulation(const TriangleMesh& world, const std::vector<Eigen::Vector2d>& route,
                       const Eigen::Vector3d& start, const SimulationParams& params)
    : impl_(std::make_unique<Impl>(world)) {
  impl_->params = params;
  impl_->lidar_pattern = beam_pattern(params.lidar_pattern);
  if (impl_->lidar_pattern.rings < 2) {
    throw std::invalid_argument("lidar pattern '" + params.lidar_pattern +
                                "' is a planar scanner, not a 3D lidar");
  }
  const SimulationParams& p = params;
  if (route.empty()) throw std::invalid_argument("the route has no waypoints");
  if (!(p.speed_mps > 0.0) || !(p.step_s > 0.0)) {
    throw std::invalid_argument("speed and step must be > 0");
  }
  run_.world = "simulated";
  if (p.laser) {
    SensorSpec s;
    s.name = kSimulatedLaser;
    s.type = SourceParams::Type::kLaser;
    s.pattern = "hokuyo-ut";
    s.rate_hz = p.laser_rate_hz;
    s.base_to_sensor = p.laser_mount;
    s.beams = impl_->laser_pattern.directions.size();
    s.angle_min_rad = -0.75 * 3.14159265358979323846;
    s.angle_increment_rad = 1.5 * 3.14159265358979323846 / static_cast<double>(s.beams - 1);
    s.range_min_m = 0.1F;
    s.range_max_m = p.laser_max_range_m;
    run_.sensors.push_back(s);
  }
  if (p.lidar) {
    SensorSpec s;
    s.name = kSimulatedLidar;
    s.type = SourceParams::Type::kPointCloud;
    s.pattern = p.lidar_pattern;
    s.rate_hz = p.lidar_rate_hz;
    s.base_to_sensor = p.lidar_mount;
    run_.sensors.push_back(s);
  }
  // The odometry's drift, drawn once.
  Rng drift_rng(p.seed, 0xD1F7ULL);
  drift_ = {p.odometry_distance_error * drift_rng.normal(),
            p.odometry_rotation_error * drift_rng.normal(),
            p.odometry_heading_drift_rad_per_m * drift_rng.normal()};
  Rng imu_rng(p.seed, 0x1A0ULL);

  std::vector<Kidnap> kidnaps = p.kidnaps;
  for (const Kidnap& kidnap : kidnaps) {
    if (!std::isfinite(kidnap.stamp_s) || !std::isfinite(kidnap.dx_m) ||
        !std::isfinite(kidnap.dy_m) || !std::isfinite(kidnap.dyaw_rad)) {
      throw std::invalid_argument("kidnap: time and move must be finite");
    }
  }
  std::stable_sort(kidnaps.begin(), kidnaps.end(),
                   [](const Kidnap& a, const Kidnap& b) { return a.stamp_s < b.stamp_s; });
  std::size_t next_kidnap = 0;

  double x = start.x(), y = start.y(), yaw = start.z();
  Pose3 truth = impl_->on_ground(x, y, yaw, 50.0);
  double ox = 0.0, oy = 0.0, oyaw = 0.0;  // odometry, planar
  const auto every = [&](double rate) {
    return std::max<long>(1, std::lround(1.0 / (rate * p.step_s)));
  };
  const long odom_every = every(p.odometry_rate_hz);
  const long imu_every = every(p.imu_rate_hz);
  const long laser_every = every(p.laser_rate_hz);
  const long lidar_every = every(p.lidar_rate_hz);
  std::size_t next = 0;
  for (long k = 0;; ++k) {
    const double t = static_cast<double>(k) * p.step_s;
    if (t > p.max_duration_s) throw std::invalid_argument("the route does not end in time");
    while (next_kidnap < kidnaps.size() && kidnaps[next_kidnap].stamp_s <= t) {
      const Kidnap& kidnap = kidnaps[next_kidnap++];
      x += kidnap.dx_m;
      y += kidnap.dy_m;
      yaw = wrap_angle(yaw + kidnap.dyaw_rad);
      // Carried: it may be set down on ground up to 1.5 m above where it was.
      truth = impl_->on_ground(x, y, yaw, truth.z() + 1.0,
                               "the kidnap at " + std::to_string(kidnap.stamp_s) + " s");
    }
    run_.ground_truth.push_back({t, truth});
    if (k % odom_every == 0) {
      run_.odometry.push_back({t, Pose3::from_xyz_rpy(ox, oy, 0, 0, 0, oyaw)});
    }
    if (k % imu_every == 0) {
      const Rpy r = truth.rpy();
      run_.imu.push_back({t, r.roll_rad + p.imu_noise_rad * imu_rng.normal(),
                          r.pitch_rad + p.imu_noise_rad * imu_rng.normal()});
    }
    if (p.lidar && k % lidar_every == 0) {
      run_.scans.push_back({t, run_.sensors.size() - 1, ""});
    }
    if (p.laser && k % laser_every == laser_every / 2) run_.scans.push_back({t, 0, ""});
    if (next == route.size()) break;
    // Steer to the next waypoint: turn in place when far off heading.
    const Eigen::Vector2d to = route[next] - Eigen::Vector2d(x, y);
    if (to.norm() < p.waypoint_tolerance_m) {
      ++next;
      continue;
    }
    const double err = wrap_angle(std::atan2(to.y(), to.x()) - yaw);
    const double w = std::clamp(2.0 * err, -p.max_turn_rate_rad_s, p.max_turn_rate_rad_s);
    const double v = std::abs(err) > 0.5 ? 0.0 : p.speed_mps * std::cos(err);
    const double pitch = truth.rpy().pitch_rad;
    const double dx = v * p.step_s;  // over the ground, along the heading
    x += dx * std::cos(yaw);
    y += dx * std::sin(yaw);
    yaw = wrap_angle(yaw + w * p.step_s);
    const double z_prev = truth.z();
    const Eigen::Vector3d body_prev = truth.translation() + Eigen::Vector3d(0, 0, kBodyHeight_m);
    truth = impl_->on_ground(x, y, yaw, z_prev);
    // The body does not pass through walls: the ground search alone would
    // carry the robot through a thin one (onto whatever lies under it).
    if (impl_->blocked(body_prev, truth.translation() + Eigen::Vector3d(0, 0, kBodyHeight_m))) {
      std::ostringstream what;
      what << std::fixed << std::setprecision(2) << "the route runs into something solid at (" << x
           << ", " << y << "), " << kBodyHeight_m
           << " m above the ground, on its way to the waypoint (" << route[next].x() << ", "
           << route[next].y() << ")";
      throw std::invalid_argument(what.str());
    }
    // Wheels travel along the surface; the odometry drifts.
    const double ds = std::hypot(dx, truth.z() - z_prev) * (1.0 + drift_.x());
    const double dyaw = w * p.step_s * (1.0 + drift_.y()) + drift_.z() * ds;
    (void)pitch;
    ox += ds * std::cos(oyaw + 0.5 * dyaw);
    oy += ds * std::sin(oyaw + 0.5 * dyaw);
    oyaw = wrap_angle(oyaw + dyaw);
  }
}

const Pose3& Simulation::truth_at(double stamp_s) const {
  // Scans are taken on the integration steps, so the truth is a sample.
  const auto k = static_cast<std::size_t>(std::lround(stamp_s / impl_->params.step_s));
  return run_.ground_truth.at(k).pose;
}

Scan2D Simulation::laser(std::size_t index) const {
  const ScanRecord& r = run_.scans.at(index);
  const SensorSpec& s = run_.sensors.at(r.sensor);
  const SimulationParams& p = impl_->params;
  const Pose3& truth = truth_at(r.stamp_s);
  Scan2D scan = empty_scan(s, r.stamp_s);
  scan.ranges_m =
      impl_->cast(truth * s.base_to_sensor, impl_->laser_pattern.directions, s.range_max_m);
  Rng rng(p.seed, (0x5ULL << 56U) ^ index);
  for (float& range : scan.ranges_m) {
    const double noise = p.laser_noise_m * rng.normal();
    if (rng.uniform() < p.dropout) {
      range = std::numeric_limits<float>::quiet_NaN();
    } else if (std::isfinite(range)) {
      range = std::max(0.0F, range + static_cast<float>(noise));
    }
  }
  return scan;
}

PointCloud Simulation::cloud(std::size_t index) const {
  const ScanRecord& r = run_.scans.at(index);
  const SensorSpec& s = run_.sensors.at(r.sensor);
  const SimulationParams& p = impl_->params;
  const Pose3& truth = truth_at(r.stamp_s);
  const std::vector<Eigen::Vector3f>& dirs = impl_->lidar_pattern.directions;
  const std::vector<float> ranges =
      impl_->cast(truth * s.base_to_sensor, dirs,
                  std::min(p.lidar_max_range_m, impl_->lidar_pattern.max_range_m));
  PointCloud cloud;
  cloud.stamp_s = r.stamp_s;
  cloud.sensor = s.name;
  cloud.points.reserve(dirs.size());
  Rng rng(p.seed, (0x6ULL << 56U) ^ index);
  for (std::size_t b = 0; b < dirs.size(); ++b) {
    const double noise = p.lidar_noise_m * rng.normal();
    if (rng.uniform() < p.dropout || !std::isfinite(ranges[b])) continue;
    cloud.points.push_back(dirs[b] * std::max(0.0F, ranges[b] + static_cast<float>(noise)));
  }
  return cloud;
}

std::vector<Eigen::Vector2d> read_route(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw RunError(path, "file not found or unreadable");
  std::vector<Eigen::Vector2d> out;
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    if (out.empty() && std::isalpha(static_cast<unsigned char>(line[0])) != 0) continue;  // header
    std::istringstream cells(line);
    double x = 0, y = 0;
    char comma = 0;
    if (!(cells >> x >> comma >> y) || comma != ',' || !std::isfinite(x) || !std::isfinite(y)) {
      throw RunError(path, n, "expected 'x,y' in metres, got '" + line + "'");
    }
    std::string rest;
    if (cells >> rest) throw RunError(path, n, "expected 'x,y', got extra '" + rest + "'");
    out.emplace_back(x, y);
  }
  if (out.empty()) throw RunError(path, "the route has no waypoints");
  return out;
}

}  // namespace incline::eval
