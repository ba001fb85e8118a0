// Hdl64eScanner and EmbreeScene: the only file that includes Embree.
//
// Embree lifecycle (as in Embree's tutorials/minimal): one device with an error callback that
// records the first error; a static scene (ground, static boxes, buildings) built once; one unit
// box mesh and one mesh per vehicle body (class and size, body.h), each in its own scene,
// instanced once per vehicle with two time steps (spin start and end) so that a ray's `time`
// places every vehicle where it was when that ray fired.
#include "velopose/sim/hdl64e_scanner.h"

#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <xmmintrin.h>
#include <emmintrin.h>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <map>
#include <unordered_map>
#include <memory>
#include <stdexcept>
#include <tuple>

namespace velopose::sim {
namespace {

// Counter-based random numbers (SplitMix64, types.h): a draw depends only on the seed and the
// ray's index, never on which thread traced it or in what order.
inline double Unit(std::uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }

// Standard normal quantile, Acklam's rational approximation (relative error < 1.2e-9): a
// normal draw from one uniform, with no log in the central 95 % (~5 ns, not ~60 for Box-Muller).
inline double NormalQuantile(double p) {
  static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                                 1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                                 6.680131188771972e+01,  -1.328068155288572e+01};
  static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                                 -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                                 3.754408661907416e+00};
  constexpr double low = 0.02425;
  if (p < low || p > 1 - low) {
    const double q = std::sqrt(-2 * std::log(p < low ? p : 1 - p));
    const double x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
                     ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
    return p < low ? x : -x;
  }
  const double q = p - 0.5, r = q * q;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
         (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
}

// Sixteen normal quantiles, four vectors of four: the central rational function of
// NormalQuantile in SSE floats (the usual case), the tails lane by lane in double. The four
// vectors' chains of multiply-adds are independent and interleaved, so the core overlaps them
// where one chain would wait on each step.
inline void NormalQuantile4x4(const __m128 (&vu)[4], __m128 (&vz)[4]) {
  constexpr float low = 0.02425f;
  static constexpr float a[] = {-3.969683028665376e+01f, 2.209460984245205e+02f, -2.759285104469687e+02f,
                                1.383577518672690e+02f,  -3.066479806614716e+01f, 2.506628277459239e+00f};
  static constexpr float b[] = {-5.447609879822406e+01f, 1.615858368580409e+02f, -1.556989798598866e+02f,
                                6.680131188771972e+01f,  -1.328068155288572e+01f, 1.0f};
  __m128 vq[4], r[4], na[4], nb[4];
  int tail = 0;
  for (int g = 0; g < 4; ++g) {
    tail |= _mm_movemask_ps(_mm_or_ps(_mm_cmplt_ps(vu[g], _mm_set1_ps(low)), _mm_cmpgt_ps(vu[g], _mm_set1_ps(1 - low)))) << (4 * g);
    vq[g] = _mm_sub_ps(vu[g], _mm_set1_ps(0.5f));
    r[g] = _mm_mul_ps(vq[g], vq[g]);
    na[g] = _mm_set1_ps(a[0]);
    nb[g] = _mm_set1_ps(b[0]);
  }
  for (int i = 1; i < 6; ++i) {
    for (int g = 0; g < 4; ++g) {
      na[g] = _mm_add_ps(_mm_mul_ps(na[g], r[g]), _mm_set1_ps(a[i]));
      nb[g] = _mm_add_ps(_mm_mul_ps(nb[g], r[g]), _mm_set1_ps(b[i]));
    }
  }
  for (int g = 0; g < 4; ++g) vz[g] = _mm_div_ps(_mm_mul_ps(na[g], vq[g]), nb[g]);
  if (tail == 0) return;
  for (int g = 0; g < 4; ++g) {
    if (((tail >> (4 * g)) & 15) == 0) continue;
    alignas(16) float u[4], z[4];
    _mm_store_ps(u, vu[g]);
    _mm_store_ps(z, vz[g]);
    for (int j = 0; j < 4; ++j) {
      if (u[j] < low || u[j] > 1 - low) z[j] = static_cast<float>(NormalQuantile(static_cast<double>(u[j])));
    }
    vz[g] = _mm_load_ps(z);
  }
}

// The unit box of every vehicle: [-1/2, 1/2] x [-1/2, 1/2] x [0, 1], two triangles per face.
constexpr float kBoxVertices[8][3] = {{-0.5f, -0.5f, 0.f}, {0.5f, -0.5f, 0.f}, {0.5f, 0.5f, 0.f}, {-0.5f, 0.5f, 0.f},
                                      {-0.5f, -0.5f, 1.f}, {0.5f, -0.5f, 1.f}, {0.5f, 0.5f, 1.f}, {-0.5f, 0.5f, 1.f}};
constexpr unsigned kBoxTriangles[12][3] = {{1, 2, 6}, {1, 6, 5}, {0, 4, 7}, {0, 7, 3}, {3, 7, 6}, {3, 6, 2},
                                           {0, 1, 5}, {0, 5, 4}, {4, 5, 6}, {4, 6, 7}, {0, 3, 2}, {0, 2, 1}};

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

// Clears the hits of a packet and traces it as coherent rays: the 16 rays of a packet share
// the sensor's origin up to the lasers' offsets and point within a degree of each other.
void IntersectCoherent16(RTCScene scene, const int* valid, RTCRayHit16* rh) {
  for (int lane = 0; lane < 16; ++lane) {
    rh->hit.geomID[lane] = RTC_INVALID_GEOMETRY_ID;
    rh->hit.instID[0][lane] = RTC_INVALID_GEOMETRY_ID;
    rh->hit.Ng_x[lane] = rh->hit.Ng_y[lane] = rh->hit.Ng_z[lane] = 0.f;  // misses leave them unset
  }
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  rtcIntersect16(valid, scene, &context, rh);
}

// Flush-to-zero and denormals-are-zero while tracing (Embree's advice), and the thread's own
// floating-point mode back afterwards: a worker thread, or the caller, must not keep it.
class FlushDenormals {
 public:
  FlushDenormals() : saved_(_mm_getcsr()) {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
  }
  ~FlushDenormals() { _mm_setcsr(saved_); }
  FlushDenormals(const FlushDenormals&) = delete;
  FlushDenormals& operator=(const FlushDenormals&) = delete;

 private:
  unsigned saved_;
};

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

