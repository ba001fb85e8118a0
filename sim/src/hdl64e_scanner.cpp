// Hdl64eScanner and EmbreeScene: the only file that includes Embree.
//
// Embree lifecycle (as in Embree's tutorials/minimal): one device with an error callback that
// records the first error; a static scene (ground, static boxes, buildings) built once; one unit
// box mesh in its own scene, instanced once per vehicle with two time steps (spin start and end)
// so that a ray's `time` places every vehicle where it was when that ray fired.
#include "velopose/sim/hdl64e_scanner.h"

#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

namespace velopose::sim {
namespace {

// Counter-based random numbers: a draw depends only on the seed and the ray's index, never on
// which thread traced it or in what order.
inline std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
inline double Unit(std::uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }

// The unit box of every vehicle: [-1/2, 1/2] x [-1/2, 1/2] x [0, 1], two triangles per face.
// Faces in order +x, -x, +y, -y, +z, -z: face = primID / 2.
constexpr float kBoxVertices[8][3] = {{-0.5f, -0.5f, 0.f}, {0.5f, -0.5f, 0.f}, {0.5f, 0.5f, 0.f}, {-0.5f, 0.5f, 0.f},
                                      {-0.5f, -0.5f, 1.f}, {0.5f, -0.5f, 1.f}, {0.5f, 0.5f, 1.f}, {-0.5f, 0.5f, 1.f}};
constexpr unsigned kBoxTriangles[12][3] = {{1, 2, 6}, {1, 6, 5}, {0, 4, 7}, {0, 7, 3}, {3, 7, 6}, {3, 6, 2},
                                           {0, 1, 5}, {0, 5, 4}, {4, 5, 6}, {4, 6, 7}, {0, 3, 2}, {0, 2, 1}};
constexpr double kBoxNormals[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};

struct Mesh {
  std::vector<float> vertices;   // x y z
  std::vector<unsigned> indices;  // 3 per triangle
  std::vector<float> reflectivity;  // per triangle
  void AddTriangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, double refl) {
    const unsigned base = static_cast<unsigned>(vertices.size() / 3);
    for (const Eigen::Vector3d* p : {&a, &b, &c}) {
      vertices.insert(vertices.end(), {static_cast<float>(p->x()), static_cast<float>(p->y()), static_cast<float>(p->z())});
    }
    indices.insert(indices.end(), {base, base + 1, base + 2});
    reflectivity.push_back(static_cast<float>(refl));
  }
  void AddPrism(const std::vector<Eigen::Vector2d>& polygon, double height, double refl);
};

double SignedArea(const std::vector<Eigen::Vector2d>& p) {
  double a = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto& u = p[i];
    const auto& v = p[(i + 1) % p.size()];
    a += u.x() * v.y() - v.x() * u.y();
  }
  return 0.5 * a;
}

// Ear clipping of a simple polygon (counter-clockwise): triangles as index triples.
std::vector<std::array<std::size_t, 3>> Triangulate(const std::vector<Eigen::Vector2d>& p) {
  std::vector<std::array<std::size_t, 3>> out;
  std::vector<std::size_t> idx(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) idx[i] = i;
  auto cross = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
    return (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
  };
  std::size_t guard = 0;
  while (idx.size() > 3 && guard++ < 10 * p.size() * p.size()) {
    bool clipped = false;
    for (std::size_t k = 0; k < idx.size(); ++k) {
      const std::size_t a = idx[(k + idx.size() - 1) % idx.size()], b = idx[k], c = idx[(k + 1) % idx.size()];
      if (cross(p[a], p[b], p[c]) <= 0) continue;  // reflex or degenerate
      bool inside = false;
      for (std::size_t j : idx) {
        if (j == a || j == b || j == c) continue;
        if (cross(p[a], p[b], p[j]) >= 0 && cross(p[b], p[c], p[j]) >= 0 && cross(p[c], p[a], p[j]) >= 0) {
          inside = true;
          break;
        }
      }
      if (inside) continue;
      out.push_back({a, b, c});
      idx.erase(idx.begin() + static_cast<std::ptrdiff_t>(k));
      clipped = true;
      break;
    }
    if (!clipped) break;  // not simple: leave the rest open (walls still stand)
  }
  if (idx.size() == 3) out.push_back({idx[0], idx[1], idx[2]});
  return out;
}

