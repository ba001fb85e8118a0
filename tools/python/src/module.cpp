// _velopose: the C++ half of the Python package velopose (tools/python/velopose/__init__.py re-exports it).
// Sections: conversions between Python and JSON, errors, the estimator (estimate, methods, default_params), the
// testbed (Scenario and its frames, evaluate), methods written in Python (register_method).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <tbb/global_control.h>

#include "velopose/estimator/params.h"
#include "velopose/estimator/pose_estimator.h"
#include "velopose/estimator/types.h"
#include "velopose/eval/estimate_json.h"
#include "velopose/io/errors.h"
#include "velopose/io/estimator_params_yaml.h"
#include "velopose/io/point_cloud.h"
#include "velopose/io/scan_io.h"
#include "velopose/io/scenario_yaml.h"
#include "velopose/sim/scan.h"
#include "velopose/sim/sumo_traffic.h"
#include "velopose/testbed/evaluation.h"
#include "velopose/testbed/scenario.h"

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

// The method `method` with parameters `p`, made once per (method, parameters) and kept: making one can take far
// longer than an estimate (lfm-sized builds a likelihood field per size class). Estimate is const and thread-safe (the
// evaluation shares one estimator across its threads), so calls share them. At most kMaxCached are kept; the next one
// made starts the cache afresh. Null, with `error` set, for an unknown method or invalid parameters.
std::shared_ptr<const estimator::PoseEstimator> CachedEstimator(const std::string& method,
                                                                const estimator::EstimatorParams& p,
                                                                std::string* error) {
  constexpr std::size_t kMaxCached = 32;
  static std::mutex mutex;
  static auto* cache = new std::map<std::string, std::shared_ptr<const estimator::PoseEstimator>>;
  const std::string key = method + "\n" + io::EstimatorParamsToYaml(p);
  {
    std::lock_guard<std::mutex> lock(mutex);
    const auto it = cache->find(key);
    if (it != cache->end()) return it->second;
  }
  std::shared_ptr<const estimator::PoseEstimator> est = estimator::CreateEstimator(method, p, error);
  if (!est) return nullptr;
  std::lock_guard<std::mutex> lock(mutex);
  if (cache->size() >= kMaxCached) cache->clear();
  return cache->emplace(key, std::move(est)).first->second;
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
  // Making the method (the first time: CachedEstimator) and estimating run without the GIL.
  std::string error;
  nlohmann::json line;
  {
    py::gil_scoped_release release;
    const std::shared_ptr<const estimator::PoseEstimator> est = CachedEstimator(method, p, &error);
    if (est) {
      const estimator::ScanContext scan = eval::VirtualScanContext(obstacle_points, cluster.sensor_origin);
      line = eval::EstimateCluster(*est, cluster, scan, seed);
    }
  }
  if (line.is_null()) throw py::value_error(error);
  return ToPython(line).cast<py::dict>();
}

// ---------------------------------------------------------------------------------------------------------------------
// The testbed: a scenario's frames

// A frame as Python sees it: its points as one structured array (the PCD's fields; the array owns the scan's own
// vector, no copy), its labels converted when first asked.
struct PyFrame {
  int index = 0;
  double time = 0;
  py::array points;
  sim::GroundTruth truth;
  py::object labels_cache;
  py::dict Labels() {
    if (!labels_cache) labels_cache = ToPython(nlohmann::json::parse(io::LabelsToJson(truth)));
    return labels_cache.cast<py::dict>();
  }
};

py::dict PoseDict(const sim::SensorPose& p) {
  py::dict d;
  d["x"] = p.x;
  d["y"] = p.y;
  d["z"] = p.z;
  d["yaw"] = p.yaw;
  return d;
}

// `points` as a numpy array of ScanPoint records that owns the vector (freed with the array).
py::array PointsArray(std::vector<sim::ScanPoint> points) {
  auto* owned = new std::vector<sim::ScanPoint>(std::move(points));
  py::capsule free_when_done(owned, [](void* p) { delete static_cast<std::vector<sim::ScanPoint>*>(p); });
  return py::array_t<sim::ScanPoint>({static_cast<py::ssize_t>(owned->size())}, owned->data(), free_when_done);
}

std::optional<std::uint64_t> OptionalSeed(const py::object& seed) {
  if (seed.is_none()) return std::nullopt;
  const auto v = seed.cast<long long>();
  if (v < 0) throw io::InputError("seed: must be in [0, 2147483647] (SUMO's), got " + std::to_string(v));
  return static_cast<std::uint64_t>(v);
}

