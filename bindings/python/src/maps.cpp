// incline.Map: load, build, save, facts, layers as numpy views, ground lookups.

#include <octomap/OcTree.h>

#include "convert.hpp"
#include "incline/eval/evaluate.hpp"
#include "incline/eval/render.hpp"
#include "incline/eval/world.hpp"
#include "incline/mapping/elevation_builder.hpp"
#include "incline/mapping/point_source.hpp"

namespace incline::python {
namespace {

MapPtr load(const py::object& path, bool octomap) {
  const std::string p = path_string(path);
  existing_path(p, "path");
  mapping::MapLoadOptions options;
  options.octomap = octomap;
  auto handle = std::make_shared<MapHandle>();
  py::gil_scoped_release release;
  handle->map = mapping::load_map(p, options);
  return handle;
}

MapPtr build(const py::object& source, double resolution, const py::object& seed, double step,
             double clearance, double robot_height, bool bridge_gaps) {
  if (!(resolution > 0.0) || resolution > 10.0) bad_argument("resolution", "must be in (0, 10] m");
  mapping::ElevationBuildParams params;
  const auto s = real_rows(seed, "seed", 0);
  if (s.shape(0) != 2 && s.shape(0) != 3) bad_argument("seed", "expected (x, y) or (x, y, z)");
  params.seed_x_m = finite(s.at(0), "seed");
  params.seed_y_m = finite(s.at(1), "seed");
  if (s.shape(0) == 3) params.seed_z_m = finite(s.at(2), "seed");
  params.step_m = finite(step, "step");
  params.clearance_m = finite(clearance, "clearance");
  params.robot_height_m = finite(robot_height, "robot_height");
  params.bridge_gaps = bridge_gaps;
  if (!(params.step_m > 0.0)) bad_argument("step", "must be > 0");
  if (!(params.robot_height_m > params.clearance_m)) {
    bad_argument("robot_height", "must be above clearance");
  }
  std::vector<Eigen::Vector3f> points;
  mapping::OccupiedVoxels voxels;
  std::string file;
  if (py::isinstance<py::str>(source) || py::hasattr(source, "__fspath__")) {
    file = path_string(source);
    if (file != "builtin") existing_path(file, "points_or_path");
  } else {
    points = points_copy(source, "points_or_path");
  }
  auto handle = std::make_shared<MapHandle>();
  py::gil_scoped_release release;
  if (file == "builtin") {
    voxels = mapping::voxelise_triangles(eval::make_builtin_world(), resolution);
  } else if (!file.empty()) {
    voxels = mapping::voxelise_file(file, resolution);
  } else {
    voxels = mapping::voxelise_points(points, resolution);
  }
  handle->map = mapping::build_map(std::move(voxels), params);
  return handle;
}

/// A (height, width) view of one layer, alive as long as the Map object.
template <class T>
py::array layer_view(const py::object& self, std::vector<T>& layer,
                     const mapping::GridGeometry& g) {
  py::array view = py::array_t<T>(
      {static_cast<py::ssize_t>(g.height), static_cast<py::ssize_t>(g.width)},
      {static_cast<py::ssize_t>(g.width * sizeof(T)), static_cast<py::ssize_t>(sizeof(T))},
      layer.data(), self);
  // Read-only: a Localizer or caster built on the map reads these layers
  // (the terrain caster and the ground lookups) and would not see a write
  // consistently; change a copy and build a map from it.
  view.attr("flags").attr("writeable") = false;
  return view;
}

/// A new map: `h`'s with the layers given ((height, width), copied) in
/// place of its own; the OctoMap is shared (it is never written).
MapPtr with_layers(const MapHandle& h, const py::object& elevation, const py::object& occupancy) {
  const mapping::GridGeometry& g = h.map.grid.geometry;
  const auto checked = [&](const py::object& layer, const char* name) {
    auto a = real_array(layer, name);
    if (a.ndim() != 2 || a.shape(0) != g.height || a.shape(1) != g.width) {
      bad_argument(name, "expected shape (" + std::to_string(g.height) + ", " +
                             std::to_string(g.width) + "), the map's");
    }
    return a;
  };
  auto out = std::make_shared<MapHandle>();
  out->map = h.map;
  if (!elevation.is_none()) {
    const auto a = checked(elevation, "elevation");
    const double* d = a.data();
    for (std::size_t i = 0; i < g.cells(); ++i) {
      // NaN is unknown ground; inf is no height at all.
      if (std::isinf(d[i])) bad_argument("elevation", "holds an infinite height");
      out->map.grid.elevation_m[i] = static_cast<float>(d[i]);
    }
  }
  if (!occupancy.is_none()) {
    const auto a = checked(occupancy, "occupancy");
    const double* d = a.data();
    for (std::size_t i = 0; i < g.cells(); ++i) {
      if (d[i] != mapping::kFree && d[i] != mapping::kOccupied && d[i] != mapping::kUnknown) {
        bad_argument("occupancy", "values must be 0 (free), 100 (occupied) or -1 (unknown), got " +
                                      std::to_string(d[i]));
      }
      out->map.grid.occupancy[i] = static_cast<std::int8_t>(d[i]);
    }
  }
  return out;
}

/// Ground heights and statuses at the rows of `points` ((D,) or (N, D), D
/// = `dims`), each from `lookup(row)`: `name` and `shape` word the error.
template <typename Lookup>
py::tuple ground_lookups(const py::object& points, const char* name, py::ssize_t dims,
                         const char* shape, const Lookup& lookup) {
  const auto a = real_array(points, name);
  const bool single = a.ndim() == 1;
  if (!(single && a.shape(0) == dims) && !(a.ndim() == 2 && a.shape(1) == dims)) {
    bad_argument(name, shape);
  }
  const py::ssize_t n = single ? 1 : a.shape(0);
  py::array_t<float> z(n);
  py::array_t<std::uint8_t> status(n);
  const double* d = a.data();
  float* zp = z.mutable_data();
  std::uint8_t* sp = status.mutable_data();
  for (py::ssize_t i = 0; i < n; ++i) {
    const GroundHeight g = lookup(d + dims * i);
    zp[i] = g.status == GroundStatus::kOffMap ? std::numeric_limits<float>::quiet_NaN() : g.z_m;
    sp[i] = static_cast<std::uint8_t>(g.status);
  }
  if (single) return py::make_tuple(zp[0], sp[0]);
  return py::make_tuple(z, status);
}

/// Ground heights and statuses at the rows of `xy` ((2,) or (N, 2)).
py::tuple ground(const MapHandle& h, const py::object& xy) {
  return ground_lookups(xy, "xy", 2, "expected (x, y) or shape (N, 2)",
                        [&](const double* p) { return h.map.grid.ground_at(p[0], p[1]); });
}

/// The same at the rows of `xyz` ((3,) or (N, 3)), each on the level
/// nearest its z.
py::tuple ground_near(const MapHandle& h, const py::object& xyz) {
  return ground_lookups(xyz, "xyz", 3, "expected (x, y, z) or shape (N, 3)",
                        [&](const double* p) { return h.map.grid.ground_near(p[0], p[1], p[2]); });
}

}  // namespace

void bind_maps(py::module_& m) {
  py::class_<MapHandle, MapPtr>(m, "Map", R"doc(
A localization map: an OctoMap (what is occupied in 3D) and an elevation grid
(where the ground is), in the extended_map_server format of the paper.

Grid layers are (height, width) read-only numpy views (`with_layers` makes a
changed copy), row 0 at the lowest y (the
bottom row of the map's images); cell (row, col) spans
[origin_x + col * resolution, ...) when the map's yaw is 0.
)doc")
      .def_static("load", &load, py::arg("path"), py::arg("octomap") = true,
                  "Loads a map YAML (with its images and OctoMap; octomap=False skips "
                  "the OctoMap). Raises FileNotFoundError, or MapError naming the file "
                  "and key.")
      .def_static("build", &build, py::arg("points_or_path"), py::arg("resolution") = 0.1,
                  py::arg("seed") = py::make_tuple(0.0, 0.0), py::arg("step") = 0.15,
                  py::arg("clearance") = 0.1, py::arg("robot_height") = 1.0,
                  py::arg("bridge_gaps") = true,
                  "Builds a map from an (N, 3) point array, a point cloud or mesh file "
                  "(PCD, PLY, DAE, OBJ, STL), or 'builtin' (the procedural world), as "
                  "`incline map build`: voxelised at `resolution`, the elevation "
                  "flood-filled from `seed` (x, y[, z]).")
      .def("with_layers", &with_layers, py::arg("elevation") = py::none(),
           py::arg("occupancy") = py::none(),
           "A new Map with these layers in place of this one's ((height, width) arrays, "
           "copied; None keeps the layer) and the same OctoMap. The layers of a Map are "
           "read-only: a Localizer or caster built on it reads them.")
      .def(
          "save",
          [](const MapHandle& h, const py::object& path) {
            const std::string p = path_string(path);
            py::gil_scoped_release release;
            mapping::save_map(h.map, p);
          },
          py::arg("path"), "Writes PATH.yaml, PATH.pgm, PATH_ele.pgm and PATH_octo.ot (or .bt).")
      .def(
          "info",
          [](const MapHandle& h) {
            return to_python(eval::map_info_json(mapping::map_info(h.map)));
          },
          "The facts of `incline map info --json` (less its \"map\" key), as a dict.")
      .def(
          "render",
          [](const MapHandle& h, const py::object& path, int pixels_per_cell) {
            if (pixels_per_cell < 1 || pixels_per_cell > 16) {
              bad_argument("pixels_per_cell", "must be in [1, 16]");
            }
            eval::RenderOptions options;
            options.pixels_per_cell = pixels_per_cell;
            const std::string p = path_string(path);
            py::gil_scoped_release release;
            eval::render_map(h.map.grid, p, options);
          },
          py::arg("path"), py::arg("pixels_per_cell") = 2,
          "Renders the elevation with a legend, obstacles and unknown cells to a PNG.")
      .def_property_readonly(
          "elevation",
          [](py::object self) {
            auto& h = self.cast<MapHandle&>();
            return layer_view(self, h.map.grid.elevation_m, h.map.grid.geometry);
          },
          "Ground height (m), float32 (height, width) read-only view; NaN where unknown.")
      .def_property_readonly(
          "occupancy",
          [](py::object self) {
            auto& h = self.cast<MapHandle&>();
            return layer_view(self, h.map.grid.occupancy, h.map.grid.geometry);
          },
          "Nav2 occupancy, int8 (height, width) read-only view: 0 free, 100 occupied, -1 unknown.")
      .def_property_readonly(
          "traversable",
          [](const MapHandle& h) {
            const mapping::GridGeometry& g = h.map.grid.geometry;
            py::array_t<bool> out(
                {static_cast<py::ssize_t>(g.height), static_cast<py::ssize_t>(g.width)});
            bool* d = out.mutable_data();
            for (std::size_t i = 0; i < g.cells(); ++i) d[i] = h.map.grid.traversable(i);
            return out;
          },
          "Known free ground, bool (height, width) (a copy).")
      .def(
          "height_at",
          [](const MapHandle& h, const py::object& xy) {
            const py::tuple both = ground(h, xy);
            return py::object(both[0]);
          },
          py::arg("xy"),
          "Ground height at (x, y), or a float32 array for (N, 2) points; NaN off the map.")
      .def("ground_at", &ground, py::arg("xy"),
           "(height, status) at (x, y) or for (N, 2) points; status 0 traversable, "
           "1 not traversable, 2 off the map. On a map of several levels, the cell's first.")
      .def("ground_near", &ground_near, py::arg("xyz"),
           "(height, status) at (x, y) on the level nearest z, or for (N, 3) points: where the "
           "map has several levels at one (x, y) (a deck over a road), the one a robot at "
           "that height stands on.")
      .def(
          "levels_at",
          [](const MapHandle& h, double x, double y) {
            py::list out;
            for (const GroundHeight& g : h.map.grid.levels_at(x, y)) {
              out.append(py::make_tuple(g.z_m, static_cast<int>(g.status)));
            }
            return out;
          },
          py::arg("x"), py::arg("y"),
          "Every ground level at (x, y), lowest first: [(height, status), ...]; [] off the map.")
      .def_property_readonly(
          "more_levels", [](const MapHandle& h) { return h.map.grid.more_levels.size(); },
          "How many levels the cells have beside their first (0: a map of one level).")
      .def_property_readonly("resolution",
                             [](const MapHandle& h) { return h.map.grid.geometry.resolution_m; })
      .def_property_readonly("origin",
                             [](const MapHandle& h) {
                               const mapping::GridGeometry& g = h.map.grid.geometry;
                               return py::make_tuple(g.origin_x_m, g.origin_y_m, g.origin_yaw_rad);
                             })
      .def_property_readonly("shape",
                             [](const MapHandle& h) {
                               const mapping::GridGeometry& g = h.map.grid.geometry;
                               return py::make_tuple(g.height, g.width);
                             })
      .def_property_readonly("has_octomap",
                             [](const MapHandle& h) { return static_cast<bool>(h.map.octree); })
      .def("__repr__", [](const MapHandle& h) {
        const mapping::GridGeometry& g = h.map.grid.geometry;
        return "<incline.Map " + std::to_string(g.width) + " x " + std::to_string(g.height) +
               " cells at " + std::to_string(g.resolution_m) + " m" +
               (h.map.octree ? ", with OctoMap>" : ", no OctoMap>");
      });
}

}  // namespace incline::python