void Mesh::AddPrism(const std::vector<Eigen::Vector2d>& polygon_in, double height, double refl) {
  std::vector<Eigen::Vector2d> polygon = polygon_in;
  if (SignedArea(polygon) < 0) std::reverse(polygon.begin(), polygon.end());
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector2d& u = polygon[i];
    const Eigen::Vector2d& v = polygon[(i + 1) % polygon.size()];
    const Eigen::Vector3d a(u.x(), u.y(), 0), b(v.x(), v.y(), 0), c(v.x(), v.y(), height), d(u.x(), u.y(), height);
    AddTriangle(a, b, c, refl);
    AddTriangle(a, c, d, refl);
  }
  for (const auto& t : Triangulate(polygon)) {
    AddTriangle({polygon[t[0]].x(), polygon[t[0]].y(), height}, {polygon[t[1]].x(), polygon[t[1]].y(), height},
                {polygon[t[2]].x(), polygon[t[2]].y(), height}, refl);
  }
}

void ErrorCallback(void* user, RTCError code, const char* message) {
  auto* first = static_cast<std::string*>(user);
  if (first->empty()) first->assign("Embree error " + std::to_string(static_cast<int>(code)) + ": " + (message ? message : ""));
}

}  // namespace

// Owns the Embree device and scenes. Vehicle instances are pooled: a spin enables as many as
// it needs, sets their two time steps, and disables the rest.
class EmbreeScene {
 public:
  explicit EmbreeScene(const StaticWorld& world) {
    device_ = rtcNewDevice(nullptr);
    if (device_ == nullptr) throw std::runtime_error("Embree: rtcNewDevice failed");
    rtcSetDeviceErrorFunction(device_, ErrorCallback, &error_);
    scene_ = rtcNewScene(device_);
    rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_DYNAMIC);
    rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_LOW);

    // The ground: one big quad at z = 0, its own geometry.
    const double g = world.ground_half_extent;
    Mesh ground;
    ground.AddTriangle({-g, -g, 0}, {g, -g, 0}, {g, g, 0}, world.ground_reflectivity);
    ground.AddTriangle({-g, -g, 0}, {g, g, 0}, {-g, g, 0}, world.ground_reflectivity);
    ground_reflectivity_ = world.ground_reflectivity;
    ground_id_ = Attach(scene_, ground);

    // Static scenery in one mesh: boxes and extruded buildings, reflectivity per triangle.
    for (const StaticBox& b : world.boxes) statics_.AddPrism(Footprint(b.pose, b.length, b.width), b.height, b.reflectivity);
    for (const Building& b : world.buildings) {
      if (b.footprint.size() >= 3) statics_.AddPrism(b.footprint, b.height, b.reflectivity);
    }
    static_id_ = statics_.indices.empty() ? RTC_INVALID_GEOMETRY_ID : Attach(scene_, statics_);

    // The unit box every vehicle instances.
    box_scene_ = rtcNewScene(device_);
    Mesh box;
    for (const auto& t : kBoxTriangles) {
      box.AddTriangle({kBoxVertices[t[0]][0], kBoxVertices[t[0]][1], kBoxVertices[t[0]][2]},
                      {kBoxVertices[t[1]][0], kBoxVertices[t[1]][1], kBoxVertices[t[1]][2]},
                      {kBoxVertices[t[2]][0], kBoxVertices[t[2]][1], kBoxVertices[t[2]][2]}, 1.0);
    }
    Attach(box_scene_, box);
    rtcCommitScene(box_scene_);
    Check();
  }

  ~EmbreeScene() {
    for (RTCGeometry g : instances_) rtcReleaseGeometry(g);
    rtcReleaseScene(box_scene_);
    rtcReleaseScene(scene_);
    rtcReleaseDevice(device_);
  }

  // Places vehicle k (k < count) at `a` at time 0 and `b` at time 1, scaled to its box.
  void SetVehicles(const std::vector<std::pair<VehicleBox, PlanarPose>>& vehicles) {
    while (instances_.size() < vehicles.size()) {
      RTCGeometry inst = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_INSTANCE);
      rtcSetGeometryInstancedScene(inst, box_scene_);
      rtcSetGeometryTimeStepCount(inst, 2);
      instance_ids_.push_back(rtcAttachGeometry(scene_, inst));
      instances_.push_back(inst);
    }
    for (std::size_t k = 0; k < instances_.size(); ++k) {
      RTCGeometry inst = instances_[k];
      if (k >= vehicles.size()) {
        rtcDisableGeometry(inst);
        continue;
      }
      const VehicleBox& v = vehicles[k].first;
      const PlanarPose& a = v.pose;
      PlanarPose b = vehicles[k].second;
      b.yaw = a.yaw + WrapAngle(b.yaw - a.yaw);  // slerp the short way round
      for (int step = 0; step < 2; ++step) {
        const PlanarPose& p = step == 0 ? a : b;
        RTCQuaternionDecomposition q;
        rtcInitQuaternionDecomposition(&q);
        q.scale_x = static_cast<float>(v.length);
        q.scale_y = static_cast<float>(v.width);
        q.scale_z = static_cast<float>(v.height);
        q.quaternion_r = static_cast<float>(std::cos(0.5 * p.yaw));
        q.quaternion_k = static_cast<float>(std::sin(0.5 * p.yaw));
        q.translation_x = static_cast<float>(p.x);
        q.translation_y = static_cast<float>(p.y);
        rtcSetGeometryTransformQuaternion(inst, static_cast<unsigned>(step), &q);
      }
      rtcEnableGeometry(inst);
      rtcCommitGeometry(inst);
    }
    rtcCommitScene(scene_);
    Check();
  }

  RTCScene scene() const { return scene_; }
  unsigned ground_id() const { return ground_id_; }
  unsigned static_id() const { return static_id_; }
  float static_reflectivity(unsigned prim) const { return statics_.reflectivity[prim]; }
  double ground_reflectivity() const { return ground_reflectivity_; }
  const std::vector<unsigned>& instance_ids() const { return instance_ids_; }

  void Check() {
    if (!error_.empty()) throw std::runtime_error(error_);
  }

 private:
  unsigned Attach(RTCScene scene, const Mesh& m) {
    RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
    float* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                           3 * sizeof(float), m.vertices.size() / 3));
    unsigned* i = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                 3 * sizeof(unsigned), m.indices.size() / 3));
    if (v == nullptr || i == nullptr) Check();
    std::copy(m.vertices.begin(), m.vertices.end(), v);
    std::copy(m.indices.begin(), m.indices.end(), i);
    rtcCommitGeometry(g);
    const unsigned id = rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);  // the scene holds it
    return id;
  }

  std::string error_;
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  RTCScene box_scene_ = nullptr;
  unsigned ground_id_ = RTC_INVALID_GEOMETRY_ID;
  unsigned static_id_ = RTC_INVALID_GEOMETRY_ID;
  double ground_reflectivity_ = 0.15;
  Mesh statics_;
  std::vector<RTCGeometry> instances_;
  std::vector<unsigned> instance_ids_;
};