    // The static world in a scene of its own, instanced once with the identity, so that a
    // spin's commit rebuilds only the top level over the instances: one mesh of the ground (a
    // big quad at z = 0) and the scenery (boxes, extruded buildings), reflectivity per triangle.
    // Hits on it carry instID = static_instance_.
    static_scene_ = rtcNewScene(device_);
    const double g = world.ground_half_extent;
    statics_.AddTriangle({-g, -g, 0}, {g, -g, 0}, {g, g, 0}, world.ground_reflectivity);
    statics_.AddTriangle({-g, -g, 0}, {g, g, 0}, {-g, g, 0}, world.ground_reflectivity);
    for (const StaticBox& b : world.boxes) statics_.AddPrism(Footprint(b.pose, b.length, b.width), b.height, b.reflectivity);
    for (const Building& b : world.buildings) {
      if (b.footprint.size() >= 3) statics_.AddPrism(b.footprint, b.height, b.reflectivity);
    }
    Attach(static_scene_, statics_);
    rtcCommitScene(static_scene_);
    RTCGeometry inst = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(inst, static_scene_);
    const float identity[12] = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
    rtcSetGeometryTransform(inst, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, identity);
    rtcCommitGeometry(inst);
    static_instance_ = rtcAttachGeometry(scene_, inst);
    rtcReleaseGeometry(inst);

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
    for (auto& [key, body] : bodies_) rtcReleaseScene(body.scene);
    rtcReleaseScene(box_scene_);
    rtcReleaseScene(static_scene_);
    rtcReleaseScene(scene_);
    rtcReleaseDevice(device_);
  }

  // A body's mesh in a scene of its own, with its triangles' materials (BodyMaterial values) and
  // its top-view outline (BodyMesh::outline).
  struct Body {
    RTCScene scene = nullptr;
    std::vector<std::uint8_t> materials;
    std::vector<std::array<double, 2>> outline;
  };

  // Places vehicle k (k < count) at `a` at time 0 and `b` at time 1: the unit box scaled to its
  // box, or its body's mesh (built once per body class and size, shared by every vehicle of that
  // type) moved rigidly. Returns each vehicle's body (nullptr for a box).
  std::vector<const Body*> SetVehicles(const std::vector<std::pair<VehicleBox, PlanarPose>>& vehicles) {
    std::vector<const Body*> bodies(vehicles.size(), nullptr);
    while (instances_.size() < vehicles.size()) {
      RTCGeometry inst = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_INSTANCE);
      rtcSetGeometryInstancedScene(inst, box_scene_);
      rtcSetGeometryTimeStepCount(inst, 2);
      instance_ids_.push_back(rtcAttachGeometry(scene_, inst));
      instances_.push_back(inst);
      instanced_.push_back(box_scene_);
    }
    for (std::size_t k = 0; k < instances_.size(); ++k) {
      RTCGeometry inst = instances_[k];
      if (k >= vehicles.size()) {
        rtcDisableGeometry(inst);
        continue;
      }
      const VehicleBox& v = vehicles[k].first;
      RTCScene target = box_scene_;
      if (v.body != BodyShape::kBox) {
        const Body& body = BodyOf(v);
        target = body.scene;
        bodies[k] = &body;
      }
      if (instanced_[k] != target) {
        rtcSetGeometryInstancedScene(inst, target);
        instanced_[k] = target;
      }
      const PlanarPose& a = v.pose;
      PlanarPose b = vehicles[k].second;
      b.yaw = a.yaw + WrapAngle(b.yaw - a.yaw);  // slerp the short way round
      // Two time steps, interpolated linearly by Embree. For a yaw change d over the spin the
      // interpolated rotation part shrinks the box by cos(d / 2) at mid-spin: 0.1 mm on a car
      // turning at 30 deg/s. (Quaternion motion blur is exact but halved the tracing speed.)
      const bool box = v.body == BodyShape::kBox;
      for (int step = 0; step < 2; ++step) {
        const PlanarPose& p = step == 0 ? a : b;
        const float c = static_cast<float>(std::cos(p.yaw)), s = static_cast<float>(std::sin(p.yaw));
        const float l = box ? static_cast<float>(v.length) : 1.f, w = box ? static_cast<float>(v.width) : 1.f;
        const float h = box ? static_cast<float>(v.height) : 1.f;
        const float m[12] = {c * l, s * l, 0, -s * w, c * w, 0, 0, 0, h, static_cast<float>(p.x), static_cast<float>(p.y), 0};
        rtcSetGeometryTransform(inst, static_cast<unsigned>(step), RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, m);
      }
      rtcEnableGeometry(inst);
      rtcCommitGeometry(inst);
    }
    rtcCommitScene(scene_);
    Check();
    return bodies;
  }

  RTCScene scene() const { return scene_; }
  unsigned static_instance() const { return static_instance_; }
  const float* static_reflectivity() const { return statics_.reflectivity.data(); }  // per triangle
  const std::vector<unsigned>& instance_ids() const { return instance_ids_; }

  void Check() {
    if (!error_.empty()) throw std::runtime_error(error_);
  }

  // A task arena of `threads` workers (0 = all cores), kept from spin to spin: a new arena
  // per spin costs its workers' start-up every time.
  tbb::task_arena& Arena(int threads) {
    if (!arena_ || arena_threads_ != threads) {
      const int n = threads > 0 ? threads : static_cast<int>(tbb::task_arena::automatic);
      arena_ = std::make_unique<tbb::task_arena>(n);
      arena_threads_ = threads;
    }
    return *arena_;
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

  const Body& BodyOf(const VehicleBox& v) {
    const std::tuple<int, float, float, float> key{static_cast<int>(v.body), static_cast<float>(v.length),
                                                   static_cast<float>(v.width), static_cast<float>(v.height)};
    auto it = bodies_.find(key);
    if (it != bodies_.end()) return it->second;
    const BodyMesh mesh = BuildBodyMesh(v.body, v.length, v.width, v.height);
    Body body;
    body.scene = rtcNewScene(device_);
    RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
    float* vb = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                            3 * sizeof(float), mesh.vertices.size()));
    unsigned* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                  3 * sizeof(unsigned), mesh.triangles.size()));
    if (vb == nullptr || ib == nullptr) Check();
    for (const auto& p : mesh.vertices) vb = std::copy(p.begin(), p.end(), vb);
    for (const auto& t : mesh.triangles) ib = std::copy(t.begin(), t.end(), ib);
    rtcCommitGeometry(g);
    rtcAttachGeometry(body.scene, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(body.scene);
    Check();
    for (BodyMaterial m : mesh.materials) body.materials.push_back(static_cast<std::uint8_t>(m));
    body.outline = mesh.outline;
    return bodies_.emplace(key, std::move(body)).first->second;
  }

  std::string error_;
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  RTCScene box_scene_ = nullptr;
  RTCScene static_scene_ = nullptr;
  unsigned static_instance_ = RTC_INVALID_GEOMETRY_ID;
  Mesh statics_;
  std::vector<RTCGeometry> instances_;
  std::vector<RTCScene> instanced_;  // the scene each pooled instance shows now
  std::map<std::tuple<int, float, float, float>, Body> bodies_;  // by class and size
  std::unique_ptr<tbb::task_arena> arena_;
  int arena_threads_ = -1;
  std::vector<unsigned> instance_ids_;
};

namespace {

// Spin's work unit, a chunk: 4 columns x 64 beams = 16 packets of 4 columns x 4 beams
// (coherent: they share an origin up to the lasers' offsets and point within 0.7 degrees of
// each other).
constexpr int kColumnsPerChunk = 4;

// A chunk's returns by column and ring: bit r of has[k] says whether ring r of column k
// returned, found[k][r] is then its point.
struct ChunkReturns {
  ScanPoint found[kColumnsPerChunk][64];
  std::uint64_t has[kColumnsPerChunk];
};

}  // namespace

