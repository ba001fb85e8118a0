// EmbreeScene: the device, the static world's scene, the unit box and the body meshes, and the
// pooled vehicle instances (embree_scene.h).
#include "embree_scene.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>

#include "velopose/sim/body.h"

namespace velopose::sim {
namespace {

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

void ErrorCallback(void* user, RTCError code, const char* message) {
  auto* first = static_cast<std::string*>(user);
  if (first->empty()) first->assign("Embree error " + std::to_string(static_cast<int>(code)) + ": " + (message ? message : ""));
}

}  // namespace

EmbreeScene::EmbreeScene(const StaticWorld& world) {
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
  Mesh statics;
  const double g = world.ground_half_extent;
  statics.AddTriangle({-g, -g, 0}, {g, -g, 0}, {g, g, 0}, world.ground_reflectivity);
  statics.AddTriangle({-g, -g, 0}, {g, g, 0}, {-g, g, 0}, world.ground_reflectivity);
  for (const StaticBox& b : world.boxes) statics.AddPrism(Footprint(b.pose, b.length, b.width), b.height, b.reflectivity);
  for (const Building& b : world.buildings) {
    if (b.footprint.size() >= 3) statics.AddPrism(b.footprint, b.height, b.reflectivity);
  }
  Attach(static_scene_, statics.vertices, statics.indices);
  static_reflectivity_ = statics.reflectivity;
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
  Attach(box_scene_, box.vertices, box.indices);
  rtcCommitScene(box_scene_);
  Check();
}

EmbreeScene::~EmbreeScene() {
  for (RTCGeometry g : instances_) rtcReleaseGeometry(g);
  for (auto& [key, body] : bodies_) rtcReleaseScene(body.scene);
  rtcReleaseScene(box_scene_);
  rtcReleaseScene(static_scene_);
  rtcReleaseScene(scene_);
  rtcReleaseDevice(device_);
}

std::vector<const EmbreeScene::Body*> EmbreeScene::SetVehicles(const std::vector<std::pair<VehicleBox, PlanarPose>>& vehicles) {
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
    // turning at 30 deg/s. (Quaternion motion blur is exact but halves the tracing speed.)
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

void EmbreeScene::Check() {
  if (!error_.empty()) throw std::runtime_error(error_);
}

tbb::task_arena& EmbreeScene::Arena(int threads) {
  if (!arena_ || arena_threads_ != threads) {
    const int n = threads > 0 ? threads : static_cast<int>(tbb::task_arena::automatic);
    arena_ = std::make_unique<tbb::task_arena>(n);
    arena_threads_ = threads;
  }
  return *arena_;
}

unsigned EmbreeScene::Attach(RTCScene scene, const std::vector<float>& vertices, const std::vector<unsigned>& indices) {
  RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
  float* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                         3 * sizeof(float), vertices.size() / 3));
  unsigned* i = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                               3 * sizeof(unsigned), indices.size() / 3));
  if (v == nullptr || i == nullptr) Check();
  std::copy(vertices.begin(), vertices.end(), v);
  std::copy(indices.begin(), indices.end(), i);
  rtcCommitGeometry(g);
  const unsigned id = rtcAttachGeometry(scene, g);
  rtcReleaseGeometry(g);  // the scene holds it
  return id;
}

const EmbreeScene::Body& EmbreeScene::BodyOf(const VehicleBox& v) {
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

}  // namespace velopose::sim
