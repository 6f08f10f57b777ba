// incline.Run, simulate, localize, evaluate, TUM files: the evaluation
// harness from Python. Summaries are the CLI's JSON, as dicts.

#include <map>

#include "convert.hpp"
#include "incline/eval/bag_run.hpp"
#include "incline/eval/evaluate.hpp"
#include "incline/eval/outdoor_world.hpp"
#include "incline/eval/run.hpp"
#include "incline/eval/simulator.hpp"

namespace incline::python {
namespace {

/// A run and where its scans' data comes from: its folder, a simulation,
/// or scans added from Python (kept in memory).
struct RunHandle {
  eval::Run run;
  std::filesystem::path dir;                    ///< the folder it was read from
  std::shared_ptr<const eval::Simulation> sim;  ///< a simulated run's scans
  std::map<std::size_t, Scan2D> lasers;         ///< scans added from Python
  std::map<std::size_t, PointCloud> clouds;
};
using RunPtr = std::shared_ptr<RunHandle>;

/// The scans of a RunHandle, wherever they are.
class HandleScans final : public eval::ScanSource {
 public:
  explicit HandleScans(const RunHandle& h) : h_(h) {
    if (!h.dir.empty()) disk_ = std::make_unique<eval::DiskScans>(h.run, h.dir);
  }
  [[nodiscard]] Scan2D laser(std::size_t i) const override {
    if (auto it = h_.lasers.find(i); it != h_.lasers.end()) return it->second;
    return base().laser(i);
  }
  [[nodiscard]] PointCloud cloud(std::size_t i) const override {
    if (auto it = h_.clouds.find(i); it != h_.clouds.end()) return it->second;
    return base().cloud(i);
  }

