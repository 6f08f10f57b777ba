#include "incline/eval/run.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <yaml-cpp/yaml.h>

namespace incline::eval {
namespace {

namespace fs = std::filesystem;

/// Splits `line` at `sep` (any run of spaces when sep is ' ').
std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  if (sep == ' ') {
    std::istringstream in(line);
    std::string tok;
    while (in >> tok) out.push_back(tok);
    return out;
  }
  std::string cur;
  for (const char c : line) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

double parse_number(const std::string& s, const fs::path& file, std::size_t line,
                    const std::string& what) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  while (used < s.size() && (s[used] == ' ' || s[used] == '\t')) ++used;
  if (used == 0 || used != s.size()) {
    throw RunError(file, line, what + " '" + s + "' is not a number");
  }
  return v;
}

/// Reads the rows of a text table: '#' comments and blank lines skipped, a
/// first row that is not numeric taken as the header.
template <class Row>
void read_rows(const fs::path& path, char sep, std::size_t columns, const Row& row) {
  std::ifstream in(path);
  if (!in) throw RunError(path, "file not found or unreadable");
  std::string line;
  std::size_t n = 0;
  bool first = true;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#' || line == "\r") continue;
    const std::vector<std::string> cells = split(line, sep);
    if (first) {
      first = false;
      if (!cells.empty() && !cells[0].empty() &&
          (std::isalpha(static_cast<unsigned char>(cells[0][0])) != 0)) {
        continue;  // a header
      }
    }
    if (cells.size() != columns) {
      throw RunError(path, n,
                     "expected " + std::to_string(columns) + " columns, found " +
                         std::to_string(cells.size()));
    }
    row(cells, n);
  }
}

Pose3 pose_from_cells(const std::vector<std::string>& c, std::size_t first, const fs::path& file,
                      std::size_t line) {
  double v[7];
  for (int i = 0; i < 7; ++i) {
    v[i] = parse_number(c[first + static_cast<std::size_t>(i)], file, line, "value");
  }
  const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
  if (!(std::abs(q.norm() - 1.0) < 1e-3)) {
    throw RunError(file, line, "quaternion is not unit length");
  }
  return {Eigen::Vector3d(v[0], v[1], v[2]), q};
}

void check_increasing(double t, double& last, const fs::path& file, std::size_t line) {
  if (!std::isfinite(t)) throw RunError(file, line, "time is not finite");
  if (!(t > last)) throw RunError(file, line, "time does not increase");
  last = t;
}

double yaml_number(const YAML::Node& n, const std::string& key, const fs::path& file) {
  if (!n[key]) throw RunError(file, "missing key '" + key + "'");
  try {
    const double v = n[key].as<double>();
    if (!std::isfinite(v)) throw RunError(file, "key '" + key + "' must be finite");
    return v;
  } catch (const YAML::Exception&) {
    throw RunError(file, "key '" + key + "' must be a number");
  }
}

std::string yaml_text(const YAML::Node& n, const std::string& key, const fs::path& file) {
  if (!n[key]) throw RunError(file, "missing key '" + key + "'");
  if (!n[key].IsScalar())
    throw RunError(file, "key '" + key + "' must be text, not a list or a map");
  return n[key].Scalar();
}

Pose3 yaml_pose(const YAML::Node& n, const std::string& key, const fs::path& file) {
  if (!n[key] || !n[key].IsMap()) throw RunError(file, "missing key '" + key + "'");
  const YAML::Node p = n[key];
  for (const auto& kv : p) {
    if (!kv.first.IsScalar())
      throw RunError(file, "key '" + key + "' has a key that is not a name");
    const auto k = kv.first.as<std::string>();
    if (k != "x" && k != "y" && k != "z" && k != "roll" && k != "pitch" && k != "yaw") {
      throw RunError(file, "unknown key '" + key + "." + k + "'");
    }
  }
  const auto get = [&](const char* k) { return p[k] ? yaml_number(p, k, file) : 0.0; };
  return Pose3::from_xyz_rpy(get("x"), get("y"), get("z"), get("roll"), get("pitch"), get("yaw"));
}

void emit_pose(YAML::Emitter& out, const Pose3& p) {
  const Rpy r = p.rpy();
  out << YAML::Flow << YAML::BeginMap << YAML::Key << "x" << YAML::Value << p.x() << YAML::Key
      << "y" << YAML::Value << p.y() << YAML::Key << "z" << YAML::Value << p.z() << YAML::Key
      << "roll" << YAML::Value << r.roll_rad << YAML::Key << "pitch" << YAML::Value << r.pitch_rad
      << YAML::Key << "yaw" << YAML::Value << r.yaw_rad << YAML::EndMap;
}

