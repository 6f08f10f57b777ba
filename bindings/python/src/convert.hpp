#pragma once
// numpy <-> C++ conversions shared by the binding's files, and the objects
// the Python classes hold. Every check raises ValueError (std::invalid_argument)
// naming the argument; nothing here reaches the interpreter as a crash.

#include <cmath>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "incline/core/pose.hpp"
#include "incline/mapping/map.hpp"

namespace incline::python {

namespace py = pybind11;

/// A map shared by the Python objects built on it (ray casters and
/// localizers keep it alive: the OctoMap backend reads its octree).
struct MapHandle {
  mapping::Map map;
};
using MapPtr = std::shared_ptr<MapHandle>;

/// "argument: message" as ValueError.
[[noreturn]] inline void bad_argument(const char* name, const std::string& what) {
  throw std::invalid_argument(std::string(name) + ": " + what);
}

/// numpy's name of an array's dtype ("float64", "int32", ...).
inline std::string dtype_name(const py::array& a) {
  return py::str(a.dtype().attr("name")).cast<std::string>();
}

/// A float32, C-contiguous `(N, 3)` array (or `(3,)` when `allow_single`)
/// seen as N vectors without a copy. Python sequences are converted first
/// (a copy); an ndarray of another dtype or layout is refused, so a copy is
/// never made behind the caller's back. `keep` holds a converted array.
inline std::span<const Eigen::Vector3f> vec3_view(const py::handle& obj, const char* name,
                                                  bool allow_single, py::object& keep) {
  py::array a;
  if (py::isinstance<py::array>(obj)) {
    a = py::reinterpret_borrow<py::array>(obj);
    if (!a.dtype().is(py::dtype::of<float>())) {
      bad_argument(name, "expected a float32 array, got " + dtype_name(a) +
                             " (convert once with .astype(numpy.float32))");
    }
    if ((a.flags() & py::array::c_style) == 0) {
      bad_argument(name, "the array is not C-contiguous (use numpy.ascontiguousarray)");
    }
  } else {
    a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(obj);
    if (!a) bad_argument(name, "expected an array of shape (N, 3)");
  }
  keep = a;
  if (a.ndim() == 1 && allow_single && a.shape(0) == 3) {
    return {static_cast<const Eigen::Vector3f*>(a.data()), 1};
  }
  if (a.ndim() != 2 || a.shape(1) != 3) {
    std::string shape = "(";
    for (py::ssize_t d = 0; d < a.ndim(); ++d) {
      shape += (d > 0 ? ", " : "") + std::to_string(a.shape(d));
    }
    bad_argument(name, "expected shape (N, 3)" + std::string(allow_single ? " or (3,)" : "") +
                           ", got " + shape + (a.ndim() == 1 ? ",)" : ")"));
  }
  return {static_cast<const Eigen::Vector3f*>(a.data()), static_cast<std::size_t>(a.shape(0))};
}

/// Any real-valued array-like as a C-contiguous float64 array (a copy when
/// needed). Refuses complex, object, string and boolean data.
inline py::array_t<double, py::array::c_style> real_array(const py::handle& obj, const char* name) {
  if (py::isinstance<py::array>(obj)) {
    const char kind = py::reinterpret_borrow<py::array>(obj).dtype().kind();
    if (kind != 'f' && kind != 'i' && kind != 'u') {
      bad_argument(name, "expected real numbers, got dtype " +
                             dtype_name(py::reinterpret_borrow<py::array>(obj)));
    }
  }
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a) bad_argument(name, "expected an array of real numbers");
  return a;
}

/// Like `real_array`, with the shape checked: `cols` columns (0: 1-D).
inline py::array_t<double, py::array::c_style> real_rows(const py::handle& obj, const char* name,
                                                         py::ssize_t cols) {
  auto a = real_array(obj, name);
  if (cols == 0 && a.ndim() != 1) bad_argument(name, "expected a 1-D array");
  if (cols > 0 && (a.ndim() != 2 || a.shape(1) != cols)) {
    if (a.ndim() == 1 && a.shape(0) == 0)
      return py::array_t<double, py::array::c_style>(std::vector<py::ssize_t>{0, cols});
    bad_argument(name, "expected shape (N, " + std::to_string(cols) + ")");
  }
  return a;
}