Hdl64eScanner::Hdl64eScanner(Hdl64eModel model, const StaticWorld& world)
    : model_(std::move(model)), world_(world), scene_(std::make_unique<EmbreeScene>(world)) {}

Hdl64eScanner::~Hdl64eScanner() = default;

namespace {

struct SpinVehicle {
  VehicleBox box;    // pose = at the spin's start
  PlanarPose end;    // at its end
  PlanarPose At(double s) const { return Interpolate(box.pose, end, s); }
};

}  // namespace

Scan Hdl64eScanner::Spin(const WorldState& start, const WorldState& end, std::uint64_t seed, std::int64_t frame,
                         int threads) {
  const Hdl64eParams& p = model_.params();
  const bool motion = p.motion;
  // Pair the vehicles of the two states by id; one present in only one state keeps its pose.
  std::vector<SpinVehicle> vehicles;
  std::map<std::uint32_t, const VehicleBox*> at_end;
  for (const VehicleBox& v : end.vehicles) at_end[v.id] = &v;
  for (const VehicleBox& v : start.vehicles) {
    const auto it = at_end.find(v.id);
    vehicles.push_back({v, motion && it != at_end.end() ? it->second->pose : v.pose});
  }
  std::vector<std::pair<VehicleBox, PlanarPose>> placed;
  for (const SpinVehicle& v : vehicles) placed.push_back({v.box, v.end});
  scene_->SetVehicles(placed);
  std::vector<int> vehicle_of_geom;
  for (unsigned id : scene_->instance_ids()) {
    if (vehicle_of_geom.size() <= id) vehicle_of_geom.resize(id + 1, -1);
  }
  for (std::size_t k = 0; k < vehicles.size(); ++k) vehicle_of_geom[scene_->instance_ids()[k]] = static_cast<int>(k);

  const PlanarPose ego_end = motion ? end.ego : start.ego;
  const double duration = model_.spin_duration();
  const int columns = model_.firings_per_spin();
  const std::vector<Beam>& beams = model_.beams();
  const double floor = model_.detection_floor();
  const PlanarPose mount = model_.mount();

  // Work unit: 4 columns x 64 beams = 16 packets of 4 columns x 4 beams (coherent: they share
  // an origin up to the lasers' offsets and point within 0.7 degrees of each other).
  constexpr int kColumnsPerChunk = 4;
  const int chunks = (columns + kColumnsPerChunk - 1) / kColumnsPerChunk;
  std::vector<std::vector<ScanPoint>> out(static_cast<std::size_t>(chunks));
  RTCScene scene = scene_->scene();
  const unsigned ground_id = scene_->ground_id(), static_id = scene_->static_id();

  auto trace_chunk = [&](int chunk) {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
    std::vector<ScanPoint>& points = out[static_cast<std::size_t>(chunk)];
    points.reserve(kColumnsPerChunk * beams.size());
    const int c0 = chunk * kColumnsPerChunk;
    // Sensor pose in the world for each column of the chunk (the ego moves during the spin).
    Eigen::Matrix3d R[kColumnsPerChunk];
    Eigen::Vector3d T[kColumnsPerChunk];
    double s_col[kColumnsPerChunk];
    for (int k = 0; k < kColumnsPerChunk; ++k) {
      const double t = model_.firing_time(std::min(c0 + k, columns - 1));
      s_col[k] = t / duration;
      const PlanarPose sensor = Compose(Interpolate(start.ego, ego_end, s_col[k]), mount);
      R[k] = Eigen::AngleAxisd(sensor.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      T[k] = {sensor.x, sensor.y, p.mount_height};
    }
    for (std::size_t b0 = 0; b0 < beams.size(); b0 += 4) {
      alignas(64) RTCRayHit16 rh;
      alignas(64) int valid[16];
      Eigen::Vector3d origin_s[16], dir_s[16];
      for (int lane = 0; lane < 16; ++lane) {
        const int k = lane / 4;
        const std::size_t bi = b0 + lane % 4;
        const int column = c0 + k;
        valid[lane] = column < columns && bi < beams.size() ? -1 : 0;
        if (!valid[lane]) {
          rh.ray.tfar[lane] = -1.0f;  // inactive
          continue;
        }
        model_.Ray(beams[bi], column, &origin_s[lane], &dir_s[lane]);
        const Eigen::Vector3d o = R[k] * origin_s[lane] + T[k];
        const Eigen::Vector3d d = R[k] * dir_s[lane];
        rh.ray.org_x[lane] = static_cast<float>(o.x());
        rh.ray.org_y[lane] = static_cast<float>(o.y());
        rh.ray.org_z[lane] = static_cast<float>(o.z());
        rh.ray.dir_x[lane] = static_cast<float>(d.x());
        rh.ray.dir_y[lane] = static_cast<float>(d.y());
        rh.ray.dir_z[lane] = static_cast<float>(d.z());
        rh.ray.tnear[lane] = 0.0f;
        rh.ray.tfar[lane] = static_cast<float>(p.max_range);
        rh.ray.time[lane] = motion ? static_cast<float>(s_col[k]) : 0.0f;
        rh.ray.mask[lane] = 0xFFFFFFFFu;
        rh.ray.id[lane] = static_cast<unsigned>(lane);
        rh.ray.flags[lane] = 0;
        rh.hit.geomID[lane] = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0][lane] = RTC_INVALID_GEOMETRY_ID;
      }
      RTCIntersectContext context;
      rtcInitIntersectContext(&context);
      context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
      rtcIntersect16(valid, scene, &context, &rh);
      for (int lane = 0; lane < 16; ++lane) {
        if (!valid[lane] || rh.hit.geomID[lane] == RTC_INVALID_GEOMETRY_ID) continue;
        const int k = lane / 4;
        const int column = c0 + k;
        const Beam& beam = beams[b0 + lane % 4];
        const double range = rh.ray.tfar[lane];
        if (range < p.min_range) continue;
        // What was hit: its label, reflectivity and world normal.
        std::uint32_t label = 0;
        double reflectivity;
        Eigen::Vector3d normal;
        const unsigned inst = rh.hit.instID[0][lane];
        if (inst != RTC_INVALID_GEOMETRY_ID) {
          const SpinVehicle& v = vehicles[static_cast<std::size_t>(vehicle_of_geom[inst])];
          label = v.box.id;
          reflectivity = v.box.reflectivity;
          const double* n = kBoxNormals[rh.hit.primID[lane] / 2];
          const double yaw = motion ? v.At(s_col[k]).yaw : v.box.pose.yaw;
          normal = {std::cos(yaw) * n[0] - std::sin(yaw) * n[1], std::sin(yaw) * n[0] + std::cos(yaw) * n[1], n[2]};
        } else if (rh.hit.geomID[lane] == ground_id) {
          reflectivity = scene_->ground_reflectivity();
          normal = Eigen::Vector3d::UnitZ();
        } else {
          reflectivity = rh.hit.geomID[lane] == static_id ? scene_->static_reflectivity(rh.hit.primID[lane]) : 0.4;
          normal = Eigen::Vector3d(rh.hit.Ng_x[lane], rh.hit.Ng_y[lane], rh.hit.Ng_z[lane]).normalized();
        }
        const double cos_incidence = std::abs(normal.dot(R[k] * dir_s[lane]));
        // Detection: received signal ~ reflectivity cos(incidence) / range^2.
        const double signal = reflectivity * cos_incidence;
        if (p.detection_threshold && signal < floor * range * range) continue;
        const std::uint64_t key = SplitMix64(seed ^ SplitMix64(static_cast<std::uint64_t>(column) * 64 + beam.ring + 1));
        if (p.dropout && Unit(SplitMix64(key + 1)) < p.dropout_probability) continue;
        double measured = range;
        if (p.range_noise) {
          const double u1 = 1.0 - Unit(SplitMix64(key + 2)), u2 = Unit(SplitMix64(key + 3));
          measured += p.range_noise_sigma * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
        }
        if (measured < p.min_range || measured > p.max_range) continue;
        // Intensity: the received power of a 100 % target at normal incidence at 10 m is 255.
        const double intensity = std::min(255.0, 255.0 * signal * std::min(1.0, 100.0 / (range * range)));
        const Eigen::Vector3d q = origin_s[lane] + measured * dir_s[lane];
        points.push_back({static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z()),
                          static_cast<float>(std::round(intensity)), static_cast<std::uint16_t>(beam.ring),
                          static_cast<float>(model_.firing_time(column)), label});
      }
    }
    // Within a column, ring order.
    std::stable_sort(points.begin(), points.end(),
                     [](const ScanPoint& a, const ScanPoint& b) { return a.time < b.time; });
  };

  tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, chunks, 8), [&](const tbb::blocked_range<int>& r) {
      for (int c = r.begin(); c != r.end(); ++c) trace_chunk(c);
    });
  });

  Scan scan;
  std::size_t total = 0;
  for (const auto& v : out) total += v.size();
  scan.points.reserve(total);
  for (const auto& v : out) scan.points.insert(scan.points.end(), v.begin(), v.end());

  // Ground truth.
  GroundTruth& gt = scan.truth;
  gt.frame = frame;
  gt.time_start = start.time;
  gt.time_end = start.time + duration;
  auto sensor_at = [&](double s) {
    const PlanarPose sp = Compose(Interpolate(start.ego, ego_end, s), mount);
    return SensorPose{sp.x, sp.y, p.mount_height, sp.yaw};
  };
  gt.sensor_pose_world = sensor_at(0.0);
  gt.sensor_pose_end_world = sensor_at(1.0);
  std::map<std::uint32_t, std::pair<std::size_t, double>> hits;  // id -> (count, sum of times)
  for (const ScanPoint& q : scan.points) {
    if (q.label == 0) continue;
    auto& h = hits[q.label];
    ++h.first;
    h.second += q.time;
  }
  for (const SpinVehicle& v : vehicles) {
    ObjectTruth o;
    o.id = v.box.id;
    o.sumo_id = v.box.sumo_id;
    o.type = v.box.type;
    o.length = v.box.length;
    o.width = v.box.width;
    o.height = v.box.height;
    const auto it = hits.find(v.box.id);
    o.num_points = it == hits.end() ? 0 : it->second.first;
    o.reference_time = o.num_points > 0 ? it->second.second / static_cast<double>(o.num_points) : 0.0;
    const double s_ref = o.reference_time / duration;
    const SensorPose s0 = sensor_at(s_ref), s1 = sensor_at(1.0);
    o.pose_world = v.At(s_ref);
    o.pose = Relative({s0.x, s0.y, s0.yaw}, o.pose_world);
    o.pose_end_world = v.At(1.0);
    o.pose_end = Relative({s1.x, s1.y, s1.yaw}, o.pose_end_world);
    o.range = std::hypot(o.pose.x, o.pose.y);
    if (o.num_points > 0) {
      std::vector<std::vector<Eigen::Vector2d>> others;
      for (const SpinVehicle& w : vehicles) {
        if (w.box.id != v.box.id) others.push_back(Footprint(w.At(s_ref), w.box.length, w.box.width));
      }
      for (const StaticBox& b : world_.boxes) others.push_back(Footprint(b.pose, b.length, b.width));
      for (const Building& b : world_.buildings) others.push_back(b.footprint);
      const double step = 0.5 * 2.0 * M_PI * p.rate_hz / p.firing_rate_hz;
      o.xy_occluded = XyOccluded({s0.x, s0.y}, Footprint(o.pose_world, o.length, o.width), others, step);
    }
    gt.objects.push_back(o);
  }
  return scan;
}