std::vector<float> read_floats(const fs::path& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw RunError(path, "file not found or unreadable");
  const auto bytes = static_cast<std::size_t>(in.tellg());
  if (bytes % sizeof(float) != 0) throw RunError(path, "size is not a whole number of float32");
  std::vector<float> v(bytes / sizeof(float));
  in.seekg(0);
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(bytes));
  if (!in) throw RunError(path, "read failed");
  return v;
}

void write_floats(const fs::path& path, const std::vector<float>& v) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(v.data()),
            static_cast<std::streamsize>(v.size() * sizeof(float)));
  if (!out) throw RunError(path, "cannot write");
}

std::ofstream open_out(const fs::path& path) {
  std::ofstream out(path);
  if (!out) throw RunError(path, "cannot open for writing");
  out.precision(9);
  out << std::fixed;
  return out;
}

}  // namespace

Scan2D empty_scan(const SensorSpec& sensor, double stamp_s) {
  Scan2D scan;
  scan.stamp_s = stamp_s;
  scan.sensor = sensor.name;
  scan.angle_min_rad = sensor.angle_min_rad;
  scan.angle_increment_rad = sensor.angle_increment_rad;
  scan.range_min_m = sensor.range_min_m;
  scan.range_max_m = sensor.range_max_m;
  return scan;
}

double Run::duration_s() const {
  if (odometry.size() < 2) return 0.0;
  return odometry.back().stamp_s - odometry.front().stamp_s;
}

std::vector<StampedPose> read_tum(const fs::path& path) {
  std::vector<StampedPose> out;
  double last = -std::numeric_limits<double>::infinity();
  read_rows(path, ' ', 8, [&](const std::vector<std::string>& c, std::size_t line) {
    const double t = parse_number(c[0], path, line, "time");
    check_increasing(t, last, path, line);
    out.push_back({t, pose_from_cells(c, 1, path, line)});
  });
  return out;
}

void write_tum(const std::vector<StampedPose>& poses, const fs::path& path) {
  std::ofstream out = open_out(path);
  out << "# t x y z qx qy qz qw\n";
  for (const StampedPose& p : poses) {
    const Eigen::Quaterniond& q = p.pose.rotation();
    out << p.stamp_s << ' ' << p.pose.x() << ' ' << p.pose.y() << ' ' << p.pose.z() << ' ' << q.x()
        << ' ' << q.y() << ' ' << q.z() << ' ' << q.w() << '\n';
  }
  if (!out) throw RunError(path, "write failed");
}

std::optional<Pose3> interpolate(const std::vector<StampedPose>& traj, double t) {
  if (traj.empty() || t < traj.front().stamp_s || t > traj.back().stamp_s) return std::nullopt;
  const auto hi = std::lower_bound(traj.begin(), traj.end(), t,
                                   [](const StampedPose& p, double s) { return p.stamp_s < s; });
  if (hi == traj.begin()) return hi->pose;
  const auto lo = hi - 1;
  const double s = (t - lo->stamp_s) / (hi->stamp_s - lo->stamp_s);
  return lo->pose.interpolate(hi->pose, s);
}

