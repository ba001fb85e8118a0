// _velopose: the C++ half of the Python package velopose (tools/python/velopose/__init__.py re-exports it).
// Sections: conversions between Python and JSON, errors, the estimator (estimate, methods, default_params).
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "velopose/estimator/params.h"
#include "velopose/estimator/pose_estimator.h"
#include "velopose/estimator/types.h"
#include "velopose/eval/estimate_json.h"
#include "velopose/io/errors.h"
#include "velopose/io/estimator_params_yaml.h"
#include "velopose/io/point_cloud.h"

namespace py = pybind11;

namespace velopose::python {
namespace {

// ---------------------------------------------------------------------------------------------------------------------
// Conversions between Python and JSON

// `j` as Python objects: an object as a dict, an array as a list, numbers as int or float, null as None.
py::object ToPython(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::object: {
      py::dict d;
      for (const auto& [k, v] : j.items()) d[py::str(k)] = ToPython(v);
      return std::move(d);
    }
    case nlohmann::json::value_t::array: {
      py::list l;
      for (const auto& v : j) l.append(ToPython(v));
      return std::move(l);
    }
    case nlohmann::json::value_t::string:
      return py::str(j.get_ref<const std::string&>());
    case nlohmann::json::value_t::boolean:
      return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer:
      return py::int_(j.get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned:
      return py::int_(j.get<std::uint64_t>());
    case nlohmann::json::value_t::number_float:
      return py::float_(j.get<double>());
    default:
      return py::none();
  }
}

// `o` (dicts with str keys, lists, tuples, str, bool, int, float, None, numpy scalars) as JSON. `where` names `o` in
// the TypeError for anything else ("params['model']['length']").
nlohmann::json FromPython(py::handle o, const std::string& where) {
  if (o.is_none()) return nullptr;
  if (PyBool_Check(o.ptr())) return o.cast<bool>();
  if (py::isinstance<py::str>(o)) return o.cast<std::string>();
  if (PyLong_Check(o.ptr())) return o.cast<std::int64_t>();
  if (PyFloat_Check(o.ptr())) return o.cast<double>();
  if (py::isinstance<py::dict>(o)) {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& [k, v] : o.cast<py::dict>()) {
      if (!py::isinstance<py::str>(k)) {
        throw py::type_error(where + ": keys must be str, got " + py::repr(k).cast<std::string>());
      }
      const std::string key = k.cast<std::string>();
      j[key] = FromPython(v, where + "['" + key + "']");
    }
    return j;
  }
  if (py::isinstance<py::list>(o) || py::isinstance<py::tuple>(o)) {
    nlohmann::json j = nlohmann::json::array();
    std::size_t i = 0;
    for (py::handle v : o) j.push_back(FromPython(v, where + "[" + std::to_string(i++) + "]"));
    return j;
  }
  // numpy's scalars: integers have __index__, floating-point numbers __float__.
  const auto obj = py::reinterpret_borrow<py::object>(o);
  if (py::hasattr(o, "__index__")) return py::int_(obj).cast<std::int64_t>();
  if (py::hasattr(o, "__float__")) return py::float_(obj).cast<double>();
  throw py::type_error(where + ": expected a dict, list, str, bool, int, float or None, got " +
                       py::str(o.get_type().attr("__name__")).cast<std::string>());
}

// `o` as (N, 3) points [m]: any array-like of real numbers (any dtype, any memory layout), converted to float32 as a
// PCD's points are. ValueError naming `name` and the shape expected for anything else; velopose.InputError, as the
// command line's readers, for a point no sensor returns (not finite, or farther than 1 km: io::CheckPointRanges).
std::vector<Eigen::Vector3f> ToPoints(const py::object& o, const char* name) {
  py::array a = py::array::ensure(o);
  if (!a) throw py::value_error(std::string(name) + ": expected an (N, 3) array of x, y, z [m]");
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u') {
    throw py::value_error(std::string(name) + ": expected an (N, 3) array of real numbers, got dtype " +
                          py::str(a.dtype()).cast<std::string>());
  }
  if (a.ndim() != 2 || a.shape(1) != 3) {
    std::string shape = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) shape += (i ? ", " : "") + std::to_string(a.shape(i));
    shape += a.ndim() == 1 ? ",)" : ")";
    throw py::value_error(std::string(name) + ": expected an (N, 3) array of x, y, z [m], got shape " + shape);
  }
  const auto f = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!f) throw py::value_error(std::string(name) + ": cannot convert to float32");
  const auto r = f.unchecked<2>();
  std::vector<Eigen::Vector3f> points(static_cast<std::size_t>(r.shape(0)));
  for (py::ssize_t i = 0; i < r.shape(0); ++i) points[static_cast<std::size_t>(i)] = {r(i, 0), r(i, 1), r(i, 2)};
  io::PointCloud cloud;
  cloud.xyz = std::move(points);
  io::CheckPointRanges(cloud, name);
  return std::move(cloud.xyz);
}

// ---------------------------------------------------------------------------------------------------------------------
// Errors
//
// io::InputError (a malformed parameter file or dict) is velopose.InputError, a ValueError; an unknown method or
// invalid parameters are ValueError with the command line's message (without its "velopose estimate: " prefix);
// std::invalid_argument is ValueError (pybind11's own translation).

// ---------------------------------------------------------------------------------------------------------------------
// The estimator

