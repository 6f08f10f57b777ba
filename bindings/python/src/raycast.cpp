// incline.RayCaster: batched casts from numpy columns, zero-copy in and out,
// the GIL released while the caster's threads work.

#include <chrono>

#include <octomap/OcTree.h>

#include "convert.hpp"
#include "incline/mapping/map_casters.hpp"
#include "incline/raycast/octree_ray_caster.hpp"

namespace incline::python {
namespace {

/// A caster and the map it was built from (the OctoMap backend reads the
/// map's octree on every cast).
struct CasterHandle {
  MapPtr map;
  std::unique_ptr<raycast::OctreeRayCaster> caster;
  int threads{0};
};

std::unique_ptr<CasterHandle> make(const MapPtr& map, const std::string& backend, int threads) {
  if (!map) bad_argument("map", "is None");
  if (!map->map.octree) {
    bad_argument("map", "has no OctoMap (load it with octomap=True, or build it)");
  }
  if (threads < 0) bad_argument("threads", "must be >= 0 (0: all cores)");
  const auto known = mapping::map_backends();
  if (std::find(known.begin(), known.end(), backend) == known.end()) {
    std::string list;
    for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
    bad_argument("backend", "unknown backend '" + backend + "' (known: " + list + ")");
  }
  auto h = std::make_unique<CasterHandle>();
  h->map = map;
  h->threads = threads;
  raycast::CasterParams params;
  params.threads = threads;
  py::gil_scoped_release release;
  h->caster = mapping::make_map_caster(backend, map->map, params);
  return h;
}

/// The rays' columns, viewed without a copy; `keep` holds converted inputs.
RayColumns columns(const py::handle& origins, const py::handle& directions,
                   const py::handle& max_range, std::vector<py::object>& keep,
                   float& scalar_range) {
  keep.resize(3);
  RayColumns rays;
  rays.directions = vec3_view(directions, "directions", false, keep[1]);
  rays.origins = vec3_view(origins, "origins", true, keep[0]);
  if (rays.origins.size() != 1 && rays.origins.size() != rays.directions.size()) {
    bad_argument("origins", std::to_string(rays.origins.size()) + " rows for " +
                                std::to_string(rays.directions.size()) +
                                " directions (expected 1 or as many)");
  }
  if (py::isinstance<py::array>(max_range) &&
      py::reinterpret_borrow<py::array>(max_range).ndim() > 0) {
    auto a = py::reinterpret_borrow<py::array>(max_range);
    if (!a.dtype().is(py::dtype::of<float>()) || (a.flags() & py::array::c_style) == 0 ||
        a.ndim() != 1) {
      bad_argument("max_range", "expected a number or a C-contiguous float32 array of shape (N,)");
    }
    if (a.shape(0) != static_cast<py::ssize_t>(rays.size()) && a.shape(0) != 1) {
      bad_argument("max_range", std::to_string(a.shape(0)) + " values for " +
                                    std::to_string(rays.size()) + " rays");
    }
    keep[2] = a;
    rays.max_ranges_m = {static_cast<const float*>(a.data()), static_cast<std::size_t>(a.shape(0))};
  } else {
    // A number only: a string or None would get pybind11's "Unable to cast".
    if (py::isinstance<py::str>(max_range) || py::isinstance<py::bytes>(max_range) ||
        max_range.is_none() || !PyNumber_Check(max_range.ptr())) {
      bad_argument("max_range", "expected a number or a float32 array, got " +
                                    std::string(py::str(py::type::of(max_range).attr("__name__"))));
    }
    scalar_range = static_cast<float>(
        static_cast<double>(py::float_(py::reinterpret_borrow<py::object>(max_range))));
    rays.max_ranges_m = {&scalar_range, 1};
  }
  return rays;
}

py::tuple cast(const CasterHandle& h, const py::handle& origins, const py::handle& directions,
               const py::handle& max_range, bool voxel_centres) {
  std::vector<py::object> keep;
  float scalar_range = 0.0F;
  const RayColumns rays = columns(origins, directions, max_range, keep, scalar_range);
  const auto n = static_cast<py::ssize_t>(rays.size());
  py::array_t<float> ranges(n);
  py::array_t<std::uint8_t> statuses(n);
  py::object centres = py::none();
  ResultColumns out;
  out.ranges_m = {ranges.mutable_data(), rays.size()};
  out.statuses = {reinterpret_cast<RayStatus*>(statuses.mutable_data()), rays.size()};
  if (voxel_centres) {
    py::array_t<float> c({n, py::ssize_t{3}});
    out.voxel_centres = {reinterpret_cast<Eigen::Vector3f*>(c.mutable_data()), rays.size()};
    centres = c;
  }
  {
    py::gil_scoped_release release;
    h.caster->cast_columns(rays, out);
  }
  return py::make_tuple(ranges, statuses, centres);
}

/// The same rays cast from C++ as `Ray` structs built beforehand: the
/// baseline the Python call is measured against (bench/python_cast_bench.py).
/// Returns the seconds of each repeat; the rays are built outside the timing.
std::vector<double> native_cast_seconds(const CasterHandle& h, const py::handle& origins,
                                        const py::handle& directions, float max_range,
                                        int repeats) {
  std::vector<py::object> keep;
  float scalar_range = max_range;
  const py::float_ r(max_range);
  const RayColumns rays = columns(origins, directions, r, keep, scalar_range);
  std::vector<Ray> batch(rays.size());
  for (std::size_t i = 0; i < batch.size(); ++i) batch[i] = rays.ray(i);
  std::vector<RayResult> results(batch.size());
  std::vector<double> seconds;
  py::gil_scoped_release release;
  for (int k = 0; k < repeats; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    h.caster->cast(batch, results);
    seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return seconds;
}

}  // namespace

void bind_raycast(py::module_& m) {
  py::class_<CasterHandle>(m, "RayCaster", R"doc(
Casts batches of rays against a map's OctoMap with one backend: "embree" (the
BVH of the occupied voxels) or "octomap" (OctoMap's castRay, the reference).
Both give the same first occupied voxel (see `incline raycast verify`).
)doc")
      .def(py::init(&make), py::arg("map"), py::arg("backend") = "embree", py::arg("threads") = 0,
           "Builds the backend over `map`'s OctoMap; threads = 0 uses all cores.")
      .def("cast", &cast, py::arg("origins"), py::arg("directions"), py::arg("max_range") = 30.0,
           py::arg("voxel_centres") = true, R"doc(
Casts N rays. `directions` is (N, 3) float32 (need not be unit); `origins` is
(N, 3) or one (3,) origin for all; `max_range` a number or (N,) float32.
Arrays are read in place: float32 and C-contiguous, or ValueError (Python
lists are converted). Returns (ranges (N,) float32, statuses (N,) uint8,
voxel_centres (N, 3) float32 or None): the range to where the ray enters the
first occupied voxel, the status (see RayStatus), that voxel's centre. The
GIL is released while casting.)doc")
      .def(
          "cast_ray",
          [](const CasterHandle& h, const py::object& origin, const py::object& direction,
             double max_range, bool ignore_unknown) {
            py::object k1;
            py::object k2;
            const Eigen::Vector3f o = vec3_view(origin, "origin", true, k1)[0];
            const Eigen::Vector3f d = vec3_view(direction, "direction", true, k2)[0];
            octomap::point3d end(0.0F, 0.0F, 0.0F);
            const bool hit = h.caster->castRay({o.x(), o.y(), o.z()}, {d.x(), d.y(), d.z()}, end,
                                               ignore_unknown, max_range);
            py::array_t<float> e(3);
            e.mutable_at(0) = end.x();
            e.mutable_at(1) = end.y();
            e.mutable_at(2) = end.z();
            return py::make_tuple(hit, e);
          },
          py::arg("origin"), py::arg("direction"), py::arg("max_range") = -1.0,
          py::arg("ignore_unknown") = true,
          "OctoMap's castRay(origin, direction, end, ignoreUnknown, maxRange): returns "
          "(hit, end), end the centre of the hit voxel.")
      .def_property_readonly("backend",
                             [](const CasterHandle& h) { return std::string(h.caster->name()); })
      .def_property_readonly("threads", [](const CasterHandle& h) { return h.threads; })
      .def_property_readonly("resolution",
                             [](const CasterHandle& h) { return h.caster->resolution(); })
      .def(
          "build_info",
          [](const CasterHandle& h) {
            const raycast::BuildInfo& b = h.caster->build_info();
            py::dict d;
            d["build_s"] = b.build_s;
            d["memory_bytes"] = b.memory_bytes;
            d["primitives"] = b.primitives;
            d["representation"] = b.representation;
            return d;
          },
          "Build time, memory, primitive count and representation of the backend.")
      .def("__repr__", [](const CasterHandle& h) {
        return "<incline.RayCaster " + std::string(h.caster->name()) + ">";
      });

  m.def("_native_cast_seconds", &native_cast_seconds, py::arg("caster"), py::arg("origins"),
        py::arg("directions"), py::arg("max_range"), py::arg("repeats") = 3,
        "Benchmark baseline: the same rays cast from C++ as prebuilt Ray structs.");
  m.def("_ray_status_names", [] {
    std::vector<std::string> names;
    for (int s = 0; s <= static_cast<int>(RayStatus::kInvalidRay); ++s) {
      names.emplace_back(to_string(static_cast<RayStatus>(s)));
    }
    return names;
  });
  m.def("backends", &raycast::caster_backends,
        "The exact ray-casting backends compiled in (RayCaster and Localizer also take "
        "\"terrain\").");
}

}  // namespace incline::python
