#pragma once
// The return model's vector form (internal to velopose::sim): which of four rays of one column
// return, where and how bright, in SSE (ReturnLanesSse) and in a scalar form that does the same
// float operations in the same order (ReturnLanesScalar), so the two give the same bits. The
// ideal rule is Hdl64eParams'; the calibrated one follows ReceivedSignal and the fading table of
// return_model.h in float.

#include <cmath>
#include <cstdint>

#if defined(__SSE2__)
#include <emmintrin.h>
#include <xmmintrin.h>
#endif

#include "velopose/sim/body.h"
#include "velopose/sim/hdl64e_model.h"
#include "velopose/sim/types.h"
#include "ray_table.h"
#include "surface_table.h"

// The lane functions are called once per four rays in the tracer's innermost loop.
#if defined(__GNUC__)
#define VELOPOSE_LANES_INLINE __attribute__((always_inline)) inline
#else
#define VELOPOSE_LANES_INLINE inline
#endif

namespace velopose::sim {

// The calibrated model's fading factor is table[ray bits 24-35].
constexpr int kFadingBits = 12;

// A spin's constants of the return model, in float.
struct ReturnConstants {
  float min_range = 0, max_range = 0;  // the range window [m]
  float floor = 0;                     // ideal rule: reflectivity * cos(incidence) / range^2 >= floor
  float noise_sigma = 0;               // range noise [m]
  float dropout_probability = 0;
  bool detection_threshold = false, dropout = false;
  // The calibrated model (return_model.h).
  bool calibrated = false;
  const float* fading = nullptr;  // 1 << kFadingBits quantiles of the fading factor
  float floor_ref = 0;            // reflectivity_ref / range_ref^2
  float gain_lower = 1, gain_upper = 1;
  float glass_probability = 1, glass = 0, trim = 0;
  float exponent_body = 1, exponent_ground = 0;
  float cabin_depth = 0;  // mean depth behind a pane of a glass return [m]; 0: at the pane