testbed::ScenarioOptions ScenarioOptionsOf(const py::object& seed, const py::object& return_model,
                                           const py::object& body, const py::object& frames, int threads) {
  testbed::ScenarioOptions o;
  o.seed = OptionalSeed(seed);
  if (!return_model.is_none()) o.return_model = return_model.cast<std::string>();
  if (!body.is_none()) o.body = body.cast<std::string>();
  if (!frames.is_none()) {
    o.frames = frames.cast<int>();
    if (o.frames < 1) throw io::InputError("frames: must be >= 1, got " + std::to_string(o.frames));
  }
  o.threads = threads;
  return o;
}

std::string PathOf(const py::object& path) { return py::str(py::module_::import("os").attr("fspath")(path)); }

class PyScenario {
 public:
  PyScenario(const py::object& dir, const py::object& seed, const py::object& return_model, const py::object& body,
             const py::object& frames, int threads) {
    const testbed::ScenarioOptions o = ScenarioOptionsOf(seed, return_model, body, frames, threads);
    const std::string path = PathOf(dir);
    py::gil_scoped_release release;
    s_ = testbed::Scenario::Open(path, o);
  }
  PyFrame Next() {
    testbed::Scenario& s = Get();
    testbed::Frame f;
    bool ok = false;
    {
      py::gil_scoped_release release;
      ok = s.NextFrame(&f);
    }
    if (!ok) throw py::stop_iteration();
    PyFrame p;
    p.index = f.index;
    p.time = f.time;
    p.points = PointsArray(std::move(f.scan.points));
    p.truth = std::move(f.scan.truth);
    return p;
  }
  void Close() { s_.reset(); }
  testbed::Scenario& Get() const {
    if (!s_) throw py::value_error("the scenario is closed");
    return *s_;
  }

 private:
  std::unique_ptr<testbed::Scenario> s_;
};

// ---------------------------------------------------------------------------------------------------------------------
// The testbed: the closed loop

eval::Segmentation SegmentationOf(const std::string& s) {
  if (s == "oracle") return eval::Segmentation::kOracle;
  if (s == "clusters") return eval::Segmentation::kClusters;
  throw io::InputError("segmentation: expected oracle or clusters, got '" + s + "'");
}

py::dict Evaluate(const py::object& scenario_dir, const py::object& methods, const py::object& frames,
                  const py::object& out, const py::object& seed, const py::object& return_model, const py::object& body,
                  const std::string& segmentation, int min_points, const py::object& params, int threads,
                  bool overwrite, bool timing, const py::object& progress) {
  testbed::ClosedLoopOptions c;
  c.scenario = PathOf(scenario_dir);
  c.scenario_options = ScenarioOptionsOf(seed, return_model, body, frames, threads);
  if (!methods.is_none()) c.evaluation.methods = methods.cast<std::vector<std::string>>();
  if (min_points < 1) throw io::InputError("min_points: must be >= 1, got " + std::to_string(min_points));
  c.evaluation.min_points = min_points;
  if (!params.is_none()) c.evaluation.estimator_params = ToParams(params);
  c.segmentation = segmentation;
  eval::SegmentationParams seg;
  seg.mode = SegmentationOf(segmentation);  // a bad name fails here, before SUMO starts
  c.overwrite = overwrite;
  c.timing = timing;
  const testbed::FrameProgress report = [&progress](int k, int n, std::size_t estimates) {
    if (progress.is_none()) return;
    py::gil_scoped_acquire gil;
    progress(k, n, estimates);
  };
  if (!out.is_none()) c.evaluation.out = PathOf(out);
  nlohmann::json summary;
  {
    py::gil_scoped_release release;
    if (!out.is_none()) {
      summary = testbed::RunClosedLoop(c, report).evaluation.summary;
    } else {
      eval::EvaluatorParams ep = testbed::MakeEvaluatorParams(c.evaluation);
      ep.measure_time = timing;
      eval::Evaluator evaluator(ep);
      const auto s = testbed::Scenario::Open(c.scenario, c.scenario_options);
      std::optional<tbb::global_control> limit;
      if (threads > 0) limit.emplace(tbb::global_control::max_allowed_parallelism, threads);
      const int done = testbed::EvaluateScenario(s.get(), seg, &evaluator, report);
      const nlohmann::json run = {{"command", "velopose.evaluate"}, {"scenario", s->config().dir},
                                  {"seed", s->seed()}, {"return_model", sim::ToString(s->config().return_model)},
                                  {"bodies", io::BodiesOf(s->config())}, {"frames_asked", s->frames()},
                                  {"frames", done}, {"segmentation", segmentation},
                                  {"methods", c.evaluation.methods}, {"min_points", min_points}};
      summary = testbed::SummarizeEvaluation(evaluator, run).summary;
    }
  }
  return ToPython(summary).cast<py::dict>();
}