struct Hdl64eScanner::ChunkSlots {
  std::vector<ChunkReturns> slot;
};

struct Hdl64eScanner::BarePackets {
  PlanarPose ego;
  std::vector<RTCRay16> rays;  // aligned by RTCRay16's own alignas(64)
};

Hdl64eScanner::Hdl64eScanner(Hdl64eModel model, const StaticWorld& world)
    : model_(std::move(model)), world_(world), scene_(std::make_unique<EmbreeScene>(world)) {
  // Every beam of every column in the sensor frame, the same for every spin, as structure of
  // arrays per column: [column][ox, oy, oz, dx, dy, dz][beam].
  const std::vector<Beam>& beams = model_.beams();
  if (beams.size() != 64) throw std::invalid_argument("Hdl64eScanner: the HDL-64E has 64 beams");
  ray_table_.resize(static_cast<std::size_t>(model_.firings_per_spin()) * 6 * 64);
  for (int c = 0; c < model_.firings_per_spin(); ++c) {
    for (std::size_t b = 0; b < beams.size(); ++b) {
      Eigen::Vector3d o, d;
      model_.Ray(beams[b], c, &o, &d);
      float* t = &ray_table_[static_cast<std::size_t>(c) * 6 * 64 + b];
      for (int i = 0; i < 3; ++i) {
        t[64 * i] = static_cast<float>(o[i]);
        t[64 * (3 + i)] = static_cast<float>(d[i]);
      }
    }
  }
}

std::size_t Hdl64eScanner::TraceBare(int threads) {
  const int columns = model_.firings_per_spin();
  const std::vector<Beam>& beams = model_.beams();
  const std::size_t packets = static_cast<std::size_t>((columns + 3) / 4) * (beams.size() / 4);
  if (!bare_ || bare_->ego.x != last_ego_.x || bare_->ego.y != last_ego_.y || bare_->ego.yaw != last_ego_.yaw) {
    bare_ = std::make_unique<BarePackets>();
    bare_->ego = last_ego_;
    bare_->rays.resize(packets);
    const PlanarPose sensor = Compose(last_ego_, model_.mount());
    const Eigen::Matrix3d R = Eigen::AngleAxisd(sensor.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Vector3d T(sensor.x, sensor.y, model_.params().mount_height);
    std::size_t k = 0;
    for (int c0 = 0; c0 < columns; c0 += 4) {
      for (std::size_t b0 = 0; b0 < beams.size(); b0 += 4, ++k) {
        RTCRay16& r = bare_->rays[k];
        for (int lane = 0; lane < 16; ++lane) {
          // The same sensor-frame rays as Spin traces, from the table built once.
          const float* t = &ray_table_[static_cast<std::size_t>(std::min(c0 + lane / 4, columns - 1)) * 6 * 64 + b0 +
                                       static_cast<std::size_t>(lane % 4)];
          const Eigen::Vector3d o = R * Eigen::Vector3d(t[0], t[64], t[128]) + T;
          const Eigen::Vector3d d = R * Eigen::Vector3d(t[192], t[256], t[320]);
          r.org_x[lane] = static_cast<float>(o.x());
          r.org_y[lane] = static_cast<float>(o.y());
          r.org_z[lane] = static_cast<float>(o.z());
          r.dir_x[lane] = static_cast<float>(d.x());
          r.dir_y[lane] = static_cast<float>(d.y());
          r.dir_z[lane] = static_cast<float>(d.z());
          r.tnear[lane] = 0.f;
          r.tfar[lane] = static_cast<float>(model_.params().max_range);
          r.time[lane] = 0.f;
          r.mask[lane] = 0xFFFFFFFFu;
          r.id[lane] = 0;
          r.flags[lane] = 0;
        }
      }
    }
  }
  RTCScene scene = scene_->scene();
  std::vector<std::size_t> hits(packets);
  tbb::task_arena& arena = scene_->Arena(threads);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, packets, 64), [&](const tbb::blocked_range<std::size_t>& r) {
      const FlushDenormals ftz;
      alignas(64) int valid[16];
      std::fill(valid, valid + 16, -1);
      for (std::size_t k = r.begin(); k != r.end(); ++k) {
        alignas(64) RTCRayHit16 rh;
        rh.ray = bare_->rays[k];
        IntersectCoherent16(scene, valid, &rh);
        std::size_t n = 0;
        for (int lane = 0; lane < 16; ++lane) n += rh.hit.geomID[lane] != RTC_INVALID_GEOMETRY_ID;
        hits[k] = n;
      }
    });
  });
  std::size_t total = 0;
  for (std::size_t h : hits) total += h;
  return total;
}

Hdl64eScanner::~Hdl64eScanner() = default;

namespace {

struct SpinVehicle {
  VehicleBox box;    // pose = at the spin's start
  PlanarPose end;    // at its end
  PlanarPose At(double s) const { return Interpolate(box.pose, end, s); }
};

// A target's extent as seen from the sensor: bearing of its centre, angular half-width and
// the distance of its far corner.
struct Sector {
  double bearing, half_width, far;
  // The bearing's direction and the cosine and sine of the half-width, for Disc::Overlaps's
  // quick test.
  double cos_bearing, sin_bearing, cos_half, sin_half;
};

Sector SectorOf(const Eigen::Vector2d& sensor, const std::vector<Eigen::Vector2d>& poly) {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const auto& p : poly) c += p;
  c /= static_cast<double>(poly.size());
  double r = 0, far = 0;
  for (const auto& p : poly) {
    r = std::max(r, (p - c).norm());
    far = std::max(far, (p - sensor).norm());
  }
  const double d = (c - sensor).norm();
  const double bearing = std::atan2(c.y() - sensor.y(), c.x() - sensor.x()), half = d > r ? std::asin(r / d) : M_PI;
  return {bearing, half, far, std::cos(bearing), std::sin(bearing), std::cos(half), std::sin(half)};
}

// A bounding disc; Overlaps: could anything in it lie nearer than the sector's far corner at
// one of its bearings?
struct Disc {
  Eigen::Vector2d centre;
  double radius;
  const std::vector<Eigen::Vector2d>* polygon;
  bool Overlaps(const Eigen::Vector2d& sensor, const Sector& s) const {
    const double d = (centre - sensor).norm();
    if (d - radius >= s.far) return false;
    if (d <= radius) return true;
    const double ux = centre.x() - sensor.x(), uy = centre.y() - sensor.y();
    if (s.half_width < M_PI) {
      // The test below, gap <= half_width + asin(radius / d) with both sides in [0, pi), by
      // their cosines, without atan2 and asin: cos(gap) from the dot product, cos of the sum
      // from the parts'. Both are within 1e-15 of the exact values, so a difference of more
      // than 1e-9 decides as the angles would; the rare closer calls take the angles.
      const double q = radius / d;
      const double cos_gap = (ux * s.cos_bearing + uy * s.sin_bearing) / d;
      const double cos_limit = s.cos_half * std::sqrt(1 - q * q) - s.sin_half * q;
      constexpr double kMargin = 1e-9;
      if (cos_gap < cos_limit - kMargin) return false;
      if (cos_gap > cos_limit + kMargin) return true;
    }
    const double gap = std::abs(WrapAngle(std::atan2(uy, ux) - s.bearing));
    return gap <= s.half_width + std::asin(radius / d);
  }
};

