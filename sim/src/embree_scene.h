#pragma once
// The Embree world of Hdl64eScanner (internal to velopose::sim; only sim/src includes Embree).
//
// Embree lifecycle (as in Embree's tutorials/minimal): one device with an error callback that
// records the first error; a static scene (ground, static boxes, buildings) built once; one unit
// box mesh and one mesh per vehicle body (class and size, body.h), each in its own scene,
// instanced once per vehicle with two time steps (spin start and end) so that a ray's `time`
// places every vehicle where it was when that ray fired.

#include <embree3/rtcore.h>

#include <tbb/task_arena.h>

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#if defined(__SSE2__)
#include <xmmintrin.h>
#include <pmmintrin.h>
#endif

#include "velopose/sim/types.h"
#include "velopose/sim/world.h"

namespace velopose::sim {

// Owns the Embree device and scenes. Vehicle instances are pooled: a spin enables as many as
// it needs, sets their two time steps, and disables the rest.
class EmbreeScene {
 public:
  // Throws std::runtime_error if Embree fails.
  explicit EmbreeScene(const StaticWorld& world);
  ~EmbreeScene();
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  // A body's mesh in a scene of its own, with its triangles' materials (BodyMaterial values) and
  // its top-view outline (BodyMesh::outline).
  struct Body {
    RTCScene scene = nullptr;
    std::vector<std::uint8_t> materials;
    std::vector<std::array<double, 2>> outline;
  };

  // Places vehicle k at `first` at time 0 and `second` at time 1: the unit box scaled to its
  // box, or its body's mesh (built once per body class and size, shared by every vehicle of that
  // type) moved rigidly. Returns each vehicle's body (nullptr for a box).
  std::vector<const Body*> SetVehicles(const std::vector<std::pair<VehicleBox, PlanarPose>>& vehicles);

  RTCScene scene() const { return scene_; }
  unsigned static_instance() const { return static_instance_; }
  // The static mesh's reflectivity per triangle; the ground's two triangles come first.
  const float* static_reflectivity() const { return static_reflectivity_.data(); }
  // The geometry id of pooled instance k (vehicle k of the last SetVehicles).
  const std::vector<unsigned>& instance_ids() const { return instance_ids_; }

  // Throws the first error Embree reported.
  void Check();

  // A task arena of `threads` workers (0 = all cores), kept from spin to spin: a new arena
  // per spin costs its workers' start-up every time.
  tbb::task_arena& Arena(int threads);

 private:
  unsigned Attach(RTCScene scene, const std::vector<float>& vertices, const std::vector<unsigned>& indices);
  const Body& BodyOf(const VehicleBox& v);

  std::string error_;
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  RTCScene box_scene_ = nullptr;
  RTCScene static_scene_ = nullptr;
  unsigned static_instance_ = RTC_INVALID_GEOMETRY_ID;
  std::vector<float> static_reflectivity_;
  std::vector<RTCGeometry> instances_;
  std::vector<RTCScene> instanced_;  // the scene each pooled instance shows now
  std::map<std::tuple<int, float, float, float>, Body> bodies_;  // by class and size
  std::unique_ptr<tbb::task_arena> arena_;
  int arena_threads_ = -1;
  std::vector<unsigned> instance_ids_;
};

// Clears the hits of a packet and traces it as coherent rays: the 16 rays of a packet share
// the sensor's origin up to the lasers' offsets and point within a degree of each other.
inline void IntersectCoherent16(RTCScene scene, const int* valid, RTCRayHit16* rh) {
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
// floating-point mode back afterwards: a worker thread, or the caller, must not keep it. On x86
// the MXCSR's FTZ and DAZ bits, on AArch64 the FPCR's FZ bit; elsewhere the mode is left as is.
class FlushDenormals {
 public:
#if defined(__SSE2__)
  FlushDenormals() : saved_(_mm_getcsr()) {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
  }
  ~FlushDenormals() { _mm_setcsr(saved_); }
#elif defined(__aarch64__)
  FlushDenormals() {
    asm volatile("mrs %0, fpcr" : "=r"(saved_));
    const std::uint64_t flush = saved_ | (std::uint64_t{1} << 24);  // FZ
    asm volatile("msr fpcr, %0" : : "r"(flush));
  }
  ~FlushDenormals() { asm volatile("msr fpcr, %0" : : "r"(saved_)); }
#else
  FlushDenormals() {}
  ~FlushDenormals() {}
#endif
  FlushDenormals(const FlushDenormals&) = delete;
  FlushDenormals& operator=(const FlushDenormals&) = delete;

 private:
#if defined(__SSE2__)
  unsigned saved_;
#elif defined(__aarch64__)
  std::uint64_t saved_;
#endif
};

}  // namespace velopose::sim