 private:
  [[nodiscard]] const eval::ScanSource& base() const {
    if (h_.sim) return *h_.sim;
    if (disk_) return *disk_;
    throw std::logic_error("a scan with no data");  // add_scan stores every scan it adds
  }
  const RunHandle& h_;
  std::unique_ptr<eval::DiskScans> disk_;
};

std::string type_name(SourceParams::Type t) {
  return t == SourceParams::Type::kLaser ? "laser" : "pointcloud";
}

py::dict sensor_dict(const eval::SensorSpec& s) {
  py::dict d;
  d["name"] = s.name;
  d["type"] = type_name(s.type);
  d["pattern"] = s.pattern;
  d["rate_hz"] = s.rate_hz;
  d["base_to_sensor"] = matrix_of(s.base_to_sensor);
  if (s.type == SourceParams::Type::kLaser) {
    d["angle_min"] = s.angle_min_rad;
    d["angle_increment"] = s.angle_increment_rad;
    d["beams"] = s.beams;
    d["range_min"] = s.range_min_m;
    d["range_max"] = s.range_max_m;
  }
  return d;
}

std::size_t sensor_index(const eval::Run& run, const std::string& name) {
  for (std::size_t i = 0; i < run.sensors.size(); ++i) {
    if (run.sensors[i].name == name) return i;
  }
  std::string known;
  for (const eval::SensorSpec& s : run.sensors) known += (known.empty() ? "" : ", ") + s.name;
  bad_argument("sensor", "unknown sensor '" + name +
                             "' (the run has: " + (known.empty() ? "none" : known) + ")");
}

/// Rows t, x, y, z, qx, qy, qz, qw in time order, as poses.
template <class Out>
std::vector<Out> stamped_rows(const py::object& rows, const char* name) {
  const auto a = real_rows(rows, name, 8);
  std::vector<Out> out;
  const double* d = a.data();
  for (py::ssize_t i = 0; i < a.shape(0); ++i) {
    const double* r = d + 8 * i;
    for (int k = 0; k < 8; ++k) {
      if (!std::isfinite(r[k])) bad_argument(name, "row " + std::to_string(i) + " is not finite");
    }
    if (i > 0 && r[0] < r[-8]) {
      bad_argument(name, "row " + std::to_string(i) + " goes back in time");
    }
    const Eigen::Quaterniond q(r[7], r[4], r[5], r[6]);
    if (q.norm() < 1e-9) bad_argument(name, "row " + std::to_string(i) + " has a zero quaternion");
    out.push_back({r[0], Pose3(Eigen::Vector3d(r[1], r[2], r[3]), q)});
  }
  return out;
}

RunPtr read(const py::object& dir) {
  auto h = std::make_shared<RunHandle>();
  h->dir = existing_path(path_string(dir), "path");
  py::gil_scoped_release release;
  h->run = eval::read_run(h->dir);
  return h;
}

void write(const RunHandle& h, const py::object& dir) {
  const std::string out = path_string(dir);
  eval::Run copy = h.run;  // write_run names the files in the copy; `h` still reads its own
  const HandleScans scans(h);
  py::gil_scoped_release release;
  eval::write_run(copy, scans, out);
}

void add_sensor(RunHandle& h, const std::string& name, const std::string& type,
                const py::object& base_to_sensor, double rate_hz, const std::string& pattern,
                double angle_min, double angle_increment, std::size_t beams, double range_min,
                double range_max) {
  if (name.empty()) bad_argument("name", "must not be empty");
  for (const eval::SensorSpec& s : h.run.sensors) {
    if (s.name == name) bad_argument("name", "the run already has a sensor '" + name + "'");
  }
  eval::SensorSpec s;
  s.name = name;
  if (type == "laser") {
    s.type = SourceParams::Type::kLaser;
    if (beams == 0) bad_argument("beams", "a laser needs beams > 0");
    if (!(finite(angle_increment, "angle_increment") != 0.0)) {
      bad_argument("angle_increment", "must not be 0 for a laser");
    }
  } else if (type == "pointcloud") {
    s.type = SourceParams::Type::kPointCloud;
  } else {
    bad_argument("type", "unknown sensor type '" + type + "' (laser, pointcloud)");
  }
  s.pattern = pattern;
  if (!(finite(rate_hz, "rate_hz") > 0.0)) bad_argument("rate_hz", "must be > 0");
  s.rate_hz = rate_hz;
  s.base_to_sensor =
      base_to_sensor.is_none() ? Pose3() : pose_from(base_to_sensor, "base_to_sensor");
  s.angle_min_rad = finite(angle_min, "angle_min");
  s.angle_increment_rad = angle_increment;
  s.beams = beams;
  s.range_min_m = static_cast<float>(finite(range_min, "range_min"));
  s.range_max_m = static_cast<float>(finite(range_max, "range_max"));
  if (!(s.range_max_m > s.range_min_m)) bad_argument("range_max", "must be above range_min");
  h.run.sensors.push_back(s);
}

void add_scan(RunHandle& h, double t, const std::string& sensor, const py::object& data) {
  finite(t, "t");
  const std::size_t si = sensor_index(h.run, sensor);
  if (!h.run.scans.empty() && t < h.run.scans.back().stamp_s) {
    bad_argument("t", "scans must be added in time order (last at " +
                          std::to_string(h.run.scans.back().stamp_s) + " s)");
  }
  const eval::SensorSpec& spec = h.run.sensors[si];
  const std::size_t index = h.run.scans.size();
  if (spec.type == SourceParams::Type::kLaser) {
    const auto r = real_rows(data, "data", 0);
    if (static_cast<std::size_t>(r.size()) != spec.beams) {
      bad_argument("data", std::to_string(r.size()) + " ranges for a laser of " +
                               std::to_string(spec.beams) + " beams");
    }
    Scan2D scan = eval::empty_scan(spec, t);
    scan.ranges_m.assign(r.data(), r.data() + r.size());
    h.lasers[index] = std::move(scan);
  } else {
    PointCloud cloud;
    cloud.stamp_s = t;
    cloud.sensor = spec.name;
    cloud.points = points_copy(data, "data");
    h.clouds[index] = std::move(cloud);
  }
  h.run.scans.push_back({t, si, ""});
}

py::object scan(const RunHandle& h, std::size_t i) {
  if (i >= h.run.scans.size()) {
    throw py::index_error("scan " + std::to_string(i) + " of a run with " +
                          std::to_string(h.run.scans.size()) + " scans");
  }
  // Scans added from Python are read with the GIL held (another thread may
  // be adding more); only reading a file or simulating releases it.
  const bool in_memory = h.lasers.count(i) != 0 || h.clouds.count(i) != 0;
  const HandleScans scans(h);
  auto read = [in_memory](const auto& get) {
    if (in_memory) return get();
    py::gil_scoped_release release;
    return get();
  };
  if (h.run.sensors[h.run.scans[i].sensor].type == SourceParams::Type::kLaser) {
    const Scan2D s = read([&] { return scans.laser(i); });
    return py::array_t<float>(static_cast<py::ssize_t>(s.ranges_m.size()), s.ranges_m.data());
  }
  const PointCloud c = read([&] { return scans.cloud(i); });
  py::array_t<float> out({static_cast<py::ssize_t>(c.points.size()), py::ssize_t{3}});
  std::copy_n(reinterpret_cast<const float*>(c.points.data()), 3 * c.points.size(),
              out.mutable_data());
  return out;
}

/// Route points from an (N, 2) array.
std::vector<Eigen::Vector2d> waypoints_of(const py::object& route) {
  const auto a = real_rows(route, "route", 2);
  std::vector<Eigen::Vector2d> out;
  for (py::ssize_t i = 0; i < a.shape(0); ++i) out.emplace_back(a.at(i, 0), a.at(i, 1));
  if (out.size() < 2) bad_argument("route", "needs at least two waypoints");
  return out;
}

RunPtr simulate(const py::object& world_path, const py::object& route, const std::string& sensors,
                std::uint64_t seed, double speed, const py::object& out) {
  eval::SimulationParams params = eval::simulation_params(sensors, speed, seed);
  const std::string world = path_string(world_path);
  if (world != "builtin" && !eval::parse_outdoor_spec(world)) existing_path(world, "world");
  std::string route_file;
  std::vector<Eigen::Vector2d> points;
  if (py::isinstance<py::str>(route) || py::hasattr(route, "__fspath__")) {
    route_file = path_string(route);
    if (route_file != "builtin" && route_file.rfind("auto:", 0) != 0) {
      existing_path(route_file, "route");
    }
  } else {
    points = waypoints_of(route);
  }
  auto h = std::make_shared<RunHandle>();
  {
    py::gil_scoped_release release;
    const TriangleMesh mesh = eval::load_world(world);
    const eval::Route r = points.empty() ? eval::route_for(route_file, mesh, world, params.seed)
                                         : eval::route_from_points(points, "route");
    eval::allow_time_for(r, params);
    auto sim = std::make_shared<eval::Simulation>(mesh, r.waypoints, r.start, params);
    sim->run().world = world;
    h->run = sim->run();
    h->sim = std::move(sim);
  }
  if (!out.is_none()) write(*h, out);
  return h;
}

/// Wraps a Python progress callable so C++ can call it from its own thread.
std::function<void(double)> progress_of(const py::object& progress) {
  if (progress.is_none()) return {};
  // Copies of the function share one reference, taken and dropped here,
  // with the GIL held.
  auto callable = std::make_shared<py::object>(progress);
  return [callable](double fraction) {
    py::gil_scoped_acquire acquire;
    (*callable)(fraction);
  };
}

py::object localize(const py::object& map, const py::object& run, const std::string& config,
                    const std::string& backend, const std::string& out, double settle,
                    const py::object& progress) {
  eval::LocalizeOptions o;
  o.config = config;
  o.backend = backend;
  o.out = out;
  o.settle_s = finite(settle, "settle");
  if (!config.empty()) existing_path(config, "config");
  const auto report = progress_of(progress);
  nlohmann::json j;
  if (py::isinstance<MapHandle>(map) && py::isinstance<RunHandle>(run)) {
    const MapPtr m = map.cast<MapPtr>();
    const RunPtr r = run.cast<RunPtr>();
    o.map = m->map.source.yaml.empty() ? "<memory>" : m->map.source.yaml.string();
    o.run = r->dir.empty() ? "<memory>" : r->dir.string();
    const HandleScans scans(*r);
    py::gil_scoped_release release;
    j = eval::localize(m->map, r->run, scans, o, report);
  } else {
    if (py::isinstance<MapHandle>(map) || py::isinstance<RunHandle>(run)) {
      bad_argument("map", "give map and run both as objects or both as paths");
    }
    o.map = path_string(map);
    o.run = path_string(run);
    existing_path(o.map, "map");
    existing_path(o.run, "run");
    py::gil_scoped_release release;
    j = eval::localize(o, report);
  }
  return to_python(j);
}

py::object evaluate(eval::EvaluateOptions o, const py::object& route, const py::object& progress) {
  if (py::isinstance<py::str>(route) || py::hasattr(route, "__fspath__")) {
    o.route = path_string(route);
    if (o.route != "builtin" && o.route.rfind("auto:", 0) != 0) existing_path(o.route, "route");
  } else {
    o.waypoints = waypoints_of(route);
    o.route = "<array>";
  }
  if (o.world != "builtin" && !eval::parse_outdoor_spec(o.world)) existing_path(o.world, "world");
  if (o.map != "auto") existing_path(o.map, "map");
  if (!o.config.empty()) existing_path(o.config, "config");
  eval::EvaluateCallbacks callbacks;
  callbacks.progress = progress_of(progress);
  nlohmann::json j;
  {
    py::gil_scoped_release release;
    j = eval::evaluate(o, callbacks);
  }
  return to_python(j);
}

}  // namespace

void bind_runs(py::module_& m) {
  py::class_<RunHandle, RunPtr>(m, "Run", R"doc(
A run in incline's run format: sensors, odometry, IMU, optional ground truth,
and scans (see bench/eval/include/incline/eval/run.hpp). Read one with Run.read,
make one with simulate(), or fill an empty Run() from your robot and write it.
Pose tables are (N, 8) float64 arrays of t, x, y, z, qx, qy, qz, qw.
Do not change a Run from one thread while another writes or replays it.
)doc")
      .def(py::init([] { return std::make_shared<RunHandle>(); }))
      .def_static("read", &read, py::arg("path"), "Reads a run folder (RunError names file:line).")
      .def("write", &write, py::arg("path"), "Writes the run folder, scans included.")
      .def_property(
          "world", [](const RunHandle& h) { return h.run.world; },
          [](RunHandle& h, const std::string& w) { h.run.world = w; })
      .def_property_readonly("sensors",
                             [](const RunHandle& h) {
                               py::list l;
                               for (const eval::SensorSpec& s : h.run.sensors) {
                                 l.append(sensor_dict(s));
                               }
                               return l;
                             })
      .def("add_sensor", &add_sensor, py::arg("name"), py::arg("type"),
           py::arg("base_to_sensor") = py::none(), py::arg("rate_hz") = 10.0,
           py::arg("pattern") = "", py::arg("angle_min") = 0.0, py::arg("angle_increment") = 0.0,
           py::arg("beams") = 0, py::arg("range_min") = 0.0, py::arg("range_max") = 30.0,
           "Adds a sensor: type 'laser' (angle_min, angle_increment, beams, ranges) or "
           "'pointcloud'; base_to_sensor a 4x4 or [x, y, z, qx, qy, qz, qw].")
      .def_property(
          "odometry",
          [](const RunHandle& h) {
            return tum_rows(h.run.odometry,
                            [](const Odometry& o) -> const Pose3& { return o.odom_to_base; });
          },
          [](RunHandle& h, const py::object& rows) {
            std::vector<Odometry> odometry;
            for (const auto& s : stamped_rows<eval::StampedPose>(rows, "odometry")) {
              odometry.push_back({s.stamp_s, s.pose});
            }
            h.run.odometry = std::move(odometry);
          },
          "odom -> base_footprint, (N, 8).")
      .def_property(
          "ground_truth",
          [](const RunHandle& h) {
            return tum_rows(h.run.ground_truth,
                            [](const eval::StampedPose& s) -> const Pose3& { return s.pose; });
          },
          [](RunHandle& h, const py::object& rows) {
            h.run.ground_truth = stamped_rows<eval::StampedPose>(rows, "ground_truth");
          },
          "map -> base_footprint, (N, 8); empty when the run has none.")
      .def_property(
          "imu",
          [](const RunHandle& h) {
            py::array_t<double> out({static_cast<py::ssize_t>(h.run.imu.size()), py::ssize_t{3}});
            auto v = out.mutable_unchecked<2>();
            for (std::size_t i = 0; i < h.run.imu.size(); ++i) {
              const auto r = static_cast<py::ssize_t>(i);
              v(r, 0) = h.run.imu[i].stamp_s;
              v(r, 1) = h.run.imu[i].roll_rad;
              v(r, 2) = h.run.imu[i].pitch_rad;
            }
            return out;
          },
          [](RunHandle& h, const py::object& rows) {
            const auto a = real_rows(rows, "imu", 3);
            std::vector<Inclination> imu;
            const double* d = a.data();
            for (py::ssize_t i = 0; i < a.shape(0); ++i) {
              const double* r = d + 3 * i;
              if (!std::isfinite(r[0]) || !std::isfinite(r[1]) || !std::isfinite(r[2])) {
                bad_argument("imu", "row " + std::to_string(i) + " is not finite");
              }
              if (i > 0 && r[0] < r[-3]) {
                bad_argument("imu", "row " + std::to_string(i) + " goes back in time");
              }
              imu.push_back({r[0], r[1], r[2]});
            }
            h.run.imu = std::move(imu);
          },
          "Roll and pitch of the base: (N, 3) of t, roll, pitch.")
      .def_property_readonly(
          "scan_stamps",
          [](const RunHandle& h) {
            py::array_t<double> out(static_cast<py::ssize_t>(h.run.scans.size()));
            for (std::size_t i = 0; i < h.run.scans.size(); ++i) {
              out.mutable_at(static_cast<py::ssize_t>(i)) = h.run.scans[i].stamp_s;
            }
            return out;
          })
      .def_property_readonly("scan_sensors",
                             [](const RunHandle& h) {
                               std::vector<std::string> names;
                               for (const eval::ScanRecord& r : h.run.scans) {
                                 names.push_back(h.run.sensors[r.sensor].name);
                               }
                               return names;
                             })
      .def("scan", &scan, py::arg("index"),
           "Scan `index`: a laser's ranges (float32, NaN: no reading, inf: no return) or "
           "a point cloud's (N, 3) float32 points in the sensor frame.")
      .def("add_scan", &add_scan, py::arg("t"), py::arg("sensor"), py::arg("data"),
           "Appends a scan (in time order): ranges for a laser, (N, 3) points for a cloud.")
      .def_property_readonly("duration", [](const RunHandle& h) { return h.run.duration_s(); })
      .def("__len__", [](const RunHandle& h) { return h.run.scans.size(); })
      .def("__repr__", [](const RunHandle& h) {
        return "<incline.Run " + std::to_string(h.run.sensors.size()) + " sensors, " +
               std::to_string(h.run.scans.size()) + " scans, " +
               std::to_string(h.run.duration_s()) + " s>";
      });

  py::class_<eval::ros::Bag, std::shared_ptr<eval::ros::Bag>>(m, "Bag", R"doc(
A ROS 2 bag (rosbag2: SQLite3 .db3 or MCAP .mcap), read without ROS: a bag
folder with its metadata.yaml, or one storage file. Bad bags raise
BagError (a ValueError) naming the file.

    bag = incline.Bag("recording/")
    bag.topics            # [{'name': '/scan', 'type': 'sensor_msgs/msg/LaserScan', 'count': 153, ...}]
    bag.info()            # what `incline bag info --json` writes (one pass: counts, duration, TF frames)
    run = bag.to_run()    # an incline.Run: scans, clouds, odometry and IMU chosen as `incline bag convert` does
    incline.localize(map, run, config)
)doc")
      .def(py::init([](const py::object& path) {
             const std::string p = path_string(path);
             py::gil_scoped_release release;
             return std::make_shared<eval::ros::Bag>(eval::ros::Bag::open(p));
           }),
           py::arg("path"))
      .def_property_readonly("path", [](const eval::ros::Bag& b) { return b.path().string(); })
      .def_property_readonly("storage", &eval::ros::Bag::storage_identifier)
      .def_property_readonly("files",
                             [](const eval::ros::Bag& b) {
                               std::vector<std::string> f;
                               for (const auto& p : b.files()) f.push_back(p.string());
                               return f;
                             })
      .def_property_readonly("topics",
                             [](const eval::ros::Bag& b) {
                               py::list out;
                               for (const eval::ros::TopicInfo& t : b.topics()) {
                                 py::dict d;
                                 d["name"] = t.name;
                                 d["type"] = t.type;
                                 d["count"] = t.count;
                                 d["metadata_count"] = t.metadata_count
                                                           ? py::object(py::int_(*t.metadata_count))
                                                           : py::object(py::none());
                                 out.append(d);
                               }
                               return out;
                             })
      .def("info",
           [](const eval::ros::Bag& b) {
             nlohmann::json j;
             {
               py::gil_scoped_release release;
               j = eval::ros::summary_json(b, eval::ros::summarize(b));
             }
             return to_python(j);
           })
      .def(
          "to_run",
          [](const eval::ros::Bag& b, const std::string& base_frame, const std::string& odom_frame,
             const std::string& odom_topic, const std::string& imu_topic,
             const std::map<std::string, std::string>& sources) {
            eval::ros::BagRunOptions o;
            o.base_frame = base_frame;
            o.odom_frame = odom_frame;
            o.odom_topic = odom_topic;
            o.imu_topic = imu_topic;
            for (const auto& [name, topic] : sources) o.sources.emplace_back(name, topic);
            auto h = std::make_shared<RunHandle>();
            {
              py::gil_scoped_release release;
              eval::ros::BagRun br = eval::ros::bag_to_run(b, o);
              h->run = std::move(br.run);
              for (std::size_t i = 0; i < h->run.scans.size(); ++i) {
                if (h->run.sensors[h->run.scans[i].sensor].type == SourceParams::Type::kLaser) {
                  h->lasers[i] = br.scans->laser(i);
                } else {
                  h->clouds[i] = br.scans->cloud(i);
                }
              }
            }
            return h;
          },
          py::arg("base_frame") = "", py::arg("odom_frame") = "", py::arg("odom_topic") = "",
          py::arg("imu_topic") = "", py::arg("sources") = std::map<std::string, std::string>{},
          "The bag as an incline.Run (scans in memory); `sources` maps a sensor name to its "
          "topic (default: every LaserScan and PointCloud2 on the robot). Times start at the "
          "first odometry stamp.")
      .def("__repr__", [](const eval::ros::Bag& b) {
        return "<incline.Bag " + b.path().string() + " (" + b.storage_identifier() + ", " +
               std::to_string(b.topics().size()) + " topics)>";
      });

  m.def("simulate", &simulate, py::arg("world") = "builtin", py::arg("route") = "builtin",
        py::arg("sensors") = "2d,3d", py::arg("seed") = 1, py::arg("speed") = 1.0,
        py::arg("out") = py::none(),
        "Simulates a run as `incline simulate`: world 'builtin' or a mesh file, route "
        "'builtin', a CSV of x,y or an (N, 2) array (the first point is the start). "
        "Scans are made on demand; the run is written to `out` when given.");

  py::class_<eval::EvaluateOptions>(m, "_EvaluateOptions")
      .def(py::init<>())
      .def_readwrite("world", &eval::EvaluateOptions::world)
      .def_readwrite("map", &eval::EvaluateOptions::map)
      .def_readwrite("map_resolution_m", &eval::EvaluateOptions::map_resolution_m)
      .def_readwrite("sensors", &eval::EvaluateOptions::sensors)
      .def_readwrite("backend", &eval::EvaluateOptions::backend)
      .def_readwrite("init_offset", &eval::EvaluateOptions::init_offset)
      .def_readwrite("config", &eval::EvaluateOptions::config)
      .def_readwrite("preset", &eval::EvaluateOptions::preset)
      .def_readwrite("overrides", &eval::EvaluateOptions::overrides)
      .def_readwrite("seed", &eval::EvaluateOptions::seed)
      .def_readwrite("speed_mps", &eval::EvaluateOptions::speed_mps)
      .def_readwrite("imu_noise_rad", &eval::EvaluateOptions::imu_noise_rad)
      .def_readwrite("odometry_error", &eval::EvaluateOptions::odometry_error)
      .def_readwrite("settle_s", &eval::EvaluateOptions::settle_s)
      .def_readwrite("plots", &eval::EvaluateOptions::plots)
      .def_readwrite("report", &eval::EvaluateOptions::report)
      .def_readwrite("start", &eval::EvaluateOptions::start)
      .def_readwrite("global_localization", &eval::EvaluateOptions::global)
      .def("add_kidnap", [](eval::EvaluateOptions& o, const std::string& text) {
        o.kidnaps.push_back(eval::parse_kidnap(text));
      });
  m.def(
      "_check_overrides",
      [](const std::vector<std::string>& overrides, const std::string& sensors,
         const std::string& preset, const std::string& config) {
        // The localizer an evaluation of `sensors` starts from, without
        // simulating: its sources are the simulated sensors'.
        const eval::SimulationParams sp = eval::simulation_params(sensors, 1.0, 1);
        eval::Run run;
        auto add = [&run](const char* name, SourceParams::Type type) {
          eval::SensorSpec s;
          s.name = name;
          s.type = type;
          run.sensors.push_back(s);
        };
        if (sp.laser) add(eval::kSimulatedLaser, SourceParams::Type::kLaser);
        if (sp.lidar) add(eval::kSimulatedLidar, SourceParams::Type::kPointCloud);
        eval::localizer_params_for(run, config, std::nullopt, preset, overrides);
      },
      py::arg("overrides"), py::arg("sensors"), py::arg("preset"), py::arg("config"),
      "Raises ValueError naming the key when `incline evaluate --sensors S --set ...` would.");
  m.def("_evaluate", &evaluate, py::arg("options"), py::arg("route"), py::arg("progress"));
  m.def("_localize", &localize, py::arg("map"), py::arg("run"), py::arg("config"),
        py::arg("backend"), py::arg("out"), py::arg("settle"), py::arg("progress"));

  m.def(
      "read_tum",
      [](const py::object& path) {
        const std::string p = path_string(path);
        existing_path(p, "path");
        return tum_rows(eval::read_tum(p),
                        [](const eval::StampedPose& s) -> const Pose3& { return s.pose; });
      },
      py::arg("path"), "A TUM trajectory as (N, 8): t, x, y, z, qx, qy, qz, qw.");
  m.def(
      "write_tum",
      [](const py::object& path, const py::object& rows) {
        eval::write_tum(stamped_rows<eval::StampedPose>(rows, "trajectory"), path_string(path));
      },
      py::arg("path"), py::arg("trajectory"), "Writes (N, 8) rows as a TUM trajectory.");
}

}  // namespace incline::python