// `params` as estimate() takes it: None (the defaults), a path (str or os.PathLike) of a YAML parameter file, or a
// dict of the file's shape.
estimator::EstimatorParams ToParams(const py::object& params) {
  if (params.is_none()) return {};
  if (py::isinstance<py::dict>(params)) return io::EstimatorParamsFromJson(FromPython(params, "params"), "params");
  if (py::isinstance<py::str>(params) || py::hasattr(params, "__fspath__")) {
    const std::string path = py::str(py::module_::import("os").attr("fspath")(params)).cast<std::string>();
    return io::LoadEstimatorParams(path);
  }
  throw py::type_error("params: expected None, a path of a YAML parameter file or a dict, got " +
                       py::str(params.get_type().attr("__name__")).cast<std::string>());
}

// velopose.estimate (its docstring below says what it takes and returns).
py::dict Estimate(const py::object& points, const std::string& method, std::uint64_t seed, const py::object& params,
                  const py::object& virtual_scan, const py::object& size) {
  estimator::Cluster cluster;
  cluster.points = ToPoints(points, "points");
  std::vector<Eigen::Vector3f> scan_points;
  if (!virtual_scan.is_none()) scan_points = ToPoints(virtual_scan, "virtual_scan");
  const estimator::EstimatorParams p = ToParams(params);
  if (!size.is_none()) {
    std::vector<double> ls;
    try {
      ls = size.cast<std::vector<double>>();
    } catch (const py::cast_error&) {
    }
    if (ls.size() != 2 || !(ls[0] >= 0.1 && ls[0] <= 50.0) || !(ls[1] >= 0.1 && ls[1] <= 50.0)) {
      throw py::value_error("size: expected (length, width), each from 0.1 to 50 m, got " +
                            py::repr(size).cast<std::string>());
    }
    cluster.length = ls[0];
    cluster.width = ls[1];
  } else if (method == "lfm-given-size") {
    throw py::value_error("method lfm-given-size needs the vehicle's size: size=(LENGTH, WIDTH) (m)");
  }
  const std::vector<Eigen::Vector3f>& obstacle_points = virtual_scan.is_none() ? cluster.points : scan_points;
  // Making the method (lfm-sized: a likelihood field per size class) and estimating run without the GIL.
  std::string error;
  nlohmann::json line;
  {
    py::gil_scoped_release release;
    const std::unique_ptr<estimator::PoseEstimator> est = estimator::CreateEstimator(method, p, &error);
    if (est) {
      const estimator::ScanContext scan = eval::VirtualScanContext(obstacle_points, cluster.sensor_origin);
      line = eval::EstimateCluster(*est, cluster, scan, seed);
    }
  }
  if (line.is_null()) throw py::value_error(error);
  return ToPython(line).cast<py::dict>();
}

}  // namespace
}  // namespace velopose::python

PYBIND11_MODULE(_velopose, m) {
  using namespace velopose;
  m.doc() = "velopose's C++ core: vehicle pose estimation from Velodyne points (import velopose, not this module)";
  m.attr("__version__") = VELOPOSE_VERSION;

  // Errors
  py::register_exception<io::InputError>(m, "InputError", PyExc_ValueError);

  // The estimator
  m.def("estimate", &python::Estimate, py::arg("points"), py::arg("method") = "lfm-sized", py::arg("seed") = 1,
        py::arg("params") = py::none(), py::arg("virtual_scan") = py::none(), py::arg("size") = py::none(),
        R"doc(Estimate the pose of the vehicle whose points are `points`, as `velopose estimate` does for one cluster.

points: an (N, 3) array-like of x, y, z [m] in the sensor frame (x forward, y left, z up; sensor at the origin),
  ground removed; any real dtype and memory layout, converted to float32.
method: one of methods(). The command line's --method default is "lfm"; this default is "lfm-sized".
seed: the random generator's seed (the command line's --seed; same default, 1): the same points, method, seed and
  parameters give the same answer as `velopose estimate --method METHOD --seed SEED`.
params: None (the defaults, default_params()), a path of a YAML parameter file (--params FILE), or a dict of the
  file's shape, e.g. {"model": {"length": 4.5}}.
virtual_scan: None (the cluster's own virtual scan, as the command line builds it) or an (M, 3) array of the whole
  scan's non-ground points, from which the virtual scan is built.
size: None or (length, width) [m], each from 0.1 to 50: the vehicle's size from a recognition step (--size); the
  method "lfm-given-size" needs it.

Returns the command line's JSON line for the cluster, without "file", as a dict: method, status ("ok" or "error"),
reason ("" or "STATUS: REASON"), x, y [m] (box centre), yaw [rad, in (-pi/2, pi/2]], score (when ok), length,
width [m] (when ok and the method has a size), num_points, num_dropped, num_used, checks (list of str), elapsed_ms.

Raises ValueError for points of another shape, an unknown method or an invalid size; velopose.InputError (a
ValueError) for a point no sensor returns (NaN, inf, farther than 1 km: the command line refuses such a file) and for
a parameter file or dict with an unknown key, a wrong type or an invalid value.)doc");
  m.def("methods", &estimator::EstimatorNames,
        "The names estimate() takes as method: the built-in methods in a stable order (velopose estimate --method).");
  m.def(
      "default_params", []() { return io::EstimatorParamsToYaml(estimator::EstimatorParams{}); },
      "Every estimator parameter and its default, as the YAML of a parameter file (velopose estimate "
      "--print-params).");
}
