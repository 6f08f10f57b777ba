// The compiled half of the `incline` Python package (incline._incline). The
// package's __init__.py adds the Pythonic layer: config dicts, RayStatus.

#include "convert.hpp"
#include "incline/eval/rosbag.hpp"
#include "incline/eval/run.hpp"
#include "incline/mapping/localizer_config.hpp"
#include "incline/mapping/octree_io.hpp"

PYBIND11_MODULE(_incline, m) {
  namespace py = pybind11;
  using namespace incline::python;
  m.doc() = "incline: 6-DoF localization on non-planar terrain (compiled module)";
  m.attr("__version__") = INCLINE_VERSION;
  // Bad files and bad content are ValueErrors that name the file (and key or line).
  const auto map_error =
      py::register_exception<incline::mapping::MapError>(m, "MapError", PyExc_ValueError);
  // A bad localizer config: a MapError too, as it was before it had a type of its own.
  py::register_exception<incline::mapping::ConfigError>(m, "ConfigError", map_error.ptr());
  py::register_exception<incline::eval::RunError>(m, "RunError", PyExc_ValueError);
  py::register_exception<incline::eval::ros::BagError>(m, "BagError", PyExc_ValueError);
  bind_maps(m);
  bind_raycast(m);
  bind_localizer(m);
  bind_runs(m);
}
