#pragma once
// The per-ray random draws of a spin (internal to velopose::sim): counter-based bits per ray
// and the range noise's normal quantiles, in SSE and in a scalar form that gives the same bits.

#include <cmath>
#include <cstdint>

#if defined(__SSE2__)
#include <emmintrin.h>
#include <xmmintrin.h>
#endif

#include "velopose/sim/types.h"

namespace velopose::sim {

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

// NormalQuantile's central rational function in float (the vector forms' arithmetic), and the
// quantile's tails below and above it.
namespace normal_quantile_float {
constexpr float kLow = 0.02425f;
constexpr float kA[] = {-3.969683028665376e+01f, 2.209460984245205e+02f, -2.759285104469687e+02f,
                        1.383577518672690e+02f,  -3.066479806614716e+01f, 2.506628277459239e+00f};
constexpr float kB[] = {-5.447609879822406e+01f, 1.615858368580409e+02f, -1.556989798598866e+02f,
                        6.680131188771972e+01f,  -1.328068155288572e+01f, 1.0f};
inline bool Tail(float u) { return u < kLow || u > 1 - kLow; }
}  // namespace normal_quantile_float

// A ray's 64 random bits: bits 40-63 decide its drop-out, 24-35 its fading (the calibrated
// model), 0-23 its range noise. Keyed by SplitMix64(seed) and the ray's index column * 64 + beam.
inline std::uint64_t RayBits(std::uint64_t seed_key, int column, std::size_t beam) {
  return SplitMix64(seed_key + static_cast<std::uint64_t>(column) * 64 + beam);
}

// The range noise's uniform in (0, 1) from a ray's bits 0-23 (exact through int32).
inline float NoiseUniform(std::uint64_t bits) {
  return (static_cast<float>(static_cast<std::int32_t>(bits & 0xFFFFFFu)) + 0.5f) * 0x1.0p-24f;
}

// Sixteen rays' standard normal draws (lane 4k + j of `bits` into z[k][j]), scalar.
inline void NormalDraws16Scalar(const std::uint64_t (&bits)[16], float (&z)[4][4]) {
  using namespace normal_quantile_float;
  for (int g = 0; g < 4; ++g) {
    for (int j = 0; j < 4; ++j) {
      const float u = NoiseUniform(bits[4 * g + j]);
      if (Tail(u)) {
        z[g][j] = static_cast<float>(NormalQuantile(static_cast<double>(u)));
        continue;
      }
      const float q = u - 0.5f, r = q * q;
      float na = kA[0], nb = kB[0];
      for (int i = 1; i < 6; ++i) {
        na = na * r + kA[i];
        nb = nb * r + kB[i];
      }
      z[g][j] = na * q / nb;
    }
  }
}

#if defined(__SSE2__)
// The same in SSE, four vectors of four: the central rational function for every lane, the
// tails lane by lane in double. The four vectors' chains of multiply-adds are independent and
// interleaved, so the core overlaps them where one chain would wait on each step.
inline void NormalDraws16Sse(const std::uint64_t (&bits)[16], __m128 (&vz)[4]) {
  using namespace normal_quantile_float;
  __m128 vu[4], vq[4], r[4], na[4], nb[4];
  int tail = 0;
  for (int g = 0; g < 4; ++g) {
    const std::uint64_t* q = &bits[4 * g];
    const __m128i n = _mm_set_epi32(static_cast<std::int32_t>(q[3] & 0xFFFFFFu), static_cast<std::int32_t>(q[2] & 0xFFFFFFu),
                                    static_cast<std::int32_t>(q[1] & 0xFFFFFFu), static_cast<std::int32_t>(q[0] & 0xFFFFFFu));
    vu[g] = _mm_mul_ps(_mm_add_ps(_mm_cvtepi32_ps(n), _mm_set1_ps(0.5f)), _mm_set1_ps(0x1.0p-24f));
  }
  for (int g = 0; g < 4; ++g) {
    tail |= _mm_movemask_ps(_mm_or_ps(_mm_cmplt_ps(vu[g], _mm_set1_ps(kLow)), _mm_cmpgt_ps(vu[g], _mm_set1_ps(1 - kLow))))
            << (4 * g);
    vq[g] = _mm_sub_ps(vu[g], _mm_set1_ps(0.5f));
    r[g] = _mm_mul_ps(vq[g], vq[g]);
    na[g] = _mm_set1_ps(kA[0]);
    nb[g] = _mm_set1_ps(kB[0]);
  }
  for (int i = 1; i < 6; ++i) {
    for (int g = 0; g < 4; ++g) {
      na[g] = _mm_add_ps(_mm_mul_ps(na[g], r[g]), _mm_set1_ps(kA[i]));
      nb[g] = _mm_add_ps(_mm_mul_ps(nb[g], r[g]), _mm_set1_ps(kB[i]));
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
      if (Tail(u[j])) z[j] = static_cast<float>(NormalQuantile(static_cast<double>(u[j])));
    }
    vz[g] = _mm_load_ps(z);
  }
}
#endif

}  // namespace velopose::sim