Run read_run(const fs::path& dir) {
  const fs::path yaml_path = dir / "run.yaml";
  YAML::Node root;
  try {
    root = YAML::LoadFile(yaml_path.string());
  } catch (const YAML::BadFile&) {
    throw RunError(yaml_path, "file not found or unreadable");
  } catch (const YAML::Exception& e) {
    throw RunError(yaml_path, std::string("invalid YAML: ") + e.what());
  }
  if (!root.IsMap()) throw RunError(yaml_path, "not a map of key: value");
  static const std::vector<std::string> kKeys{"format",   "world", "units",        "sensors",
                                              "odometry", "imu",   "ground_truth", "scans"};
  for (const auto& kv : root) {
    if (!kv.first.IsScalar())
      throw RunError(yaml_path, "a key that is not a name (a list or a map)");
    const auto k = kv.first.as<std::string>();
    if (std::find(kKeys.begin(), kKeys.end(), k) == kKeys.end()) {
      throw RunError(yaml_path, "unknown key '" + k + "'");
    }
  }
  if (yaml_text(root, "format", yaml_path) != "incline-run/1") {
    throw RunError(yaml_path, "key 'format' must be 'incline-run/1'");
  }
  Run run;
  run.world = root["world"] ? yaml_text(root, "world", yaml_path) : "";
  if (!root["sensors"] || !root["sensors"].IsSequence() || root["sensors"].size() == 0) {
    throw RunError(yaml_path, "key 'sensors' must list at least one sensor");
  }
  std::size_t index = 0;
  for (const auto& s : root["sensors"]) {
    // A cut or mangled file can leave an entry that is a word or a list:
    // yaml-cpp would throw its own error, naming no file (the run-folder
    // fuzz target found it).
    if (!s.IsMap()) {
      throw RunError(yaml_path, "key 'sensors': entry " + std::to_string(index) +
                                    " must be a map of the sensor's keys");
    }
    ++index;
    SensorSpec spec;
    spec.name = yaml_text(s, "name", yaml_path);
    const std::string type = yaml_text(s, "type", yaml_path);
    if (type == "laser") {
      spec.type = SourceParams::Type::kLaser;
      spec.angle_min_rad = yaml_number(s, "angle_min", yaml_path);
      spec.angle_increment_rad = yaml_number(s, "angle_increment", yaml_path);
      const double beams = yaml_number(s, "beams", yaml_path);
      if (!(beams >= 1 && beams <= 1e6) || beams != std::floor(beams)) {
        throw RunError(yaml_path, "sensor '" + spec.name + "': 'beams' must be a count >= 1");
      }
      spec.beams = static_cast<std::size_t>(beams);
      spec.range_min_m = static_cast<float>(yaml_number(s, "range_min", yaml_path));
      spec.range_max_m = static_cast<float>(yaml_number(s, "range_max", yaml_path));
    } else if (type == "pointcloud") {
      spec.type = SourceParams::Type::kPointCloud;
    } else {
      throw RunError(yaml_path, "sensor '" + spec.name + "': type must be laser or pointcloud");
    }
    spec.pattern = s["pattern"] ? yaml_text(s, "pattern", yaml_path) : "";
    spec.rate_hz = yaml_number(s, "rate_hz", yaml_path);
    spec.base_to_sensor = yaml_pose(s, "extrinsic", yaml_path);
    for (const SensorSpec& other : run.sensors) {
      if (other.name == spec.name) throw RunError(yaml_path, "sensor '" + spec.name + "' twice");
    }
    run.sensors.push_back(spec);
  }
  const fs::path odom = dir / yaml_text(root, "odometry", yaml_path);
  double last = -std::numeric_limits<double>::infinity();
  read_rows(odom, ',', 8, [&](const std::vector<std::string>& c, std::size_t line) {
    const double t = parse_number(c[0], odom, line, "time");
    check_increasing(t, last, odom, line);
    run.odometry.push_back({t, pose_from_cells(c, 1, odom, line)});
  });
  if (run.odometry.empty()) throw RunError(odom, "no odometry rows");
  if (root["imu"]) {
    const fs::path imu = dir / yaml_text(root, "imu", yaml_path);
    last = -std::numeric_limits<double>::infinity();
    read_rows(imu, ',', 3, [&](const std::vector<std::string>& c, std::size_t line) {
      const double t = parse_number(c[0], imu, line, "time");
      check_increasing(t, last, imu, line);
      run.imu.push_back(
          {t, parse_number(c[1], imu, line, "roll"), parse_number(c[2], imu, line, "pitch")});
    });
  }
  if (root["ground_truth"]) {
    run.ground_truth = read_tum(dir / yaml_text(root, "ground_truth", yaml_path));
  }
  const fs::path scans = dir / yaml_text(root, "scans", yaml_path);
  last = -std::numeric_limits<double>::infinity();
  read_rows(scans, ',', 3, [&](const std::vector<std::string>& c, std::size_t line) {
    ScanRecord r;
    r.stamp_s = parse_number(c[0], scans, line, "time");
    if (!std::isfinite(r.stamp_s)) throw RunError(scans, line, "time is not finite");
    if (r.stamp_s < last) throw RunError(scans, line, "scans are not in time order");
    last = r.stamp_s;
    const auto it = std::find_if(run.sensors.begin(), run.sensors.end(),
                                 [&](const SensorSpec& s) { return s.name == c[1]; });
    if (it == run.sensors.end()) {
      throw RunError(scans, line, "unknown sensor '" + c[1] + "' (not in run.yaml)");
    }
    r.sensor = static_cast<std::size_t>(it - run.sensors.begin());
    r.file = c[2];
    run.scans.push_back(r);
  });
  return run;
}

Scan2D DiskScans::laser(std::size_t index) const {
  const ScanRecord& r = run_.scans.at(index);
  const SensorSpec& s = run_.sensors.at(r.sensor);
  const fs::path path = dir_ / r.file;
  Scan2D scan = empty_scan(s, r.stamp_s);
  scan.ranges_m = read_floats(path);
  if (scan.ranges_m.size() != s.beams) {
    throw RunError(path, "holds " + std::to_string(scan.ranges_m.size()) +
                             " ranges, run.yaml says " + std::to_string(s.beams) + " beams");
  }
  return scan;
}