  // `fading`: FadingQuantiles(p.returns, 1 << kFadingBits), or nullptr for the ideal model.
  static ReturnConstants Of(const Hdl64eModel& model, const float* fading);
};

inline ReturnConstants ReturnConstants::Of(const Hdl64eModel& model, const float* fading_table) {
  const Hdl64eParams& p = model.params();
  const ReturnModelParams& rm = p.returns;
  ReturnConstants c;
  c.min_range = static_cast<float>(p.min_range);
  c.max_range = static_cast<float>(p.max_range);
  c.floor = static_cast<float>(model.detection_floor());
  c.noise_sigma = static_cast<float>(p.range_noise_sigma);
  c.dropout_probability = static_cast<float>(p.dropout_probability);
  c.detection_threshold = p.detection_threshold;
  c.dropout = p.dropout;
  c.calibrated = rm.kind == ReturnModelKind::kCalibrated;
  c.fading = fading_table;
  c.floor_ref = static_cast<float>(1.0 / (rm.range_ref * rm.range_ref / rm.reflectivity_ref));
  c.gain_lower = static_cast<float>(rm.lower_block_gain);
  c.gain_upper = static_cast<float>(rm.upper_block_gain);
  c.glass_probability = static_cast<float>(rm.glass_return_probability);
  c.glass = static_cast<float>(rm.materials.glass);
  c.trim = static_cast<float>(rm.materials.trim);
  c.exponent_body = static_cast<float>(rm.incidence_exponent);
  c.exponent_ground = static_cast<float>(rm.ground_incidence_exponent);
  c.cabin_depth = c.calibrated ? static_cast<float>(rm.cabin_depth) : 0.f;
  return c;
}

// Four rays of one column (beams ring0..ring0+3) as Embree reports them: each pointer at the
// first of four consecutive lanes.
struct HitLanes {
  const float* range;                            // tfar [m]
  const float *normal_x, *normal_y, *normal_z;   // Ng, in the instanced scene's frame, not unit
  const float *dir_x, *dir_y, *dir_z;            // the ray's direction in the world, unit
  const float* origin_z;                         // the ray's origin's height [m]
  const unsigned* primitive;                     // the triangle hit
};

// What each of the four rays hit and its draws.
struct LaneInputs {
  const Surface* surface[4];
  float reflectivity[4];   // 0 for a miss
  std::uint64_t bits[4];   // RayBits
  float spin_fraction;     // the column's firing time / the spin's duration
  const float* rays;       // RayTable::At(column, ring0): the sensor-frame rays
  int ring0;               // the first ray's ring
};

// The result: bit j of `mask` says whether ray j returned; its point in the sensor frame and its
// intensity (rounded) are then x[j], y[j], z[j], intensity[j].
struct LaneReturns {
  int mask;
  int glass = 0;  // bit j: lane j is in `mask` and the calibrated model took its hit for glass
  alignas(16) float x[4], y[4], z[4], intensity[4];
};

// cos^e with the usual exponents exact and cheap.
inline float CosPow(float c, float e) { return e == 1.f ? c : e == 0.5f ? std::sqrt(c) : e == 0.f ? 1.f : std::pow(c, e); }

// Whether the calibrated model takes a hit for glass: a shaped body's glass triangle, or a box
// vehicle's side face (|normal_z| < 0.5) in its glass band (CalibratedLane and the cabin's
// returns, chunk_tracer.cpp).
inline bool GlassHit(const Surface& s, unsigned primitive, float normal_z, float hit_z) {
  if (s.materials != nullptr) return s.materials[primitive] == static_cast<std::uint8_t>(BodyMaterial::kGlass);
  return s.vehicle >= 0 && std::abs(normal_z) < 0.5f && hit_z >= s.glass_z0 && hit_z < s.glass_z1;
}

// The depth behind the pane of a glass return, before the cut at the surface behind it: an
// exponential of mean `mean` from a third hash of the ray's bits (the fading and the glass draw
// use the first two).
inline float CabinDepthDraw(std::uint64_t bits, float mean) {
  const std::uint64_t more = SplitMix64(bits ^ 0x165667B19E3779F9ull);
  const float u = static_cast<float>(more >> 40) * 0x1.0p-24f;  // [0, 1)
  return -mean * std::log(1.f - u);
}

// The calibrated model for one ray (return_model.h): the material from the hit (a shaped body's
// triangle, or a box's side bands by the hit's height), the block's gain, cos^exponent, and the
// ray's fading and glass draws. *signal = gain * reflectivity * cos^exponent, *glass whether the
// hit is glass; returns whether the ray is detected.
VELOPOSE_LANES_INLINE bool CalibratedLane(const ReturnConstants& c, const Surface& s, unsigned primitive, float reflectivity,
                                          float cos_incidence, float normal_z, float hit_z, float range2, int ring,
                                          std::uint64_t bits, float* signal, bool* glass) {
  float rho = reflectivity, e = c.exponent_body, prob = 1.f;
  *glass = GlassHit(s, primitive, normal_z, hit_z);
  if (*glass) {
    rho = c.glass;
    prob = c.glass_probability;
  } else if (s.materials != nullptr) {  // a shaped body: the triangle's own material
    if (s.materials[primitive] == static_cast<std::uint8_t>(BodyMaterial::kTrim)) rho = c.trim;
  } else if (s.vehicle >= 0) {
    // A box's side face below its glass band is trim up to trim_z; the roof and the floor are paint.
    if (std::abs(normal_z) < 0.5f && hit_z < s.trim_z) rho = c.trim;
  } else if (primitive < 2) {
    e = c.exponent_ground;  // the ground's two triangles come first in the static mesh
  }
  const float gain = ring < 32 ? c.gain_lower : c.gain_upper;
  *signal = gain * rho * CosPow(cos_incidence, e);
  // The fading factor from the ray's bits 24-35; a glass hit draws its own uniform from a second hash.
  const float f = c.fading[(bits >> 24) & ((1u << kFadingBits) - 1)];
  bool pass = rho > 0.f && *signal * f >= c.floor_ref * range2;
  if (pass && prob < 1.f) {
    const std::uint64_t more = SplitMix64(bits ^ 0xC2B2AE3D27D4EB4Full);
    pass = static_cast<float>(more >> 40) * 0x1.0p-24f < prob;
  }
  return pass;
}

// The drop-out's uniform in [0, 1) from a ray's bits 40-63 (exact through int32).
inline float DropUniform(std::uint64_t bits) { return static_cast<float>(static_cast<std::int32_t>(bits >> 40)) * 0x1.0p-24f; }

// The hit's unit normal in the world and the incidence, of ray j: Embree's normal turned by the
// surface's yaw at the firing time (a small angle's cosine and sine to third order: a vehicle
// turns a few degrees at most). *cos_incidence = |cos(incidence)|, *normal_z the normal's z.
VELOPOSE_LANES_INLINE void IncidenceScalar(const HitLanes& h, const LaneInputs& in, int j, float* cos_incidence,
                                           float* normal_z) {
  const Surface& s = *in.surface[j];
  const float a = in.spin_fraction * s.turn, a2 = a * a;
  const float ca = 1.f - 0.5f * a2, sa = a - a2 * a * (1.f / 6);
  const float cs = s.cos0 * ca - s.sin0 * sa, sn = s.sin0 * ca + s.cos0 * sa;
  const float nx = h.normal_x[j], ny = h.normal_y[j], nz = h.normal_z[j];
  const float n2 = nx * nx + ny * ny + nz * nz, norm2 = n2 > 1e-30f ? n2 : 1e-30f;  // as maxps
  const float inv = 1.f / std::sqrt(norm2);
  const float wx = inv * (cs * nx - sn * ny), wy = inv * (sn * nx + cs * ny), wz = inv * nz;
  *cos_incidence = std::fabs(wx * h.dir_x[j] + wy * h.dir_y[j] + wz * h.dir_z[j]);
  *normal_z = wz;
}

// Four rays, one at a time. `normal`: the rays' standard normal draws (0 without range noise).
VELOPOSE_LANES_INLINE void ReturnLanesScalar(const ReturnConstants& c, const HitLanes& h, const LaneInputs& in,
                                             const float* normal, LaneReturns* out) {
  out->mask = 0;
  out->glass = 0;
  for (int j = 0; j < 4; ++j) {
    const Surface& s = *in.surface[j];
    float cos_incidence, wz;
    IncidenceScalar(h, in, j, &cos_incidence, &wz);
    const float refl = in.reflectivity[j], tfar = h.range[j], r2 = tfar * tfar;
    float signal = refl * cos_incidence;
    bool ok = refl > 0.f && tfar >= c.min_range, glass = false;
    if (c.calibrated) {
      const float hit_z = h.origin_z[j] + tfar * h.dir_z[j];
      ok = CalibratedLane(c, s, h.primitive[j], refl, cos_incidence, wz, hit_z, r2, in.ring0 + j, in.bits[j], &signal,
                          &glass) &&
           ok;
    } else if (c.detection_threshold) {
      ok = ok && signal >= c.floor * r2;
    }
    if (c.dropout) ok = ok && DropUniform(in.bits[j]) >= c.dropout_probability;
    const float measured = tfar + c.noise_sigma * normal[j];
    ok = ok && measured >= c.min_range && measured <= c.max_range;
    if (!ok) continue;
    // Intensity: the received power of a 100 % target at normal incidence at 10 m is 255,
    // rounded to the nearest integer (floor(i + 0.5), i >= 0).
    const float near = 100.f / r2, scale = 1.f < near ? 1.f : near;  // as minps
    const float bright = 255.f * signal * scale, intensity = 255.f < bright ? 255.f : bright;
    const float* t = in.rays + j;
    out->x[j] = t[RayTable::kOriginX] + measured * t[RayTable::kDirectionX];
    out->y[j] = t[RayTable::kOriginY] + measured * t[RayTable::kDirectionY];
    out->z[j] = t[RayTable::kOriginZ] + measured * t[RayTable::kDirectionZ];
    out->intensity[j] = static_cast<float>(static_cast<std::int32_t>(intensity + 0.5f));
    out->mask |= 1 << j;
    if (glass) out->glass |= 1 << j;
  }
}

#if defined(__SSE2__)
// IncidenceScalar of the four rays at once.
VELOPOSE_LANES_INLINE void IncidenceSse(const HitLanes& h, const LaneInputs& in, __m128* cos_incidence, __m128* normal_z) {
  // The surfaces' yaw at the spin's start and turn over it, one lane each: rows of four
  // floats (reflectivity, cos0, sin0, turn) of the surface table, transposed.
  __m128 vrefl0 = _mm_loadu_ps(&in.surface[0]->reflectivity), vc0 = _mm_loadu_ps(&in.surface[1]->reflectivity);
  __m128 vs0 = _mm_loadu_ps(&in.surface[2]->reflectivity), vturn = _mm_loadu_ps(&in.surface[3]->reflectivity);
  _MM_TRANSPOSE4_PS(vrefl0, vc0, vs0, vturn);
  (void)vrefl0;  // the reflectivity is taken lane by lane (the static mesh's per triangle)
  const __m128 nx = _mm_loadu_ps(h.normal_x), ny = _mm_loadu_ps(h.normal_y), nz = _mm_loadu_ps(h.normal_z);
  const __m128 norm2 = _mm_max_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(nx, nx), _mm_mul_ps(ny, ny)), _mm_mul_ps(nz, nz)),
                                  _mm_set1_ps(1e-30f));
  const __m128 inv = _mm_div_ps(_mm_set1_ps(1.f), _mm_sqrt_ps(norm2));
  const __m128 a = _mm_mul_ps(_mm_set1_ps(in.spin_fraction), vturn);
  const __m128 a2 = _mm_mul_ps(a, a);
  const __m128 ca = _mm_sub_ps(_mm_set1_ps(1.f), _mm_mul_ps(_mm_set1_ps(0.5f), a2));
  const __m128 sa = _mm_sub_ps(a, _mm_mul_ps(_mm_mul_ps(a2, a), _mm_set1_ps(1.f / 6)));
  const __m128 cs = _mm_sub_ps(_mm_mul_ps(vc0, ca), _mm_mul_ps(vs0, sa));
  const __m128 sn = _mm_add_ps(_mm_mul_ps(vs0, ca), _mm_mul_ps(vc0, sa));
  const __m128 wx = _mm_mul_ps(inv, _mm_sub_ps(_mm_mul_ps(cs, nx), _mm_mul_ps(sn, ny)));
  const __m128 wy = _mm_mul_ps(inv, _mm_add_ps(_mm_mul_ps(sn, nx), _mm_mul_ps(cs, ny)));
  const __m128 wz = _mm_mul_ps(inv, nz);
  const __m128 dot = _mm_add_ps(_mm_add_ps(_mm_mul_ps(wx, _mm_loadu_ps(h.dir_x)), _mm_mul_ps(wy, _mm_loadu_ps(h.dir_y))),
                                _mm_mul_ps(wz, _mm_loadu_ps(h.dir_z)));
  *cos_incidence = _mm_andnot_ps(_mm_set1_ps(-0.f), dot);  // |dot|
  *normal_z = wz;
}