// ---------------------------------------------------------------------------------------------------------------------
// Methods written in Python

// The Python functions registered as methods, by name. A function registered again under its name replaces the
// last; the estimator registry keeps one factory per name, which looks the function up here.
struct PyMethods {
  std::mutex mutex;
  std::map<std::string, std::shared_ptr<py::object>> functions;
};
PyMethods& TheMethods() {
  static PyMethods* m = new PyMethods;  // never destroyed: its functions are dropped at the interpreter's exit
  return *m;
}

// A Python object that may be dropped on any thread: the last owner takes the GIL to release it (and leaks it when
// the interpreter is gone).
std::shared_ptr<py::object> Shared(py::object o) {
  return std::shared_ptr<py::object>(new py::object(std::move(o)), [](py::object* p) {
    if (Py_IsInitialized()) {
      py::gil_scoped_acquire gil;
      delete p;
    }
  });
}

double Field(const py::dict& d, const char* key, bool required, double fallback) {
  if (!d.contains(key)) {
    if (required) throw std::runtime_error(std::string("the answer has no '") + key + "'");
    return fallback;
  }
  return d[key].cast<double>();
}

class PythonEstimator : public estimator::PoseEstimator {
 public:
  explicit PythonEstimator(std::string name) : name_(std::move(name)) {}
  std::string name() const override { return name_; }
  bool reads_range_image() const override { return false; }

 protected:
  estimator::PoseEstimate DoEstimate(const estimator::Cluster& cluster, const estimator::ScanContext&,
                                     estimator::Rng& rng) const override {
    std::shared_ptr<py::object> fn;
    {
      PyMethods& m = TheMethods();
      std::lock_guard<std::mutex> lock(m.mutex);
      fn = m.functions.at(name_);
    }
    const std::uint64_t seed = rng();
    estimator::PoseEstimate e;
    py::gil_scoped_acquire gil;
    try {
      py::array_t<float> pts({static_cast<py::ssize_t>(cluster.points.size()), py::ssize_t{3}});
      auto w = pts.mutable_unchecked<2>();
      for (std::size_t i = 0; i < cluster.points.size(); ++i) {
        for (int k = 0; k < 3; ++k) w(static_cast<py::ssize_t>(i), k) = cluster.points[i][k];
      }
      py::dict info;
      info["sensor_origin"] = py::make_tuple(cluster.sensor_origin.x(), cluster.sensor_origin.y());
      info["ground_z"] = cluster.ground_z;
      info["length"] = cluster.length;
      info["width"] = cluster.width;
      info["seed"] = seed;
      const py::object answer = (*fn)(pts, info);
      if (answer.is_none()) {
        e.status = estimator::Status::kNotVisible;
        e.reason = "the method returned None";
        return e;
      }
      if (!py::isinstance<py::dict>(answer)) throw std::runtime_error("expected a dict with x, y, yaw, got " +
                                                                       py::str(answer.get_type().attr("__name__"))
                                                                           .cast<std::string>());
      const py::dict d = answer.cast<py::dict>();
      e.pose.x = Field(d, "x", true, 0);
      e.pose.y = Field(d, "y", true, 0);
      e.pose.yaw = estimator::WrapHalfPi(Field(d, "yaw", true, 0));
      e.score = Field(d, "score", false, 0);
      if (d.contains("length") || d.contains("width")) {
        e.has_size = true;
        e.length = Field(d, "length", true, 0);
        e.width = Field(d, "width", true, 0);
      }
      if (!std::isfinite(e.pose.x) || !std::isfinite(e.pose.y) || !std::isfinite(e.pose.yaw)) {
        throw std::runtime_error("x, y and yaw must be finite");
      }
      e.status = estimator::Status::kOk;
      return e;
    } catch (py::error_already_set& err) {  // with the GIL held: the Python error is read and dropped here
      throw std::runtime_error(name_ + ": " + err.what());
    } catch (const py::cast_error& err) {
      throw std::runtime_error(name_ + ": " + err.what());
    }
  }

 private:
  std::string name_;
};