PointCloud DiskScans::cloud(std::size_t index) const {
  const ScanRecord& r = run_.scans.at(index);
  const fs::path path = dir_ / r.file;
  const std::vector<float> v = read_floats(path);
  if (v.size() % 4 != 0) throw RunError(path, "size is not a whole number of x,y,z,i points");
  PointCloud cloud;
  cloud.stamp_s = r.stamp_s;
  cloud.sensor = run_.sensors.at(r.sensor).name;
  cloud.points.reserve(v.size() / 4);
  for (std::size_t i = 0; i < v.size(); i += 4) cloud.points.emplace_back(v[i], v[i + 1], v[i + 2]);
  return cloud;
}

void write_run(Run& run, const ScanSource& scans, const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw RunError(dir, "cannot create the folder: " + ec.message());
  YAML::Emitter y;
  y.SetDoublePrecision(12);
  y << YAML::BeginMap << YAML::Key << "format" << YAML::Value << "incline-run/1";
  y << YAML::Key << "world" << YAML::Value << run.world;
  y << YAML::Key << "units" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "time"
    << YAML::Value << "s" << YAML::Key << "length" << YAML::Value << "m" << YAML::Key << "angle"
    << YAML::Value << "rad" << YAML::EndMap;
  y << YAML::Key << "sensors" << YAML::Value << YAML::BeginSeq;
  for (const SensorSpec& s : run.sensors) {
    y << YAML::BeginMap << YAML::Key << "name" << YAML::Value << s.name;
    y << YAML::Key << "type" << YAML::Value
      << (s.type == SourceParams::Type::kLaser ? "laser" : "pointcloud");
    y << YAML::Key << "pattern" << YAML::Value << s.pattern;
    y << YAML::Key << "rate_hz" << YAML::Value << s.rate_hz;
    y << YAML::Key << "extrinsic" << YAML::Value;
    emit_pose(y, s.base_to_sensor);
    if (s.type == SourceParams::Type::kLaser) {
      y << YAML::Key << "angle_min" << YAML::Value << s.angle_min_rad;
      y << YAML::Key << "angle_increment" << YAML::Value << s.angle_increment_rad;
      y << YAML::Key << "beams" << YAML::Value << s.beams;
      y << YAML::Key << "range_min" << YAML::Value << s.range_min_m;
      y << YAML::Key << "range_max" << YAML::Value << s.range_max_m;
    }
    y << YAML::EndMap;
  }
  y << YAML::EndSeq;
  y << YAML::Key << "odometry" << YAML::Value << "odometry.csv";
  if (!run.imu.empty()) y << YAML::Key << "imu" << YAML::Value << "imu.csv";
  if (!run.ground_truth.empty()) {
    y << YAML::Key << "ground_truth" << YAML::Value << "ground_truth.tum";
  }
  y << YAML::Key << "scans" << YAML::Value << "scans.csv" << YAML::EndMap;
  {
    std::ofstream out = open_out(dir / "run.yaml");
    out << y.c_str() << "\n";
  }
  {
    std::ofstream out = open_out(dir / "odometry.csv");
    out << "t,x,y,z,qx,qy,qz,qw\n";
    for (const Odometry& o : run.odometry) {
      const Eigen::Quaterniond& q = o.odom_to_base.rotation();
      out << o.stamp_s << ',' << o.odom_to_base.x() << ',' << o.odom_to_base.y() << ','
          << o.odom_to_base.z() << ',' << q.x() << ',' << q.y() << ',' << q.z() << ',' << q.w()
          << '\n';
    }
    if (!out) throw RunError(dir / "odometry.csv", "write failed");
  }
  if (!run.imu.empty()) {
    std::ofstream out = open_out(dir / "imu.csv");
    out << "t,roll,pitch\n";
    for (const Inclination& i : run.imu) {
      out << i.stamp_s << ',' << i.roll_rad << ',' << i.pitch_rad << '\n';
    }
  }
  if (!run.ground_truth.empty()) write_tum(run.ground_truth, dir / "ground_truth.tum");
  for (const SensorSpec& s : run.sensors) fs::create_directories(dir / "scans" / s.name, ec);
  std::ofstream list = open_out(dir / "scans.csv");
  list << "t,sensor,file\n";
  for (std::size_t i = 0; i < run.scans.size(); ++i) {
    ScanRecord& r = run.scans[i];
    const SensorSpec& s = run.sensors.at(r.sensor);
    char name[32];
    std::snprintf(name, sizeof name, "%06zu.bin", i);
    r.file = "scans/" + s.name + "/" + name;
    std::vector<float> data;
    if (s.type == SourceParams::Type::kLaser) {
      data = scans.laser(i).ranges_m;
    } else {
      for (const Eigen::Vector3f& p : scans.cloud(i).points) {
        data.insert(data.end(), {p.x(), p.y(), p.z(), 0.0F});
      }
    }
    write_floats(dir / r.file, data);
    list << r.stamp_s << ',' << s.name << ',' << r.file << '\n';
  }
  if (!list) throw RunError(dir / "scans.csv", "write failed");
}

}  // namespace incline::eval