/// Points as float32 vectors (a copy): NaN rows are kept, as the C++ API
/// skips them where it should.
inline std::vector<Eigen::Vector3f> points_copy(const py::handle& obj, const char* name) {
  const auto a = real_rows(obj, name, 3);
  std::vector<Eigen::Vector3f> out(static_cast<std::size_t>(a.shape(0)));
  const double* d = a.data();
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i] = Eigen::Vector3d(d[3 * i], d[3 * i + 1], d[3 * i + 2]).cast<float>();
  }
  return out;
}

/// A finite scalar.
inline double finite(double v, const char* name) {
  if (!std::isfinite(v)) bad_argument(name, "must be finite, got " + std::to_string(v));
  return v;
}

/// A pose from a 4x4 homogeneous matrix or 7 numbers x, y, z, qx, qy, qz, qw.
inline Pose3 pose_from(const py::handle& obj, const char* name) {
  const auto a = real_array(obj, name);
  const double* d = a.data();
  for (py::ssize_t i = 0; i < a.size(); ++i) {
    if (!std::isfinite(d[i])) bad_argument(name, "has a non-finite value");
  }
  if (a.ndim() == 2 && a.shape(0) == 4 && a.shape(1) == 4) {
    Eigen::Matrix4d m;
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) m(r, c) = d[4 * r + c];
    }
    if (m.row(3) != Eigen::RowVector4d(0, 0, 0, 1)) {
      bad_argument(name, "the last row of a 4x4 pose must be [0, 0, 0, 1]");
    }
    const Eigen::Matrix3d rot = m.topLeftCorner<3, 3>();
    if ((rot.transpose() * rot - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-3 ||
        rot.determinant() < 0.0) {
      bad_argument(name, "the 3x3 block is not a rotation");
    }
    return Pose3::from_matrix(m);
  }
  if (a.ndim() == 1 && a.shape(0) == 7) {
    const Eigen::Quaterniond q(d[6], d[3], d[4], d[5]);
    if (q.norm() < 1e-9) bad_argument(name, "the quaternion is zero");
    return {Eigen::Vector3d(d[0], d[1], d[2]), q};
  }
  bad_argument(name, "expected a 4x4 matrix or [x, y, z, qx, qy, qz, qw]");
}

/// A pose as a 4x4 float64 array.
inline py::array_t<double> matrix_of(const Pose3& pose) {
  py::array_t<double> out({4, 4});
  const Eigen::Matrix4d m = pose.matrix();
  auto v = out.mutable_unchecked<2>();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) v(r, c) = m(r, c);
  }
  return out;
}

/// Stamped poses as rows t, x, y, z, qx, qy, qz, qw (the TUM columns).
template <class Stamped, class PoseOf>
py::array_t<double> tum_rows(const std::vector<Stamped>& poses, PoseOf pose_of) {
  py::array_t<double> out({static_cast<py::ssize_t>(poses.size()), py::ssize_t{8}});
  auto v = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const auto r = static_cast<py::ssize_t>(i);
    const Pose3& p = pose_of(poses[i]);
    const Eigen::Quaterniond& q = p.rotation();
    const double row[8] = {poses[i].stamp_s, p.x(), p.y(), p.z(), q.x(), q.y(), q.z(), q.w()};
    for (py::ssize_t c = 0; c < 8; ++c) v(r, c) = row[c];
  }
  return out;
}

/// A JSON value as Python objects (through the json module: exactly what
/// json.load gives for the CLI's files).
inline py::object to_python(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

/// Raises FileNotFoundError for a path that does not exist.
inline std::filesystem::path existing_path(const std::string& path, const char* name) {
  if (!std::filesystem::exists(path)) {
    PyErr_SetString(PyExc_FileNotFoundError,
                    (std::string(name) + ": " + path + ": no such file or directory").c_str());
    throw py::error_already_set();
  }
  return path;
}

/// A str or os.PathLike as a string.
inline std::string path_string(const py::handle& obj) {
  return py::str(py::module_::import("os").attr("fspath")(obj)).cast<std::string>();
}

void bind_maps(py::module_& m);
void bind_raycast(py::module_& m);
void bind_localizer(py::module_& m);
void bind_runs(py::module_& m);

}  // namespace incline::python