void RegisterMethod(const std::string& name, const py::object& fn) {
  if (!PyCallable_Check(fn.ptr())) throw py::type_error("register_method: fn must be callable");
  if (name.empty() || name.rfind("exec:", 0) == 0 || name.rfind("track:", 0) == 0 || name.find(',') != std::string::npos) {
    throw py::value_error("register_method: '" + name + "' cannot name a method (empty, a comma, or exec:/track:)");
  }
  PyMethods& m = TheMethods();
  {
    std::lock_guard<std::mutex> lock(m.mutex);
    if (m.functions.count(name) == 0) {
      const auto names = estimator::EstimatorNames();
      if (std::find(names.begin(), names.end(), name) != names.end()) {
        throw py::value_error("register_method: '" + name + "' is a built-in or C++ method's name");
      }
    }
    m.functions[name] = Shared(fn);
  }
  estimator::RegisterEstimator(name, [name](const estimator::EstimatorParams&) {
    return std::make_unique<PythonEstimator>(name);
  });
}

}  // namespace
}  // namespace velopose::python

PYBIND11_MODULE(_velopose, m) {
  using namespace velopose;
  m.doc() = "velopose's C++ core: vehicle pose estimation from Velodyne points (import velopose, not this module)";
  m.attr("__version__") = VELOPOSE_VERSION;

  // Errors
  py::register_exception<io::InputError>(m, "InputError", PyExc_ValueError);
  py::register_exception<sim::SumoError>(m, "SumoError", PyExc_RuntimeError);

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

  // The testbed
  PYBIND11_NUMPY_DTYPE(sim::ScanPoint, x, y, z, intensity, ring, time, label);
  py::class_<python::PyFrame>(m, "Frame", "One scan of a scenario: its points, its labels and the sensor's pose.")
      .def_readonly("index", &python::PyFrame::index, "The frame's number, from 0 (the run folder's NNNNNN).")
      .def_readonly("time", &python::PyFrame::time, "The world's clock at the spin's start [s].")
      .def_readonly("points", &python::PyFrame::points,
                    "The points in firing order as one structured array with the PCD's fields: x, y, z (float32 "
                    "[m], sensor frame at the point's firing time), intensity (float32, 0-255), ring (uint16, 0 = "
                    "lowest laser), time (float32 [s] since the spin's start), label (uint32, 0 ground and scenery, "
                    "else the vehicle's id). points[['x', 'y', 'z']] or numpy.stack([points['x'], points['y'], "
                    "points['z']], 1) for an (N, 3) array.")
      .def_property_readonly("labels", &python::PyFrame::Labels,
                             "The frame's ground truth as the labels JSON has it (docs/formats.md): frame, "
                             "time_start, time_end, sensor_pose_world, sensor_pose_end_world, objects (each vehicle's "
                             "id, type, pose, size, points, occlusion, velocity).")
      .def_property_readonly(
          "ego_pose", [](const python::PyFrame& f) { return python::PoseDict(f.truth.sensor_pose_world); },
          "The sensor's pose in the world at the spin's start: {x, y, z [m], yaw [rad]}.")
      .def_property_readonly(
          "ego_pose_end", [](const python::PyFrame& f) { return python::PoseDict(f.truth.sensor_pose_end_world); },
          "The sensor's pose in the world at the spin's end.")
      .def("__repr__", [](const python::PyFrame& f) {
        return "<velopose.Frame " + std::to_string(f.index) + ": " + std::to_string(f.points.shape(0)) + " points, " +
               std::to_string(f.truth.objects.size()) + " vehicles>";
      });
  py::class_<python::PyScenario>(m, "Scenario", R"doc(A scenario played frame by frame, as `velopose simulate` plays it.

Scenario(scenario_dir, seed=None, return_model=None, body=None, frames=None, threads=0)

scenario_dir: a scenario folder (holds scenario.yaml), e.g. "scenarios/crossroads".
seed: SUMO's and the sensor noise's seed, 0-2147483647 (None: the scenario's). The same seed gives the same bytes
  as `velopose simulate --seed SEED`, on any number of threads.
return_model: "ideal" or "calibrated" (None: the scenario's sensor.return_model).
body: "shaped", "box", or a class (sedan, hatchback, van, truck, bus) for every vehicle (None: the scenario's).
frames: the number of scans (None: the scenario's).
threads: ray-casting threads, 0 = every core.

Iterate it for its Frames; each frame's ray casting runs without the GIL. libsumo runs one SUMO simulation per
process: close() a scenario with traffic (or use it in a `with` block) before opening the next (SumoError
otherwise). Raises velopose.InputError for a bad scenario or option (the command line's message), SumoError when
SUMO fails.)doc")
      .def(py::init<const py::object&, const py::object&, const py::object&, const py::object&, const py::object&,
                    int>(),
           py::arg("scenario_dir"), py::arg("seed") = py::none(), py::arg("return_model") = py::none(),
           py::arg("body") = py::none(), py::arg("frames") = py::none(), py::arg("threads") = 0)
      .def("__iter__", [](python::PyScenario& s) -> python::PyScenario& { return s; })
      .def("__next__", &python::PyScenario::Next)
      .def("__len__", [](const python::PyScenario& s) { return s.Get().frames(); },
           "The frames asked (fewer come when the ego leaves the network).")
      .def("__enter__", [](python::PyScenario& s) -> python::PyScenario& { return s; })
      .def("__exit__", [](python::PyScenario& s, const py::args&) { s.Close(); })
      .def("close", &python::PyScenario::Close, "Ends the simulation (SUMO included); the scenario gives no more frames.")
      .def_property_readonly("name", [](const python::PyScenario& s) { return s.Get().config().name; })
      .def_property_readonly("seed", [](const python::PyScenario& s) { return s.Get().seed(); })
      .def_property_readonly("frames", [](const python::PyScenario& s) { return s.Get().frames(); },
                             "The frames asked.")
      .def_property_readonly("ego_left", [](const python::PyScenario& s) { return s.Get().ego_left(); },
                             "True once the ego has left the network (the frames ended early).")
      .def_property_readonly("return_model",
                             [](const python::PyScenario& s) { return sim::ToString(s.Get().config().return_model); })
      .def_property_readonly("bodies", [](const python::PyScenario& s) { return io::BodiesOf(s.Get().config()); },
                             "The bodies by vehicle type, as run.json records them.");
  m.def("evaluate", &python::Evaluate, py::arg("scenario_dir"), py::arg("methods") = py::none(),
        py::arg("frames") = py::none(), py::arg("out") = py::none(), py::arg("seed") = py::none(),
        py::arg("return_model") = py::none(), py::arg("body") = py::none(), py::arg("segmentation") = "oracle",
        py::arg("min_points") = 10, py::arg("params") = py::none(), py::arg("threads") = 0,
        py::arg("overwrite") = false, py::arg("timing") = true, py::arg("progress") = py::none(),
        R"doc(The closed loop of `velopose evaluate`: simulate, segment, estimate with each method, score; the summary.

scenario_dir, seed, return_model, body, frames, threads: as Scenario's.
methods: method names (None: evaluate's default list): built-in ones, registered ones (register_method),
  exec:PROGRAM, track:METHOD.
out: None (nothing written; the summary only) or a run folder to write as `velopose evaluate --out` does
  (summary.json, objects.csv, report.md, plots/, records/); overwrite=True replaces an earlier evaluate run there.
segmentation: "oracle" (each vehicle's own points) or "clusters" (ground removal + Euclidean clustering).
min_points: vehicles with fewer points are not estimated.
params: estimator parameters: None, a YAML file's path, or a dict of its shape (as estimate's).
timing: False leaves the wall times out (time_* null): the summary then depends on the inputs alone.
progress: None or a function called after each frame with (frame, frames, estimates so far).

Returns summary.json's content as a dict: {"methods": {NAME: {count, ok, failures, position_error_mean, ...}},
"run": {...}}. The GIL is released while it runs (methods written in Python take it for each estimate).
Raises velopose.InputError, ValueError (an unknown method: the command line's message) and SumoError.)doc");

  // Methods written in Python
  m.def("register_method", &python::RegisterMethod, py::arg("name"), py::arg("fn"),
        R"doc(Make the Python function `fn` a method called `name`, for evaluate(methods=[...]) and estimate(method=...).

fn(points, info) is called for every vehicle: points, the cluster as an (N, 3) float32 array [m] in the sensor frame
(ground removed); info, a dict: sensor_origin (x, y), ground_z (the ground's z under the vehicle, NaN when unknown),
length, width (a recognised size, NaN when none), seed (a seed for fn's own random draws: the same run gives the
same seed). It returns a dict with x, y [m] (box centre) and yaw [rad] (modulo pi), optionally length, width [m] and
score; or None when it cannot see the vehicle (status not_visible). An exception it raises fails that estimate
(status error, the exception's message as reason); the run goes on.

Registering a name again replaces its function. A built-in method's name is refused (ValueError).)doc");
  py::module_::import("atexit").attr("register")(py::cpp_function([]() {
    python::PyMethods& methods = python::TheMethods();
    std::map<std::string, std::shared_ptr<py::object>> dropped;
    {
      std::lock_guard<std::mutex> lock(methods.mutex);
      dropped.swap(methods.functions);
    }
  }));
}
