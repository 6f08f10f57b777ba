// incline.Localizer: the 6-DoF filter driven step by step from Python.

#include <mutex>

#include <octomap/OcTree.h>

#include "convert.hpp"
#include "incline/core/localizer.hpp"
#include "incline/mapping/localizer_config.hpp"
#include "incline/mapping/map_casters.hpp"
#include "incline/mapping/map_localizer.hpp"
#include "incline/raycast/octree_ray_caster.hpp"

namespace incline::python {
namespace {

/// The filter with the caster it corrects through and the map both read.
/// The filter is fed from one thread at a time: calls that release the GIL
/// take `busy` first, so Python threads sharing a localizer queue up.
struct LocalizerHandle {
  MapPtr map;
  std::unique_ptr<mapping::MapLocalizer> running;   ///< the map's caster and the filter
  Localizer* filter{nullptr};                       ///< running->localizer()
  const raycast::OctreeRayCaster* caster{nullptr};  ///< running->caster()
  std::mutex busy;
};

/// `config`: None (defaults), a YAML/JSON text from the Python layer
/// (a dict dumped as JSON, which is YAML), or a path.
LocalizerParams params_from(const py::object& config, bool is_text) {
  if (config.is_none()) return {};
  if (is_text) return mapping::parse_localizer_params(config.cast<std::string>(), "config");
  const std::string path = path_string(config);
  existing_path(path, "config");
  return mapping::load_localizer_params(path);
}

std::unique_ptr<LocalizerHandle> make(const MapPtr& map, const py::object& config, bool is_text,
                                      const py::object& backend, const py::object& threads,
                                      const py::object& seed) {
  if (!map) bad_argument("map", "is None");
  if (!map->map.octree) bad_argument("map", "has no OctoMap (the correction casts against it)");
  LocalizerParams params = params_from(config, is_text);
  if (!backend.is_none()) params.backend = backend.cast<std::string>();
  if (!threads.is_none()) params.threads = threads.cast<int>();
  if (!seed.is_none()) params.seed = seed.cast<std::uint64_t>();
  const auto known = mapping::map_backends();
  if (std::find(known.begin(), known.end(), params.backend) == known.end()) {
    bad_argument("backend", "unknown backend '" + params.backend + "'");
  }
  if (params.sources.empty()) {
    bad_argument("config", "names no correction_sources (the sensors the filter corrects with)");
  }
  params.validate();
  auto h = std::make_unique<LocalizerHandle>();
  h->map = map;
  py::gil_scoped_release release;
  // The Python map owns the Map; the localizer shares it (aliasing pointer).
  h->running = std::make_unique<mapping::MapLocalizer>(
      std::shared_ptr<const mapping::Map>(map, &map->map), std::move(params));
  h->filter = &h->running->localizer();
  h->caster = &h->running->caster();
  return h;
}

py::dict phase(const PhaseTime& t) {
  py::dict d;
  d["count"] = t.count;
  d["total_s"] = t.total_s;
  d["last_s"] = t.last_s;
  d["mean_ms"] = t.mean_ms();
  return d;
}

Pose3 sensor_pose(const py::object& base_to_sensor) {
  return base_to_sensor.is_none() ? Pose3() : pose_from(base_to_sensor, "base_to_sensor");
}

}  // namespace

void bind_localizer(py::module_& m) {
  py::class_<InputResult>(m, "InputResult", "What the localizer did with one input.")
      .def_readonly("accepted", &InputResult::accepted)
      .def_readonly("reason", &InputResult::reason, "why it was rejected or skipped")
      .def_readonly("predicted", &InputResult::predicted)
      .def_readonly("corrected", &InputResult::corrected)
      .def_readonly("reseeded", &InputResult::reseeded)
      .def("__bool__", [](const InputResult& r) { return r.accepted; })
      .def("__repr__", [](const InputResult& r) {
        return std::string("<InputResult ") + (r.accepted ? "accepted" : "rejected") +
               (r.predicted ? " predicted" : "") + (r.corrected ? " corrected" : "") +
               (r.reseeded ? " reseeded" : "") + (r.reason.empty() ? "" : ": " + r.reason) + ">";
      });

  py::class_<LocalizerHandle>(m, "_Localizer")
      .def(py::init(&make), py::arg("map"), py::arg("config"), py::arg("config_is_text"),
           py::arg("backend"), py::arg("threads"), py::arg("seed"))
      .def(
          "reset",
          [](LocalizerHandle& h, const py::object& pose) {
            const Pose3 p = pose_from(pose, "pose");
            const std::lock_guard<std::mutex> lock(h.busy);
            h.filter->reset(p);
          },
          py::arg("pose"))
      .def("reset_global",
           [](LocalizerHandle& h) {
             const std::lock_guard<std::mutex> lock(h.busy);
             h.filter->reset_global();
           })
      .def_property_readonly("recoveries",
                             [](LocalizerHandle& h) {
                               const std::lock_guard<std::mutex> lock(h.busy);
                               return h.filter->recoveries();
                             })
      .def_property_readonly("odometry_scale",
                             [](LocalizerHandle& h) {
                               const std::lock_guard<std::mutex> lock(h.busy);
                               return h.filter->odometry_scale().scale();
                             })
      .def_property_readonly("odometry_heading",
                             [](LocalizerHandle& h) {
                               const std::lock_guard<std::mutex> lock(h.busy);
                               const OdometryHeading& c = h.filter->odometry_heading();
                               return py::make_tuple(c.turn_scale(), c.drift_rad_per_m());
                             })
      .def(
          "add_odometry",
          [](LocalizerHandle& h, double t, const py::object& pose) {
            const Odometry odometry{finite(t, "t"), pose_from(pose, "pose")};
            py::gil_scoped_release release;
            const std::lock_guard<std::mutex> lock(h.busy);
            return h.filter->add_odometry(odometry);
          },
          py::arg("t"), py::arg("pose"))
      .def(
          "add_inclination",
          [](LocalizerHandle& h, double t, double roll, double pitch) {
            const Inclination inclination{finite(t, "t"), finite(roll, "roll"),
                                          finite(pitch, "pitch")};
            const std::lock_guard<std::mutex> lock(h.busy);
            return h.filter->add_inclination(inclination);
          },
          py::arg("t"), py::arg("roll"), py::arg("pitch"))
      .def(
          "add_scan",
          [](LocalizerHandle& h, double t, const std::string& sensor, const py::object& ranges,
             double angle_min, double angle_increment, double range_min, double range_max,
             const py::object& base_to_sensor) {
            Scan2D scan;
            scan.stamp_s = finite(t, "t");
            scan.sensor = sensor;
            scan.angle_min_rad = finite(angle_min, "angle_min");
            scan.angle_increment_rad = finite(angle_increment, "angle_increment");
            scan.range_min_m = static_cast<float>(finite(range_min, "range_min"));
            scan.range_max_m = static_cast<float>(finite(range_max, "range_max"));
            const auto r = real_rows(ranges, "ranges", 0);
            scan.ranges_m.assign(r.data(), r.data() + r.size());
            const Pose3 extrinsic = sensor_pose(base_to_sensor);
            py::gil_scoped_release release;
            const std::lock_guard<std::mutex> lock(h.busy);
            return h.filter->add_scan(scan, extrinsic);
          },
          py::arg("t"), py::arg("sensor"), py::arg("ranges"), py::arg("angle_min"),
          py::arg("angle_increment"), py::arg("range_min"), py::arg("range_max"),
          py::arg("base_to_sensor"))
      .def(
          "add_cloud",
          [](LocalizerHandle& h, double t, const std::string& sensor, const py::object& points,
             const py::object& base_to_sensor) {
            PointCloud cloud;
            cloud.stamp_s = finite(t, "t");
            cloud.sensor = sensor;
            cloud.points = points_copy(points, "points");
            const Pose3 extrinsic = sensor_pose(base_to_sensor);
            py::gil_scoped_release release;
            const std::lock_guard<std::mutex> lock(h.busy);
            return h.filter->add_cloud(cloud, extrinsic);
          },
          py::arg("t"), py::arg("sensor"), py::arg("points"), py::arg("base_to_sensor"))
      .def_property_readonly(
          "modes",
          [](LocalizerHandle& h) {
            std::vector<Mode> all;
            {
              const std::lock_guard<std::mutex> lock(h.busy);
              all = h.filter->modes();
            }
            py::list out;
            for (const Mode& mode : all) {
              py::array_t<double> cov({6, 6});
              auto c = cov.mutable_unchecked<2>();
              for (int r = 0; r < 6; ++r) {
                for (int k = 0; k < 6; ++k) c(r, k) = mode.estimate.covariance(r, k);
              }
              py::dict d;
              d["weight"] = mode.weight;
              d["pose"] = matrix_of(mode.estimate.pose);
              d["covariance"] = cov;
              d["quality"] = mode.estimate.quality;
              d["particles"] = mode.particles;
              out.append(d);
            }
            return out;
          },
          "The hypotheses: clusters of particles, heaviest first, each a dict of weight, "
          "pose (4x4), covariance (6x6), quality and particles.")
      .def("estimate",
           [](LocalizerHandle& h) {
             PoseEstimate e;
             {
               const std::lock_guard<std::mutex> lock(h.busy);
               e = h.filter->estimate();
             }
             py::array_t<double> cov({6, 6});
             auto c = cov.mutable_unchecked<2>();
             for (int r = 0; r < 6; ++r) {
               for (int k = 0; k < 6; ++k) c(r, k) = e.covariance(r, k);
             }
             return py::make_tuple(matrix_of(e.pose), cov, e.quality);
           })
      .def(
          "confident",
          [](LocalizerHandle& h) {
            const std::lock_guard<std::mutex> lock(h.busy);
            return h.filter->estimate().confident;
          },
          "Whether the filter claims its estimate (quality and the quality of the readings "
          "with a return above good_quality_threshold, one mode holding 90 % of the weight)")
      .def("particles",
           [](LocalizerHandle& h) {
             const std::lock_guard<std::mutex> lock(h.busy);
             const ParticleSet& p = h.filter->particles();
             const auto n = static_cast<py::ssize_t>(p.size());
             py::array_t<double> poses({n, py::ssize_t{6}});
             py::array_t<double> weights(n);
             auto v = poses.mutable_unchecked<2>();
             for (py::ssize_t i = 0; i < n; ++i) {
               const Pose3& q = p.poses[static_cast<std::size_t>(i)];
               const Rpy a = q.rpy();
               const double row[6] = {q.x(), q.y(), q.z(), a.roll_rad, a.pitch_rad, a.yaw_rad};
               for (py::ssize_t k = 0; k < 6; ++k) v(i, k) = row[k];
               weights.mutable_at(i) = p.weights[static_cast<std::size_t>(i)];
             }
             return py::make_tuple(poses, weights);
           })
      .def("timings",
           [](const LocalizerHandle& h) {
             const PhaseTimes& t = h.filter->timings();
             py::dict d;
             d["predict"] = phase(t.predict);
             d["correct"] = phase(t.correct);
             d["reseed"] = phase(t.reseed);
             return d;
           })
      .def("stamp", [](const LocalizerHandle& h) { return h.filter->stamp_s(); })
      .def("last_correction_rays",
           [](const LocalizerHandle& h) { return h.filter->last_correction_rays(); })
      .def("backend", [](const LocalizerHandle& h) { return std::string(h.caster->name()); })
      .def("config_yaml", [](const LocalizerHandle& h) {
        return mapping::localizer_params_yaml(h.filter->params());
      });
}

}  // namespace incline::python