Disc DiscOf(const std::vector<Eigen::Vector2d>& poly) {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const auto& p : poly) c += p;
  c /= static_cast<double>(poly.size());
  double r = 0;
  for (const auto& p : poly) r = std::max(r, (p - c).norm());
  return {c, r, &poly};
}

}  // namespace

Scan Hdl64eScanner::Spin(const WorldState& start, const WorldState& end, std::uint64_t seed, std::int64_t frame,
                         int threads) {
  Scan scan;
  Spin(start, end, seed, &scan, frame, threads);
  return scan;
}

void Hdl64eScanner::Spin(const WorldState& start, const WorldState& end, std::uint64_t seed, Scan* out_scan,
                         std::int64_t frame, int threads) {
  const Hdl64eParams& p = model_.params();
  const bool motion = p.motion;
  // Pair the vehicles of the two states by id; one present in only one state keeps its pose.
  std::vector<SpinVehicle> vehicles;
  std::map<std::uint32_t, const VehicleBox*> at_end;
  for (const VehicleBox& v : end.vehicles) at_end[v.id] = &v;
  std::map<std::uint32_t, bool> seen;
  for (const VehicleBox& v : start.vehicles) {
    // Label 0 is the ground's and the scenery's; every vehicle needs a label of its own and a box.
    if (v.id == 0) throw std::invalid_argument("VehicleBox::id must be > 0 (0 labels the ground and scenery)");
    if (seen[v.id]) throw std::invalid_argument("VehicleBox::id " + std::to_string(v.id) + " appears twice");
    seen[v.id] = true;
    if (!(v.length > 0 && v.width > 0 && v.height > 0) || !std::isfinite(v.length + v.width + v.height)) {
      throw std::invalid_argument("VehicleBox " + std::to_string(v.id) + ": length, width and height must be > 0");
    }
    if (!std::isfinite(v.pose.x + v.pose.y + v.pose.yaw)) {
      throw std::invalid_argument("VehicleBox " + std::to_string(v.id) + ": pose must be finite");
    }
    const auto it = at_end.find(v.id);
    if (it != at_end.end() && !std::isfinite(it->second->pose.x + it->second->pose.y + it->second->pose.yaw)) {
      throw std::invalid_argument("VehicleBox " + std::to_string(v.id) + ": pose must be finite");
    }
    vehicles.push_back({v, motion && it != at_end.end() ? it->second->pose : v.pose});
  }
  std::vector<std::pair<VehicleBox, PlanarPose>> placed;
  for (const SpinVehicle& v : vehicles) placed.push_back({v.box, v.end});
  // The top-level commit runs in the spin's arena, so that Embree's build tasks (TBB) stay on
  // its threads instead of calling workers into the implicit arena, where they would spin
  // beside the trace that follows.
  tbb::task_arena& arena = scene_->Arena(threads);
  std::vector<const EmbreeScene::Body*> bodies;
  arena.execute([&] { bodies = scene_->SetVehicles(placed); });
  last_ego_ = start.ego;
  // What a hit's instance id says about the surface, one row per instance: the static world
  // (row of static_instance: label 0, reflectivity per triangle, no rotation) or a vehicle.
  // One table for both keeps the per-hit code free of branches that the mix of ground,
  // buildings and vehicles along a spin would mispredict.
  struct Surface {
    std::uint32_t label = 0;
    float reflectivity = -1;  // < 0: the static mesh's, per triangle
    float cos0 = 1, sin0 = 0, turn = 0;
    int vehicle = -1;         // index into `vehicles`, -1 for the static world
    // Calibrated return model: the heights [m] of the side faces' bands (trim below trim_z,
    // glass from glass_z0 to glass_z1); the static world has none.
    float trim_z = -1, glass_z0 = 1e30f, glass_z1 = 1e30f;
    // A shaped body's materials per triangle (BodyMaterial), in place of the bands; nullptr for a box.
    const std::uint8_t* materials = nullptr;
  };
  // reflectivity, cos0, sin0 and turn are loaded as one row of four floats.
  static_assert(offsetof(Surface, turn) == offsetof(Surface, reflectivity) + 3 * sizeof(float), "Surface layout");
  std::vector<Surface> surface_of;
  for (unsigned id : scene_->instance_ids()) surface_of.resize(std::max<std::size_t>(surface_of.size(), id + 1));
  surface_of.resize(std::max<std::size_t>(surface_of.size(), scene_->static_instance() + 1));
  for (std::size_t k = 0; k < vehicles.size(); ++k) {
    const SpinVehicle& v = vehicles[k];
    const double yaw = v.box.pose.yaw, turn = motion ? WrapAngle(v.end.yaw - yaw) : 0.0;
    surface_of[scene_->instance_ids()[k]] = {v.box.id,
                                             static_cast<float>(v.box.reflectivity),
                                             static_cast<float>(std::cos(yaw)),
                                             static_cast<float>(std::sin(yaw)),
                                             static_cast<float>(turn),
                                             static_cast<int>(k),
                                             static_cast<float>(v.box.trim_to * v.box.height),
                                             static_cast<float>(v.box.glass_from * v.box.height),
                                             static_cast<float>(v.box.glass_to * v.box.height),
                                             bodies[k] ? bodies[k]->materials.data() : nullptr};
  }
  surface_of[scene_->static_instance()] = Surface{};
  const PlanarPose ego_end = motion ? end.ego : start.ego;
  const double duration = model_.spin_duration();
  const int columns = model_.firings_per_spin();
  const std::vector<Beam>& beams = model_.beams();
  const double floor = model_.detection_floor();
  const PlanarPose mount = model_.mount();

  const int chunks = (columns + kColumnsPerChunk - 1) / kColumnsPerChunk;
  // Each chunk's returns, by column and ring, until they are put in the scan in firing order.
  if (!slots_) slots_ = std::make_unique<ChunkSlots>();
  if (slots_->slot.size() < static_cast<std::size_t>(chunks)) slots_->slot.resize(static_cast<std::size_t>(chunks));
  ChunkReturns* const slot = slots_->slot.data();
  RTCScene scene = scene_->scene();
  const std::vector<float>& ray_table = ray_table_;
  const std::uint64_t seed_key = SplitMix64(seed);
  const float* static_reflectivity = scene_->static_reflectivity();
  const unsigned static_instance = scene_->static_instance();
  // Per thread: points and summed firing columns per vehicle. Integers, so the totals do not
  // depend on which thread traced what.
  tbb::enumerable_thread_specific<std::vector<std::uint64_t>> tallies(std::vector<std::uint64_t>(2 * vehicles.size(), 0));

  const __m128 vmin = _mm_set1_ps(static_cast<float>(p.min_range)), vmax = _mm_set1_ps(static_cast<float>(p.max_range));
  const __m128 vfloor = _mm_set1_ps(static_cast<float>(floor)), vsigma = _mm_set1_ps(static_cast<float>(p.range_noise_sigma));
  const __m128 vdrop = _mm_set1_ps(static_cast<float>(p.dropout_probability));
  // The calibrated return model (return_model.h): per-ray fading factor from a quantile table.
  const ReturnModelParams& rm = p.returns;
  const bool calibrated = rm.kind == ReturnModelKind::kCalibrated;
  constexpr int kFadingBits = 12;
  if (calibrated && fading_table_.size() != (1u << kFadingBits)) fading_table_ = FadingQuantiles(rm, 1 << kFadingBits);
  const float* fading = fading_table_.data();
  const float floor_ref = static_cast<float>(1.0 / (rm.range_ref * rm.range_ref / rm.reflectivity_ref));
  const float gain_lower = static_cast<float>(rm.lower_block_gain), gain_upper = static_cast<float>(rm.upper_block_gain);
  const float glass_p = static_cast<float>(rm.glass_return_probability);
  const float m_glass = static_cast<float>(rm.materials.glass), m_trim = static_cast<float>(rm.materials.trim);
  const float e_body = static_cast<float>(rm.incidence_exponent), e_ground = static_cast<float>(rm.ground_incidence_exponent);
  auto cos_pow = [](float c, float e) { return e == 1.f ? c : e == 0.5f ? std::sqrt(c) : e == 0.f ? 1.f : std::pow(c, e); };

  auto trace_chunk = [&](int chunk, ChunkReturns* returns) {
    const FlushDenormals ftz;
    std::vector<std::uint64_t>& tally = tallies.local();
    const int c0 = chunk * kColumnsPerChunk;
    // The next chunk's rays (6 kB of the 3 MB table) into the cache while this one is traced,
    // a 16th with each packet: a thread's chunks are consecutive ranges, so it is most often
    // the thread's next.
    const int next_columns = std::max(0, std::min(kColumnsPerChunk, columns - c0 - kColumnsPerChunk));
    const int next_c0 = next_columns > 0 ? c0 + kColumnsPerChunk : c0;  // stays inside the table
    const char* const next_rays =
        reinterpret_cast<const char*>(ray_table.data() + static_cast<std::size_t>(next_c0) * 6 * 64);
    const int next_lines = next_columns * 6 * 64 * static_cast<int>(sizeof(float)) / 64;
    // Sensor pose in the world for each column of the chunk (the ego moves during the spin).
    float yaw_c[kColumnsPerChunk], yaw_s[kColumnsPerChunk];  // the sensor's heading per column
    float T[kColumnsPerChunk][3];
    double s_col[kColumnsPerChunk];
    for (int k = 0; k < kColumnsPerChunk; ++k) {
      const double t = model_.firing_time(std::min(c0 + k, columns - 1));
      s_col[k] = t / duration;
      const PlanarPose sensor = Compose(Interpolate(start.ego, ego_end, s_col[k]), mount);
      yaw_c[k] = static_cast<float>(std::cos(sensor.yaw));
      yaw_s[k] = static_cast<float>(std::sin(sensor.yaw));
      T[k][0] = static_cast<float>(sensor.x);
      T[k][1] = static_cast<float>(sensor.y);
      T[k][2] = static_cast<float>(p.mount_height);
    }
    // Returns of the chunk by column and ring, emitted in that order at the end.
    ScanPoint (&found)[kColumnsPerChunk][64] = returns->found;
    std::uint64_t has[kColumnsPerChunk] = {0, 0, 0, 0};  // bit r: ring r returned
    for (std::size_t b0 = 0; b0 < beams.size(); b0 += 4) {
      for (int line = static_cast<int>(b0) * 6 / 4, last = std::min(next_lines, line + 6); line < last; ++line) {
        _mm_prefetch(next_rays + 64 * line, _MM_HINT_T0);
      }
      alignas(64) RTCRayHit16 rh;
      alignas(64) int valid[16];
      // Lanes 4k..4k+3 are beams b0..b0+3 of column c0+k: four contiguous floats of the ray
      // table, turned and moved to where the sensor was when the column fired, 4 at a time.
      for (int k = 0; k < 4; ++k) {
        const int column = c0 + k;
        const bool active = column < columns;
        for (int j = 0; j < 4; ++j) valid[4 * k + j] = active ? -1 : 0;
        const int cc = active ? column : columns - 1;
        const float* t = &ray_table[(static_cast<std::size_t>(cc) * 6) * 64 + b0];
        const __m128 ox = _mm_loadu_ps(t), oy = _mm_loadu_ps(t + 64), oz = _mm_loadu_ps(t + 128);
        const __m128 dx = _mm_loadu_ps(t + 192), dy = _mm_loadu_ps(t + 256), dz = _mm_loadu_ps(t + 320);
        const __m128 c = _mm_set1_ps(yaw_c[k]), sn = _mm_set1_ps(yaw_s[k]);
        _mm_storeu_ps(&rh.ray.org_x[4 * k], _mm_add_ps(_mm_sub_ps(_mm_mul_ps(c, ox), _mm_mul_ps(sn, oy)), _mm_set1_ps(T[k][0])));
        _mm_storeu_ps(&rh.ray.org_y[4 * k], _mm_add_ps(_mm_add_ps(_mm_mul_ps(sn, ox), _mm_mul_ps(c, oy)), _mm_set1_ps(T[k][1])));
        _mm_storeu_ps(&rh.ray.org_z[4 * k], _mm_add_ps(oz, _mm_set1_ps(T[k][2])));
        _mm_storeu_ps(&rh.ray.dir_x[4 * k], _mm_sub_ps(_mm_mul_ps(c, dx), _mm_mul_ps(sn, dy)));
        _mm_storeu_ps(&rh.ray.dir_y[4 * k], _mm_add_ps(_mm_mul_ps(sn, dx), _mm_mul_ps(c, dy)));
        _mm_storeu_ps(&rh.ray.dir_z[4 * k], dz);
        _mm_storeu_ps(&rh.ray.tnear[4 * k], _mm_setzero_ps());
        _mm_storeu_ps(&rh.ray.tfar[4 * k], _mm_set1_ps(active ? static_cast<float>(p.max_range) : -1.0f));
        _mm_storeu_ps(&rh.ray.time[4 * k], _mm_set1_ps(motion ? static_cast<float>(s_col[k]) : 0.0f));
      }
      for (int lane = 0; lane < 16; ++lane) {
        rh.ray.mask[lane] = 0xFFFFFFFFu;
        rh.ray.id[lane] = static_cast<unsigned>(lane);
        rh.ray.flags[lane] = 0;
      }
      IntersectCoherent16(scene, valid, &rh);
      // One counter-based draw per ray (beams are in ring order: ring = b0 + j): 24 bits decide
      // the drop-out, 24 the noise, the noise's normal quantiles for the 16 lanes at once. (The
      // 24-bit values are converted through int32, exactly: uniforms in (0, 1).)
      std::uint64_t packet_bits[16];
      __m128 packet_z[4];
      for (int k = 0; k < kColumnsPerChunk; ++k) {
        const std::uint64_t key = seed_key + static_cast<std::uint64_t>(c0 + k) * 64 + b0;
        for (int j = 0; j < 4; ++j) packet_bits[4 * k + j] = SplitMix64(key + static_cast<std::uint64_t>(j));
      }
      if (p.range_noise) {
        __m128 u[4];
        for (int k = 0; k < kColumnsPerChunk; ++k) {
          const std::uint64_t* q = &packet_bits[4 * k];
          const __m128i n = _mm_set_epi32(static_cast<std::int32_t>(q[3] & 0xFFFFFFu), static_cast<std::int32_t>(q[2] & 0xFFFFFFu),
                                          static_cast<std::int32_t>(q[1] & 0xFFFFFFu), static_cast<std::int32_t>(q[0] & 0xFFFFFFu));
          u[k] = _mm_mul_ps(_mm_add_ps(_mm_cvtepi32_ps(n), _mm_set1_ps(0.5f)), _mm_set1_ps(0x1.0p-24f));
        }
        NormalQuantile4x4(u, packet_z);
      } else {
        for (__m128& z : packet_z) z = _mm_setzero_ps();
      }
      // The returns, four lanes (one column, beams b0..b0+3) at a time: per-lane lookups first,
      // then the arithmetic in SSE, then the lanes that passed are written.
      for (int k = 0; k < kColumnsPerChunk; ++k) {
        const int column = c0 + k;
        if (column >= columns) break;
        const int L = 4 * k;
        // Four lanes that all missed (sky, or nothing within range) return nothing: skip their
        // lookups, draws and arithmetic. (All-ones is RTC_INVALID_GEOMETRY_ID.)
        if ((rh.hit.geomID[L] & rh.hit.geomID[L + 1] & rh.hit.geomID[L + 2] & rh.hit.geomID[L + 3]) ==
            RTC_INVALID_GEOMETRY_ID) {
          continue;
        }
        float refl[4];
        std::int32_t drop_bits[4];
        const std::uint64_t* const ray_bits = &packet_bits[L];  // bits 24-35: the calibrated model's fading
        const Surface* sf[4];
        for (int j = 0; j < 4; ++j) {
          const int lane = L + j;
          const bool hit = rh.hit.geomID[lane] != RTC_INVALID_GEOMETRY_ID;
          // What was hit. Embree gives the normal in the instanced scene's frame: the world's
          // for the static mesh, the unit box's or the body mesh's for a vehicle, to be turned by
          // its yaw at the firing time (the box's scale keeps a face's normal; a body is not scaled).
          sf[j] = &surface_of[hit ? rh.hit.instID[0][lane] : static_instance];
          refl[j] = !hit ? 0.f : sf[j]->reflectivity >= 0 ? sf[j]->reflectivity : static_reflectivity[rh.hit.primID[lane]];
          drop_bits[j] = static_cast<std::int32_t>(ray_bits[j] >> 40);
        }
        // The lanes' values gathered in registers: a vector loaded from four scalar stores just
        // made waits for them (no store forwarding), ~15 cycles a time. The drop-out's uniform in [0, 1).
        const __m128 vrefl = _mm_set_ps(refl[3], refl[2], refl[1], refl[0]);
        const __m128 vdraw = _mm_mul_ps(_mm_cvtepi32_ps(_mm_set_epi32(drop_bits[3], drop_bits[2], drop_bits[1], drop_bits[0])),
                                        _mm_set1_ps(0x1.0p-24f));
        const __m128 vz = packet_z[k];
        // The surfaces' yaw at the spin's start and turn over it, one lane each: rows of four
        // floats (reflectivity, cos0, sin0, turn) of the surface table, transposed.
        __m128 vrefl0 = _mm_loadu_ps(&sf[0]->reflectivity), vc0 = _mm_loadu_ps(&sf[1]->reflectivity);
        __m128 vs0 = _mm_loadu_ps(&sf[2]->reflectivity), vturn = _mm_loadu_ps(&sf[3]->reflectivity);
        _MM_TRANSPOSE4_PS(vrefl0, vc0, vs0, vturn);
        (void)vrefl0;  // the reflectivity is taken lane by lane above (the static mesh's per triangle)
        const __m128 tfar = _mm_loadu_ps(&rh.ray.tfar[L]);
        const __m128 nx = _mm_loadu_ps(&rh.hit.Ng_x[L]), ny = _mm_loadu_ps(&rh.hit.Ng_y[L]), nz = _mm_loadu_ps(&rh.hit.Ng_z[L]);
        const __m128 norm2 = _mm_max_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(nx, nx), _mm_mul_ps(ny, ny)), _mm_mul_ps(nz, nz)),
                                        _mm_set1_ps(1e-30f));
        const __m128 inv = _mm_div_ps(_mm_set1_ps(1.f), _mm_sqrt_ps(norm2));
        // The yaw change since the spin's start, by its series (a few degrees at most).
        const __m128 a = _mm_mul_ps(_mm_set1_ps(static_cast<float>(s_col[k])), vturn);
        const __m128 a2 = _mm_mul_ps(a, a);
        const __m128 ca = _mm_sub_ps(_mm_set1_ps(1.f), _mm_mul_ps(_mm_set1_ps(0.5f), a2));
        const __m128 sa = _mm_sub_ps(a, _mm_mul_ps(_mm_mul_ps(a2, a), _mm_set1_ps(1.f / 6)));
        const __m128 c = _mm_sub_ps(_mm_mul_ps(vc0, ca), _mm_mul_ps(vs0, sa));
        const __m128 sn = _mm_add_ps(_mm_mul_ps(vs0, ca), _mm_mul_ps(vc0, sa));
        const __m128 wx = _mm_mul_ps(inv, _mm_sub_ps(_mm_mul_ps(c, nx), _mm_mul_ps(sn, ny)));
        const __m128 wy = _mm_mul_ps(inv, _mm_add_ps(_mm_mul_ps(sn, nx), _mm_mul_ps(c, ny)));
        const __m128 wz = _mm_mul_ps(inv, nz);
        const __m128 dot = _mm_add_ps(_mm_add_ps(_mm_mul_ps(wx, _mm_loadu_ps(&rh.ray.dir_x[L])),
                                                 _mm_mul_ps(wy, _mm_loadu_ps(&rh.ray.dir_y[L]))),
                                      _mm_mul_ps(wz, _mm_loadu_ps(&rh.ray.dir_z[L])));
        const __m128 cos_incidence = _mm_andnot_ps(_mm_set1_ps(-0.f), dot);  // |dot|
        // Detection: received signal ~ reflectivity cos(incidence) / range^2.
        __m128 signal = _mm_mul_ps(vrefl, cos_incidence);
        const __m128 r2 = _mm_mul_ps(tfar, tfar);
        __m128 ok = _mm_and_ps(_mm_cmpgt_ps(vrefl, _mm_setzero_ps()), _mm_cmpge_ps(tfar, vmin));
        if (calibrated) {
          // return_model.h, lane by lane: the material from the hit (a vehicle's side bands by
          // the hit's height), the block's gain, cos^exponent, and the ray's fading and glass draws.
          alignas(16) float ci[4], hz[4], nzw[4], rr[4], sig[4], pass[4];
          _mm_store_ps(ci, cos_incidence);
          _mm_store_ps(nzw, wz);
          _mm_store_ps(rr, r2);
          _mm_store_ps(hz, _mm_add_ps(_mm_loadu_ps(&rh.ray.org_z[L]), _mm_mul_ps(tfar, _mm_loadu_ps(&rh.ray.dir_z[L]))));
          for (int j = 0; j < 4; ++j) {
            const int lane = L + j;
            const Surface& s = *sf[j];
            float rho = refl[j], e = e_body, prob = 1.f;
            if (s.materials != nullptr) {  // a shaped body: the triangle's own material
              const std::uint8_t m = s.materials[rh.hit.primID[lane]];
              if (m == static_cast<std::uint8_t>(BodyMaterial::kGlass)) {
                rho = m_glass;
                prob = glass_p;
              } else if (m == static_cast<std::uint8_t>(BodyMaterial::kTrim)) {
                rho = m_trim;
              }
            } else if (s.vehicle >= 0) {
              if (std::abs(nzw[j]) < 0.5f) {  // a side face; the roof and the floor are paint
                if (hz[j] >= s.glass_z0 && hz[j] < s.glass_z1) {
                  rho = m_glass;
                  prob = glass_p;
                } else if (hz[j] < s.trim_z) {
                  rho = m_trim;
                }
              }
            } else if (rh.hit.primID[lane] < 2) {
              e = e_ground;  // the ground's two triangles come first in the static mesh
            }
            const float gain = b0 + j < 32 ? gain_lower : gain_upper;
            sig[j] = gain * rho * cos_pow(ci[j], e);
            // The fading factor from the ray's hash bits 24-35 (the drop-out has 40-63, the noise
            // 0-23); a glass hit draws its own uniform from a second hash.
            const float f = fading[(ray_bits[j] >> 24) & ((1u << kFadingBits) - 1)];
            bool pass_j = rho > 0.f && sig[j] * f >= floor_ref * rr[j];
            if (pass_j && prob < 1.f) {
              const std::uint64_t more = SplitMix64(ray_bits[j] ^ 0xC2B2AE3D27D4EB4Full);
              pass_j = static_cast<float>(more >> 40) * 0x1.0p-24f < prob;
            }
            pass[j] = pass_j ? -1.f : 0.f;
          }
          signal = _mm_load_ps(sig);
          ok = _mm_and_ps(ok, _mm_cmpneq_ps(_mm_load_ps(pass), _mm_setzero_ps()));
        } else if (p.detection_threshold) {
          ok = _mm_and_ps(ok, _mm_cmpge_ps(signal, _mm_mul_ps(vfloor, r2)));
        }
        if (p.dropout) ok = _mm_and_ps(ok, _mm_cmpge_ps(vdraw, vdrop));
        const __m128 measured = _mm_add_ps(tfar, _mm_mul_ps(vsigma, vz));
        ok = _mm_and_ps(ok, _mm_and_ps(_mm_cmpge_ps(measured, vmin), _mm_cmple_ps(measured, vmax)));
        const int mask = _mm_movemask_ps(ok);
        if (mask == 0) continue;
        // Intensity: the received power of a 100 % target at normal incidence at 10 m is 255.
        const __m128 intensity = _mm_min_ps(
            _mm_set1_ps(255.f), _mm_mul_ps(_mm_mul_ps(_mm_set1_ps(255.f), signal),
                                           _mm_min_ps(_mm_set1_ps(1.f), _mm_div_ps(_mm_set1_ps(100.f), r2))));
        const float* t = &ray_table[(static_cast<std::size_t>(column) * 6) * 64 + b0];
        alignas(16) float px[4], py[4], pz[4], pi[4];
        _mm_store_ps(px, _mm_add_ps(_mm_loadu_ps(t), _mm_mul_ps(measured, _mm_loadu_ps(t + 192))));
        _mm_store_ps(py, _mm_add_ps(_mm_loadu_ps(t + 64), _mm_mul_ps(measured, _mm_loadu_ps(t + 256))));
        _mm_store_ps(pz, _mm_add_ps(_mm_loadu_ps(t + 128), _mm_mul_ps(measured, _mm_loadu_ps(t + 320))));
        // Rounded to the nearest integer, floor(i + 0.5): the intensity of a passing lane is >= 0,
        // so the floor is the truncation (SSE2 has no floor; std::floor here is a libm sequence).
        _mm_store_ps(pi, _mm_cvtepi32_ps(_mm_cvttps_epi32(_mm_add_ps(intensity, _mm_set1_ps(0.5f)))));
        const float time = static_cast<float>(model_.firing_time(column));
        for (int j = 0; j < 4; ++j) {
          if (!(mask & (1 << j))) continue;
          const std::size_t ring = b0 + static_cast<std::size_t>(j);
          found[k][ring] = {px[j], py[j], pz[j], pi[j], static_cast<std::uint16_t>(ring), time,
                            sf[j]->label};
          has[k] |= std::uint64_t{1} << ring;
          if (sf[j]->vehicle >= 0) {  // points and the sum of their firing columns, per vehicle
            ++tally[2 * static_cast<std::size_t>(sf[j]->vehicle)];
            tally[2 * static_cast<std::size_t>(sf[j]->vehicle) + 1] += static_cast<std::uint64_t>(column);
          }
        }
      }
    }
    for (int k = 0; k < kColumnsPerChunk; ++k) returns->has[k] = has[k];
  };

  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, chunks, 8), [&](const tbb::blocked_range<int>& r) {
      for (int c = r.begin(); c != r.end(); ++c) trace_chunk(c, &slot[c]);
    });
  });

  // The returns in firing order: each chunk's place from the counts before it, then the chunks
  // put there in parallel.
  Scan& scan = *out_scan;
  std::vector<std::size_t> offset(static_cast<std::size_t>(chunks) + 1, 0);
  for (int c = 0; c < chunks; ++c) {
    std::size_t n = 0;
    for (int k = 0; k < kColumnsPerChunk; ++k) n += static_cast<std::size_t>(__builtin_popcountll(slot[c].has[k]));
    offset[static_cast<std::size_t>(c) + 1] = offset[static_cast<std::size_t>(c)] + n;
  }
  scan.points.resize(offset.back());  // reuses the capacity of a Scan passed in again
  ScanPoint* const dst = scan.points.data();
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, chunks, 32), [&](const tbb::blocked_range<int>& r) {
      for (int c = r.begin(); c != r.end(); ++c) {
        ScanPoint* to = dst + offset[static_cast<std::size_t>(c)];
        for (int k = 0; k < kColumnsPerChunk; ++k) {
          for (std::uint64_t bits = slot[c].has[k]; bits != 0; bits &= bits - 1) *to++ = slot[c].found[k][__builtin_ctzll(bits)];
        }
      }
    });
  });

  // Ground truth.
  GroundTruth& gt = scan.truth;
  gt = GroundTruth{};
  gt.frame = frame;
  gt.time_start = start.time;
  gt.time_end = start.time + duration;
  auto sensor_at = [&](double s) {
    const PlanarPose sp = Compose(Interpolate(start.ego, ego_end, s), mount);
    return SensorPose{sp.x, sp.y, p.mount_height, sp.yaw};
  };
  gt.sensor_pose_world = sensor_at(0.0);
  gt.sensor_pose_end_world = sensor_at(1.0);
  std::vector<std::uint64_t> count(vehicles.size(), 0), column_sum(vehicles.size(), 0);
  for (const std::vector<std::uint64_t>& t : tallies) {
    for (std::size_t k = 0; k < vehicles.size(); ++k) {
      count[k] += t[2 * k];
      column_sum[k] += t[2 * k + 1];
    }
  }
  gt.objects.resize(vehicles.size());
  // Bounding discs of every footprint over the spin, for a cheap first cut of the occluders.
  std::vector<Disc> swept(vehicles.size()), scenery;
  for (std::size_t j = 0; j < vehicles.size(); ++j) {
    const SpinVehicle& w = vehicles[j];
    const Eigen::Vector2d a(w.box.pose.x, w.box.pose.y), b(w.end.x, w.end.y);
    swept[j] = {0.5 * (a + b), 0.5 * (a - b).norm() + 0.5 * std::hypot(w.box.length, w.box.width), nullptr};
  }
  std::vector<std::vector<Eigen::Vector2d>> scenery_polygons;
  for (const StaticBox& b : world_.boxes) scenery_polygons.push_back(Footprint(b.pose, b.length, b.width));
  for (const Building& b : world_.buildings) scenery_polygons.push_back(b.footprint);
  for (const auto& poly : scenery_polygons) scenery.push_back(DiscOf(poly));
  const double bearing_step = 2.0 * M_PI * p.rate_hz / p.firing_rate_hz;  // the sensor's resolution
  // A vehicle's silhouette in the top view at a pose: its body's outline, or its box's footprint.
  auto outline = [&](std::size_t k, const PlanarPose& pose) {
    const VehicleBox& b = vehicles[k].box;
    if (bodies[k] == nullptr) return Footprint(pose, b.length, b.width);
    std::vector<Eigen::Vector2d> out;
    const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
    for (const auto& q : bodies[k]->outline) out.emplace_back(pose.x + c * q[0] - s * q[1], pose.y + s * q[0] + c * q[1]);
    return out;
  };
  auto object_truth = [&](std::size_t k) {
    const SpinVehicle& v = vehicles[k];
    ObjectTruth& o = gt.objects[k];
    o.id = v.box.id;
    o.sumo_id = v.box.sumo_id;
    o.type = v.box.type;
    o.length = v.box.length;
    o.width = v.box.width;
    o.height = v.box.height;
    o.body = v.box.body;
    o.num_points = count[k];
    o.reference_time = o.num_points > 0 ? static_cast<double>(column_sum[k]) / static_cast<double>(o.num_points) /
                                              p.firing_rate_hz
                                        : 0.0;
    const double s_ref = o.reference_time / duration;
    const SensorPose s0 = sensor_at(s_ref), s1 = sensor_at(1.0);
    o.pose_world = v.At(s_ref);
    o.pose = Relative({s0.x, s0.y, s0.yaw}, o.pose_world);
    o.pose_end_world = v.At(1.0);
    o.pose_end = Relative({s1.x, s1.y, s1.yaw}, o.pose_end_world);
    o.range = std::hypot(o.pose.x, o.pose.y);
    if (o.num_points > 0) {
      // Occluders: other vehicles where they were at this one's reference time, and the
      // scenery; only those whose footprint (over the whole spin) comes nearer than this one's
      // far corner and overlaps its bearings can hide it.
      const Eigen::Vector2d sensor(s0.x, s0.y);
      const std::vector<Eigen::Vector2d> target = outline(k, o.pose_world);
      const Sector mine = SectorOf(sensor, target);
      std::vector<std::vector<Eigen::Vector2d>> others;
      for (std::size_t j = 0; j < vehicles.size(); ++j) {
        if (j == k || !swept[j].Overlaps(sensor, mine)) continue;
        const SpinVehicle& w = vehicles[j];
        others.push_back(outline(j, w.At(s_ref)));
      }
      for (const Disc& d : scenery) {
        if (d.Overlaps(sensor, mine)) others.push_back(*d.polygon);
      }
      o.xy_occluded = XyOccluded(sensor, target, others, bearing_step);
    }
  };
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, vehicles.size(), [&](std::size_t k) { object_truth(k); });
  });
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
  // The bearings the target spans, relative to its first corner's (no wrap-around issues), and
  // its farthest corner.
  const double ref = std::atan2(target[0].y() - sensor.y(), target[0].x() - sensor.x());
  auto bearing_span = [&](const std::vector<Eigen::Vector2d>& poly, double* lo, double* hi) {
    *lo = INFINITY;
    *hi = -INFINITY;
    for (const Eigen::Vector2d& c : poly) {
      const double b = WrapAngle(std::atan2(c.y() - sensor.y(), c.x() - sensor.x()) - ref);
      *lo = std::min(*lo, b);
      *hi = std::max(*hi, b);
    }
  };
  double lo, hi;
  bearing_span(target, &lo, &hi);
  double farthest = 0;
  for (const Eigen::Vector2d& c : target) farthest = std::max(farthest, (c - sensor).norm());
  // Only footprints that overlap those bearings and come nearer than the target's far corner
  // can hide it. (A footprint spanning more than pi, e.g. one round the sensor, is kept.)
  std::vector<const std::vector<Eigen::Vector2d>*> candidates;
  for (const auto& other : others) {
    if (other.size() < 2) continue;
    double olo, ohi;
    bearing_span(other, &olo, &ohi);
    if (ohi - olo < M_PI && (ohi < lo || olo > hi)) continue;
    double nearest = INFINITY;
    for (std::size_t i = 0; i < other.size(); ++i) {
      const Eigen::Vector2d a = other[i], e = other[(i + 1) % other.size()] - a;
      const double t = std::clamp((sensor - a).dot(e) / std::max(e.squaredNorm(), 1e-12), 0.0, 1.0);
      nearest = std::min(nearest, (a + t * e - sensor).norm());
    }
    if (nearest < farthest) candidates.push_back(&other);
  }
  if (candidates.empty()) return false;
  // The footprint's outline is hit at every bearing strictly inside the span.
  const int n = std::max(2, static_cast<int>(std::ceil((hi - lo) / bearing_step)));
  for (int i = 0; i <= n; ++i) {
    const double b = ref + lo + (hi - lo) * (0.001 + 0.998 * i / n);
    const Eigen::Vector2d d(std::cos(b), std::sin(b));
    const double own = RayPolygon(sensor, d, target);
    if (!std::isfinite(own)) continue;
    bool hidden = false;
    for (const auto* other : candidates) {
      if (RayPolygon(sensor, d, *other) < own) {
        hidden = true;
        break;
      }
    }
    if (!hidden) return false;
  }
  return true;
}

}  // namespace velopose::sim