namespace {

// Nearest distance along the ray from `o` with unit direction `d` to the polygon's boundary, or
// +inf if it misses.
double RayPolygon(const Eigen::Vector2d& o, const Eigen::Vector2d& d, const std::vector<Eigen::Vector2d>& poly) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d a = poly[i], e = poly[(i + 1) % poly.size()] - a;
    const double den = d.x() * e.y() - d.y() * e.x();
    if (std::abs(den) < 1e-12) continue;
    const Eigen::Vector2d w = a - o;
    const double t = (w.x() * e.y() - w.y() * e.x()) / den;  // along the ray
    const double u = (w.x() * d.y() - w.y() * d.x()) / den;  // along the edge
    if (t >= 0 && u >= 0 && u <= 1) best = std::min(best, t);
  }
  return best;
}

}  // namespace

bool XyOccluded(const Eigen::Vector2d& sensor, const std::vector<Eigen::Vector2d>& target,
                const std::vector<std::vector<Eigen::Vector2d>>& others, double bearing_step) {
  if (target.size() < 3) return false;
  // The bearings the target spans, relative to its first corner's (no wrap-around issues).
  const double ref = std::atan2(target[0].y() - sensor.y(), target[0].x() - sensor.x());
  double lo = 0, hi = 0;
  for (const Eigen::Vector2d& c : target) {
    const double b = WrapAngle(std::atan2(c.y() - sensor.y(), c.x() - sensor.x()) - ref);
    lo = std::min(lo, b);
    hi = std::max(hi, b);
  }
  // The footprint's outline is hit at every bearing strictly inside the span.
  const int n = std::max(2, static_cast<int>(std::ceil((hi - lo) / bearing_step)));
  for (int i = 0; i <= n; ++i) {
    const double b = ref + lo + (hi - lo) * (0.001 + 0.998 * i / n);
    const Eigen::Vector2d d(std::cos(b), std::sin(b));
    const double own = RayPolygon(sensor, d, target);
    if (!std::isfinite(own)) continue;
    bool hidden = false;
    for (const auto& other : others) {
      if (RayPolygon(sensor, d, other) < own) {
        hidden = true;
        break;
      }
    }
    if (!hidden) return false;
  }
  return true;
}

}  // namespace velopose::sim
