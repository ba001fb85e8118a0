#include "velopose/testbed/replay.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <tbb/global_control.h>

#include "velopose/eval/kitti_scan.h"
#include "velopose/eval/segmentation.h"
#include "velopose/eval/twin.h"
#include "velopose/io/atomic_file.h"
#include "velopose/io/calibration_yaml.h"
#include "velopose/io/kitti_object.h"
#include "velopose/io/point_cloud.h"
#include "velopose/sim/hdl64e_scanner.h"
#include "velopose/testbed/output_folder.h"

namespace velopose::testbed {
namespace {

namespace fs = std::filesystem;

constexpr int kBins = 720;  // azimuth bins of the ground comparison's mask: 0.5 degrees
int Bin(float x, float y) {
  double a = std::atan2(static_cast<double>(y), static_cast<double>(x));
  if (a < 0) a += 2 * M_PI;
  return std::min(kBins - 1, static_cast<int>(a / (2 * M_PI) * kBins));
}

// --set KEY=VALUE on the return model's parameters and the vehicles' appearance (bands).
void ApplySet(const std::vector<std::string>& set, sim::ReturnModelParams* p, sim::VehicleAppearance* a) {
  for (const std::string& kv : set) {
    const std::size_t eq = kv.find('=');
    const std::string key = kv.substr(0, eq);
    char* end = nullptr;
    const double v = eq == std::string::npos ? 0 : std::strtod(kv.c_str() + eq + 1, &end);
    if (eq == std::string::npos || end == kv.c_str() + eq + 1 || *end != '\0') {
      throw std::invalid_argument("--set " + kv + ": expected KEY=NUMBER");
    }
    double* field = key == "reflectivity_ref"            ? &p->reflectivity_ref
                    : key == "range_ref"                 ? &p->range_ref
                    : key == "fading_sigma"              ? &p->fading_sigma
                    : key == "incidence_exponent"        ? &p->incidence_exponent
                    : key == "ground_incidence_exponent" ? &p->ground_incidence_exponent
                    : key == "upper_block_gain"          ? &p->upper_block_gain
                    : key == "lower_block_gain"          ? &p->lower_block_gain
                    : key == "glass_return_probability"  ? &p->glass_return_probability
                    : key == "cabin_depth"               ? &p->cabin_depth
                    : key == "asphalt"                   ? &p->materials.asphalt
                    : key == "trim"                      ? &p->materials.trim
                    : key == "glass"                     ? &p->materials.glass
                    : key == "glass_from"                ? &a->glass_from
                    : key == "glass_to"                  ? &a->glass_to
                    : key == "trim_to"                   ? &a->trim_to
                                                         : nullptr;
    if (field == nullptr) throw std::invalid_argument("--set " + kv + ": unknown key " + key);
    *field = v;
  }
  std::string error;
  if (!p->Validate(&error) || !a->Validate(&error)) throw std::invalid_argument("--set: " + error);
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// Per ring and azimuth bin: 0 no return, 1 ground returns only, 2 another return.
using RingBins = std::vector<std::vector<std::uint8_t>>;
using RingCounts = std::vector<std::vector<std::uint32_t>>;  // ground returns per ring and bin

// A point is ground when it lies within 0.2 m of the frame's ground plane, or 1 % of its range
// beyond 20 m (real roads bend away from one plane by decimetres at 50 m).
bool OnGround(const eval::GroundPlane& plane, const Eigen::Vector3f& p) {
  const double r = std::hypot(p.x(), p.y());
  return std::abs(plane.Height(p)) <= std::max(0.2, 0.01 * r);
}

RingBins Classify(const std::vector<Eigen::Vector3f>& xyz, const std::vector<int>& ring, const eval::GroundPlane& plane,
                  RingCounts* ground) {
  RingBins b(64, std::vector<std::uint8_t>(kBins, 0));
  ground->assign(64, std::vector<std::uint32_t>(kBins, 0));
  for (std::size_t i = 0; i < xyz.size(); ++i) {
    if (ring[i] < 0 || ring[i] >= 64) continue;
    const std::size_t r = static_cast<std::size_t>(ring[i]), k = static_cast<std::size_t>(Bin(xyz[i].x(), xyz[i].y()));
    const bool g = OnGround(plane, xyz[i]);
    b[r][k] = std::max<std::uint8_t>(b[r][k], g ? 1 : 2);
    (*ground)[r][k] += g;
  }
  return b;
}

// The firings per revolution the real scan implies: 360 degrees over the median azimuth step
// between consecutive points of a ring (KITTI's unit spins a little faster than 10 Hz).
double FiringsPerRevolution(const std::vector<Eigen::Vector3f>& xyz, const std::vector<int>& ring) {
  std::vector<double> steps;
  for (std::size_t i = 1; i < xyz.size(); ++i) {
    if (ring[i] != ring[i - 1]) continue;
    const double d = std::atan2(xyz[i].y(), xyz[i].x()) - std::atan2(xyz[i - 1].y(), xyz[i - 1].x());
    if (d > 0 && d < 0.5 * M_PI / 180) steps.push_back(d);
  }
  const double m = Median(steps);
  return m > 0 ? 2 * M_PI / m : 2083.0;
}

// Everything replay-kitti keeps of one frame.
struct FrameReplay {
  nlohmann::json json;  // sensor height, spin rate, rings
  std::string text;     // replay.txt's part
};

// The world of a frame's labelled cars, under the return model of `params`.
struct Replica {
  sim::WorldState state;
  std::vector<double> paints;
};

Replica BuildReplica(const ReplayOptions& o, const std::vector<io::KittiCarCluster>& cars, sim::ReturnModelKind kind,
                     const sim::Hdl64eParams& params, const sim::VehicleAppearance& appearance,
                     const io::PointCloud& cloud, const eval::GroundPlane& plane) {
  const std::vector<double>* intensity = cloud.Field("intensity");
  Replica r;
  for (std::size_t k = 0; k < cars.size(); ++k) {
    const io::KittiCarCluster& c = cars[k];
    sim::VehicleBox v;
    v.id = static_cast<std::uint32_t>(k + 1);
    v.type = c.label.type;
    v.length = c.box.length;
    v.width = c.box.width;
    v.height = c.box.height;
    v.pose = {c.box.x, c.box.y, c.box.yaw};
    v.glass_from = appearance.glass_from;
    v.glass_to = appearance.glass_to;
    v.trim_to = appearance.trim_to;
    v.body = o.body == "box" ? sim::BodyShape::kBox
                             : sim::BodyShapeFor("", c.label.type, c.box.length, c.box.width, c.box.height);
    if (o.paint == "auto" && kind == sim::ReturnModelKind::kIdeal) {
      v.reflectivity = sim::VehicleBox{}.reflectivity;  // the ideal model's vehicle
    } else if (o.paint == "auto" || o.paint == "median") {
      v.reflectivity = sim::MedianPaintReflectivity(appearance);  // a typical car of the type
    } else if (o.paint == "intensity") {
      // The car's colour from the real scan: the median intensity of its points against that of
      // the ground around it (the same range, so the unit's range compensation cancels), times
      // the asphalt's reflectivity; the type's median paint when either is missing.
      std::vector<double> on_car, on_ground;
      const double reach = 0.5 * std::max(c.box.length, c.box.width) + 3.0;
      for (std::size_t i = 0; intensity != nullptr && i < cloud.xyz.size(); ++i) {
        const Eigen::Vector3f& q = cloud.xyz[i];
        if (io::InKittiBox(c.box, q, o.grow, o.above_bottom)) {
          on_car.push_back((*intensity)[i]);
        } else if (OnGround(plane, q) && std::hypot(q.x() - c.box.x, q.y() - c.box.y) <= reach) {
          on_ground.push_back((*intensity)[i]);
        }
      }
      const double g = Median(on_ground), m = Median(on_car);
      v.reflectivity = g > 0 && on_car.size() >= 5
                           ? std::clamp(params.returns.materials.asphalt * m / g, 0.03, 0.9)
                           : sim::MedianPaintReflectivity(appearance);
    } else if (o.paint == "palette") {
      v.reflectivity = sim::PaintReflectivity(appearance, v.id, o.seed);
    } else {
      v.reflectivity = std::strtod(o.paint.c_str(), nullptr);  // checked by RunReplay
    }
    r.paints.push_back(v.reflectivity);
    r.state.vehicles.push_back(v);
  }
  return r;
}

// The replica of a frame: the sensor set up as the real scan implies, its spin of the labelled
// cars (written to OUT/sim/NAME.bin with --keep-scans).
struct ReplicaSpin {
  sim::Hdl64eParams params;
  std::unique_ptr<sim::Hdl64eModel> model;
  Replica replica;
  std::vector<Eigen::Vector3f> xyz;  // the spin's points, in the sensor frame as KITTI's are
  std::vector<int> ring;
};

ReplicaSpin SpinReplica(const ReplayOptions& o, const io::KittiFrame& f, const std::vector<io::KittiCarCluster>& cars, sim::ReturnModelKind kind,
                        const sim::Hdl64eCalibration& calibration, const io::PointCloud& cloud,
                        const eval::GroundPlane& plane, double firings) {
  ReplicaSpin r;
  sim::Hdl64eParams& params = r.params;
  params.mount_height = -plane.c;
  // The spin rate the frame implies (its firing rate is the spec's).
  params.rate_hz = std::clamp(params.firing_rate_hz / firings, 5.0, 15.0);
  params.motion = false;
  params.returns.kind = kind;
  sim::VehicleAppearance appearance;
  ApplySet(o.set, &params.returns, &appearance);
  r.model = std::make_unique<sim::Hdl64eModel>(calibration, params);
  sim::StaticWorld world;
  if (kind == sim::ReturnModelKind::kCalibrated) world.ground_reflectivity = params.returns.materials.asphalt;
  r.replica = BuildReplica(o, cars, kind, params, appearance, cloud, plane);
  sim::Hdl64eScanner scanner(*r.model, world);
  const sim::Scan scan = scanner.Spin(r.replica.state, r.replica.state, o.seed, 0, o.threads);
  r.xyz.resize(scan.points.size());
  r.ring.resize(scan.points.size());
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    // The scan is in the sensor frame at z = 0; KITTI's origin is the sensor as well.
    r.xyz[i] = {scan.points[i].x, scan.points[i].y, scan.points[i].z};
    r.ring[i] = scan.points[i].ring;
  }
  if (o.keep_scans) {
    io::PointCloud simulated;
    simulated.xyz = r.xyz;
    simulated.field_names = {"intensity"};
    simulated.field_values.assign(1, std::vector<double>(scan.points.size()));
    for (std::size_t i = 0; i < scan.points.size(); ++i) simulated.field_values[0][i] = scan.points[i].intensity / 255.0;
    const fs::path file = fs::path(o.out) / "sim" / (f.name + ".bin");
    fs::create_directories(file.parent_path());
    io::WriteKittiBin(file.string(), simulated);
  }
  return r;
}

// The real and the replica's clusters of a frame's cars, and which of the replica's points count
// for some car.
struct CarClusters {
  std::vector<eval::LabelledCluster> real, sim;
  std::vector<bool> on_a_car;
};

// Per car: the real and simulated points inside the same (grown, cut) box; a simulated point
// counts only where the real scan's return on its laser and azimuth is not nearer than the car.
// Appends each car to `twin` and its lines to `text`.
CarClusters CompareCars(const ReplayOptions& o, const io::KittiFrame& f, int record_frame,
                        const std::vector<io::KittiCarCluster>& cars, const io::PointCloud& cloud,
                        const ReplicaSpin& spin, const eval::RingReturns& real_returns,
                        const eval::ScanGround& real_ground, const eval::ScanGround& sim_ground,
                        std::vector<eval::TwinCar>* twin, std::ostringstream* text) {
  const std::vector<Eigen::Vector3f>& sim_xyz = spin.xyz;
  char line[256];
  CarClusters out;
  out.on_a_car.assign(sim_xyz.size(), false);
  for (std::size_t k = 0; k < cars.size(); ++k) {
    const io::KittiCarCluster& car = cars[k];
    eval::TwinCar t;
    t.frame = f.name;
    t.record_frame = record_frame;
    t.label = car.label_index;
    t.track_id = car.label.track_id;
    t.type = car.label.type;
    t.range = std::hypot(car.box.x, car.box.y);
    t.paint = spin.replica.paints[k];
    t.real = car.points.size();
    auto band = [&](const Eigen::Vector3f& p) {
      return static_cast<std::size_t>(std::clamp(static_cast<int>((p.z() - car.box.z_bottom) / car.box.height * 10), 0, 9));
    };
    for (const Eigen::Vector3f& p : car.points) ++t.real_by_height[band(p)];
    std::vector<Eigen::Vector3f> seen;
    for (std::size_t i = 0; i < sim_xyz.size(); ++i) {
      if (!io::InKittiBox(car.box, sim_xyz[i], o.grow, o.above_bottom)) continue;
      ++t.sim_all;
      if (eval::HiddenByRealScan(real_returns, spin.ring[i], sim_xyz[i], car.box, o.grow)) continue;
      seen.push_back(sim_xyz[i]);
      out.on_a_car[i] = true;
      ++t.sim_by_height[band(sim_xyz[i])];
    }
    t.sim = seen.size();
    std::snprintf(line, sizeof line, "%d  %d  %s  %.1f  %.2f  %zu  %zu  %zu  %.2f\n", car.label_index,
                  car.label.track_id, car.label.type.c_str(), t.range, t.paint, t.real, t.sim, t.sim_all, t.ratio());
    *text << line << "   by tenth of the height, real:";
    for (int b : t.real_by_height) *text << " " << b;
    *text << "; simulated:";
    for (int b : t.sim_by_height) *text << " " << b;
    *text << "\n";
    out.real.push_back(eval::KittiCluster(car, f, car.points, cloud.xyz, real_ground));
    out.sim.push_back(eval::KittiCluster(car, f, seen, sim_xyz, sim_ground));
    t.object_id = out.real.back().truth.id;
    twin->push_back(std::move(t));
  }
  return out;
}

// The replica's obstacles: the real scan's off the labelled cars (the scene the replica does not
// model), and the replica's own points on the cars.
std::vector<Eigen::Vector3f> ReplicaObstacles(const ReplayOptions& o, const std::vector<io::KittiCarCluster>& cars,
                                              const eval::ScanGround& real_ground, const ReplicaSpin& spin,
                                              const std::vector<bool>& on_a_car) {
  std::vector<Eigen::Vector3f> obstacles;
  for (const Eigen::Vector3f& p : real_ground.obstacles) {
    bool on_car = false;
    for (const io::KittiCarCluster& car : cars) on_car = on_car || io::InKittiBox(car.box, p, o.grow, 0.0);
    if (!on_car) obstacles.push_back(p);
  }
  for (std::size_t i = 0; i < spin.xyz.size(); ++i) {
    if (on_a_car[i]) obstacles.push_back(spin.xyz[i]);
  }
  return obstacles;
}

// Per ring: ground returns in the 0.5-degree azimuth bins where the real ground is in view:
// the real ring returned from nothing but the ground there, and the ring below it returned
// from the ground on the same bearing. That leaves out what the empty world cannot show:
// buildings, parked and labelled cars, the recording car's own shadow and its antenna masts,
// which hide a bearing on consecutive rings, while a ring's own drop-outs stay in. The rings'
// lines go to `text`; returns them as JSON.
nlohmann::json CompareGroundRings(const ReplayOptions& o, const io::PointCloud& cloud, const std::vector<int>& ring,
                                  const eval::GroundPlane& plane, const ReplicaSpin& spin, std::ostringstream* text) {
  const double height = -plane.c;
  eval::GroundPlane flat;
  flat.found = true;
  flat.c = -height;
  RingCounts real_count, sim_count;
  const RingBins real = Classify(cloud.xyz, ring, plane, &real_count);
  Classify(spin.xyz, spin.ring, flat, &sim_count);
  *text << "ring  elevation_deg  ground_range_m  open_bins  real_ground  sim_ground  ratio\n";
  char line[256];
  nlohmann::json jrings = nlohmann::json::array();
  for (const sim::Beam& b : spin.model->beams()) {
    const std::size_t r = static_cast<std::size_t>(b.ring);
    const double ground_range = b.elevation < 0 ? height / std::tan(-b.elevation) : INFINITY;
    std::size_t open = 0, real_ground_returns = 0, sim_ground_returns = 0;
    for (std::size_t k = 0; k < static_cast<std::size_t>(kBins); ++k) {
      // Open: the real ring hit nothing but ground here, and the next lower ring (nearer ground
      // on the same bearing) returned from the ground, so nothing stands in front.
      if (real[r][k] == 2 || (r == 0 ? real[r][k] != 1 : real[r - 1][k] != 1)) continue;
      ++open;
      real_ground_returns += real_count[r][k];
      sim_ground_returns += sim_count[r][k];
    }
    const bool compared = ground_range <= o.max_ground_range;
    const double ratio = real_ground_returns > 0
                             ? static_cast<double>(sim_ground_returns) / static_cast<double>(real_ground_returns)
                             : 0.0;
    std::snprintf(line, sizeof line, "%zu  %.2f  %.1f  %zu  %zu  %zu  %.2f%s\n", r, b.elevation * 180 / M_PI,
                  std::isfinite(ground_range) ? ground_range : -1.0, open, real_ground_returns, sim_ground_returns,
                  ratio, compared ? "" : "  (not compared)");
    *text << line;
    jrings.push_back({{"ring", r}, {"elevation_deg", b.elevation * 180 / M_PI},
                      {"ground_range", std::isfinite(ground_range) ? ground_range : -1.0}, {"open_bins", open},
                      {"real", real_ground_returns}, {"sim", sim_ground_returns}, {"ratio", ratio},
                      {"compared", compared}});
  }
  return jrings;
}

// One frame: the replica's spin, the counts per car and ring, and both clusters of every car into the
// evaluators. Appends the frame's cars to `twin`. A scan that is not a whole HDL-64E spin in KITTI's
// order (not 64 rings by its azimuth wraps: a truncated file) is skipped: nullopt, the reason in *skipped.
std::optional<FrameReplay> ReplayFrame(const ReplayOptions& o, const io::KittiRoot& root, const io::KittiFrame& f, std::size_t index,
                        sim::ReturnModelKind kind, const sim::Hdl64eCalibration& calibration, eval::Evaluator* real_eval,
                        eval::Evaluator* sim_eval, std::vector<eval::TwinCar>* twin, std::string* skipped) {
  const io::PointCloud cloud = io::ReadKittiBin(root.VelodynePath(f));
  const std::vector<io::KittiCarCluster> cars = io::KittiFrameCars(root, f, cloud.xyz, o.types, o.grow, o.above_bottom);
  int real_rings = 0;
  const std::vector<int> ring = io::KittiRings(cloud.xyz, &real_rings);
  if (real_rings != 64) {
    *skipped = root.VelodynePath(f) + ": has " + std::to_string(real_rings) + " rings by its azimuth wraps (" +
               std::to_string(cloud.xyz.size()) + " points), not 64: not a whole HDL-64E scan in KITTI's order";
    return std::nullopt;
  }
  // The ground plane of the real scan: the sensor's height above it is the simulated mount height.
  std::vector<sim::ScanPoint> pts(cloud.xyz.size());
  for (std::size_t i = 0; i < pts.size(); ++i) pts[i] = {cloud.xyz[i].x(), cloud.xyz[i].y(), cloud.xyz[i].z(), 0.f, 0, 0.f, 0};
  estimator::Rng rng(o.seed);
  eval::GroundFilterParams gp;
  const eval::GroundPlane plane = eval::FitGround(pts, gp, rng);
  if (!plane.found) throw io::InputError(root.VelodynePath(f) + ": no ground plane found");
  const double height = -plane.c;
  const double firings = FiringsPerRevolution(cloud.xyz, ring);
  const ReplicaSpin spin = SpinReplica(o, f, cars, kind, calibration, cloud, plane, firings);

  const eval::RingReturns real_returns(cloud.xyz, ring, 64, 2 * M_PI / firings);
  const int record_frame = eval::KittiRecordFrame(f, index);
  const eval::ScanGround real_ground =
      eval::FitScanGround(cloud.xyz, eval::EstimateSeed(o.seed, record_frame, 0xFFFFFFFFu, 254));
  const eval::ScanGround sim_ground =
      eval::FitScanGround(spin.xyz, eval::EstimateSeed(o.seed, record_frame, 0xFFFFFFFFu, 253));
  std::ostringstream text;
  char line[256];
  std::snprintf(line, sizeof line,
                "frame %s, sensor %.3f m above the ground, %.0f firings per revolution (%.2f Hz), return model %s, "
                "body %s\n",
                f.name.c_str(), height, firings, spin.params.rate_hz, o.return_model.c_str(), o.body.c_str());
  text << line << "car  track  type  range_m  paint  real  sim  sim_without_real_occluders  ratio\n";
  const CarClusters clusters =
      CompareCars(o, f, record_frame, cars, cloud, spin, real_returns, real_ground, sim_ground, twin, &text);
  real_eval->AddClusters(clusters.real, real_ground.obstacles, real_ground.sensor_height, o.seed, record_frame);
  sim_eval->AddClusters(clusters.sim, ReplicaObstacles(o, cars, real_ground, spin, clusters.on_a_car),
                        sim_ground.sensor_height, o.seed, record_frame);
  const nlohmann::json jrings = CompareGroundRings(o, cloud, ring, plane, spin, &text);
  FrameReplay fr;
  fr.json = {{"frame", f.name}, {"sensor_height", height}, {"firings_per_revolution", firings},
             {"rate_hz", spin.params.rate_hz}, {"cars", cars.size()}, {"rings", jrings}};
  fr.text = text.str();
  return fr;
}

// The options checked before any file is read; the return model they name.
sim::ReturnModelKind CheckReplayOptions(const ReplayOptions& o) {
  sim::ReturnModelKind kind;
  if (!sim::ParseReturnModelKind(o.return_model, &kind)) {
    throw std::invalid_argument("--return-model must be ideal or calibrated (got " + o.return_model + ")");
  }
  {  // bad --set values fail before any file is read
    sim::ReturnModelParams p;
    sim::VehicleAppearance a;
    ApplySet(o.set, &p, &a);
  }
  if (o.paint != "auto" && o.paint != "median" && o.paint != "intensity" && o.paint != "palette") {
    char* end = nullptr;
    const double r = std::strtod(o.paint.c_str(), &end);
    if (end == o.paint.c_str() || *end != '\0' || !(r > 0 && r <= 1)) {
      throw std::invalid_argument("--paint must be auto, intensity, median, palette or a reflectivity in (0, 1] (got " +
                                  o.paint + ")");
    }
  }
  return kind;
}

// run.json while the run runs.
nlohmann::json ReplayRunJson(const ReplayOptions& o, const io::KittiRoot& root, const std::vector<io::KittiFrame>& frames,
                             const EvaluationOptions& eo) {
  std::vector<std::string> names;
  for (const io::KittiFrame& f : frames) names.push_back(f.name);
  return {{"command", "replay-kitti"}, {"root", fs::absolute(o.root).string()},
          {"layout", root.layout() == io::KittiLayout::kTracking ? "tracking" : "object"},
          {"frames", names}, {"types", o.types}, {"grow", o.grow}, {"above_bottom", o.above_bottom},
          {"return_model", o.return_model}, {"body", o.body}, {"calibration", o.calibration},
          {"paint", o.paint}, {"set", o.set}, {"methods", eo.methods}, {"min_points", eo.min_points},
          {"seed", o.seed}, {"status", "running"}};
}

}  // namespace

ReplayResult RunReplay(const ReplayOptions& o, const ReplayProgress& progress) {
  const auto t_begin = std::chrono::steady_clock::now();
  fs::path run_file;  // once written: a failure after it marks the run failed
  nlohmann::json run_started;
  try {
    const sim::ReturnModelKind kind = CheckReplayOptions(o);
    EvaluationOptions eo = o.eval;
    if (eo.methods.empty()) eo.methods = estimator::EstimatorNames();
    eval::Evaluator real_eval(MakeEvaluatorParams(eo)), sim_eval(MakeEvaluatorParams(eo));  // bad methods fail first
    const eval::TwinParams twin_params;
    const io::KittiRoot root(o.root);
    const std::vector<io::KittiFrame> frames = root.Select(o.frames);
    const sim::Hdl64eCalibration calibration = io::LoadCalibration(o.calibration);
    const fs::path out(o.out);
    // After the options and the root have been checked.
    const OutputFolder folder{out, "replay-kitti", {"run.json", "replay.txt", "twin.json", "report.md", "plots", "sim"}};
    ClaimOutputFolder(folder, CheckOutputFolder(folder, o.overwrite, "pass --overwrite to replace it"));
    nlohmann::json run = ReplayRunJson(o, root, frames, eo);
    io::WriteFileAtomically((out / "run.json").string(), run.dump(1) + "\n");
    run_file = out / "run.json";
    run_started = run;
    std::optional<tbb::global_control> limit;
    if (o.threads > 0) limit.emplace(tbb::global_control::max_allowed_parallelism, o.threads);

    std::vector<eval::TwinCar> cars;
    nlohmann::json jframes = nlohmann::json::array(), jskipped = nlohmann::json::array();
    std::string text;
    for (std::size_t k = 0; k < frames.size(); ++k) {
      const std::size_t before = cars.size();
      std::string skipped;
      std::optional<FrameReplay> fr =
          ReplayFrame(o, root, frames[k], k, kind, calibration, &real_eval, &sim_eval, &cars, &skipped);
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_begin).count();
      if (!fr) {
        jskipped.push_back({{"frame", frames[k].name}, {"reason", skipped}});
        if (progress) progress(frames[k].name, k, frames.size(), 0, seconds, skipped);
        continue;
      }
      text += fr->text;
      jframes.push_back(std::move(fr->json));
      if (progress) progress(frames[k].name, k, frames.size(), cars.size() - before, seconds, "");
    }
    run["skipped"] = jskipped;
    if (jframes.empty()) {
      run["status"] = "failed";
      io::WriteFileAtomically((out / "run.json").string(), run.dump(1) + "\n");
      throw io::InputError(o.root + ": no frame could be replayed (every one skipped)");
    }
    eval::AttachEstimates(&cars, real_eval.records(), sim_eval.records(), eo.methods);
    const eval::TwinSummary summary = eval::SummarizeTwin(cars, eo.methods, twin_params);
    run["status"] = "complete";
    run["cars"] = cars.size();
    run["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_begin).count();
    io::WriteFileAtomically((out / "replay.txt").string(), text);
    io::WriteFileAtomically((out / "twin.json").string(), eval::TwinJson(cars, summary, jframes, run).dump(1) + "\n");
    ReplayResult result;
    std::string why;
    if (!eval::WriteTwinPlots((out / "plots").string(), cars, summary, &why)) result.warnings.push_back("no plots: " + why);
    const std::string title = "velopose replay-kitti " + o.root;
    eval::WriteTwinReport((out / "report.md").string(), title, cars, summary, run);
    io::WriteFileAtomically((out / "run.json").string(), run.dump(1) + "\n");
    result.title = title;
    result.frames = jframes.size();
    result.skipped = jskipped.size();
    result.cars = cars.size();
    result.report = out / "report.md";
    result.tables = eval::TwinTables(summary);
    result.run = run;
    return result;
  } catch (const std::exception& e) {
    if (!run_file.empty()) MarkRunFailed(run_file, run_started, e.what());
    throw;
  }
}


}  // namespace velopose::testbed