// Four rays at once: per-lane lookups were made by the caller, the arithmetic is in SSE, the
// calibrated model's material lookups lane by lane. `normal`: the rays' standard normal draws.
VELOPOSE_LANES_INLINE void ReturnLanesSse(const ReturnConstants& c, const HitLanes& h, const LaneInputs& in, __m128 normal,
                                          LaneReturns* out) {
  // The lanes' values gathered in registers: a vector loaded from four scalar stores just
  // made waits for them (no store forwarding), ~15 cycles a time. The drop-out's uniform in [0, 1).
  std::int32_t drop_bits[4];
  for (int j = 0; j < 4; ++j) drop_bits[j] = static_cast<std::int32_t>(in.bits[j] >> 40);
  const __m128 vrefl = _mm_set_ps(in.reflectivity[3], in.reflectivity[2], in.reflectivity[1], in.reflectivity[0]);
  const __m128 vdraw = _mm_mul_ps(_mm_cvtepi32_ps(_mm_set_epi32(drop_bits[3], drop_bits[2], drop_bits[1], drop_bits[0])),
                                  _mm_set1_ps(0x1.0p-24f));
  const __m128 tfar = _mm_loadu_ps(h.range);
  __m128 cos_incidence, wz;
  IncidenceSse(h, in, &cos_incidence, &wz);
  // Detection: received signal ~ reflectivity cos(incidence) / range^2.
  __m128 signal = _mm_mul_ps(vrefl, cos_incidence);
  const __m128 r2 = _mm_mul_ps(tfar, tfar);
  const __m128 vmin = _mm_set1_ps(c.min_range);
  __m128 ok = _mm_and_ps(_mm_cmpgt_ps(vrefl, _mm_setzero_ps()), _mm_cmpge_ps(tfar, vmin));
  if (c.calibrated) {
    alignas(16) float ci[4], hz[4], nzw[4], rr[4], sig[4], pass[4];
    int glass = 0;
    _mm_store_ps(ci, cos_incidence);
    _mm_store_ps(nzw, wz);
    _mm_store_ps(rr, r2);
    _mm_store_ps(hz, _mm_add_ps(_mm_loadu_ps(h.origin_z), _mm_mul_ps(tfar, _mm_loadu_ps(h.dir_z))));
    for (int j = 0; j < 4; ++j) {
      bool glass_j;
      const bool pass_j = CalibratedLane(c, *in.surface[j], h.primitive[j], in.reflectivity[j], ci[j], nzw[j], hz[j], rr[j],
                                         in.ring0 + j, in.bits[j], &sig[j], &glass_j);
      pass[j] = pass_j ? -1.f : 0.f;
      glass |= glass_j ? 1 << j : 0;
    }
    out->glass = glass;
    signal = _mm_load_ps(sig);
    ok = _mm_and_ps(ok, _mm_cmpneq_ps(_mm_load_ps(pass), _mm_setzero_ps()));
  } else if (c.detection_threshold) {
    ok = _mm_and_ps(ok, _mm_cmpge_ps(signal, _mm_mul_ps(_mm_set1_ps(c.floor), r2)));
  }
  if (c.dropout) ok = _mm_and_ps(ok, _mm_cmpge_ps(vdraw, _mm_set1_ps(c.dropout_probability)));
  const __m128 measured = _mm_add_ps(tfar, _mm_mul_ps(_mm_set1_ps(c.noise_sigma), normal));
  ok = _mm_and_ps(ok, _mm_and_ps(_mm_cmpge_ps(measured, vmin), _mm_cmple_ps(measured, _mm_set1_ps(c.max_range))));
  out->mask = _mm_movemask_ps(ok);
  out->glass &= out->mask;
  if (out->mask == 0) return;
  // Intensity: the received power of a 100 % target at normal incidence at 10 m is 255.
  const __m128 intensity = _mm_min_ps(
      _mm_set1_ps(255.f), _mm_mul_ps(_mm_mul_ps(_mm_set1_ps(255.f), signal),
                                     _mm_min_ps(_mm_set1_ps(1.f), _mm_div_ps(_mm_set1_ps(100.f), r2))));
  const float* t = in.rays;
  _mm_store_ps(out->x, _mm_add_ps(_mm_loadu_ps(t + RayTable::kOriginX), _mm_mul_ps(measured, _mm_loadu_ps(t + RayTable::kDirectionX))));
  _mm_store_ps(out->y, _mm_add_ps(_mm_loadu_ps(t + RayTable::kOriginY), _mm_mul_ps(measured, _mm_loadu_ps(t + RayTable::kDirectionY))));
  _mm_store_ps(out->z, _mm_add_ps(_mm_loadu_ps(t + RayTable::kOriginZ), _mm_mul_ps(measured, _mm_loadu_ps(t + RayTable::kDirectionZ))));
  // Rounded to the nearest integer, floor(i + 0.5): the intensity of a passing lane is >= 0,
  // so the floor is the truncation (SSE2 has no floor; std::floor here is a libm sequence).
  _mm_store_ps(out->intensity, _mm_cvtepi32_ps(_mm_cvttps_epi32(_mm_add_ps(intensity, _mm_set1_ps(0.5f)))));
}
#endif

}  // namespace velopose::sim
