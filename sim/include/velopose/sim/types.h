#pragma once
// Small value types of the testbed. Frames and units: ../../../../docs (design: world x east,
// y north; sensor x forward, y left, z up; metres, seconds, radians; yaw counter-clockwise).

#include <cmath>
#include <cstdint>

namespace velopose::sim {

// A pose in the ground plane: position [m] and yaw [rad] counter-clockwise from +x.
struct PlanarPose {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;
};

// Linear in position, shortest way round in yaw; s in [0, 1].
PlanarPose Interpolate(const PlanarPose& a, const PlanarPose& b, double s);

// `p` (in frame A) expressed in frame B, where `frame` is B's pose in A.
PlanarPose Relative(const PlanarPose& frame, const PlanarPose& p);
// The inverse: `p` given in frame B, returned in A.
PlanarPose Compose(const PlanarPose& frame, const PlanarPose& p);

double WrapAngle(double a);  // into (-pi, pi]

// SplitMix64's finaliser: counter-based random bits, so a draw depends only on its key (seed,
// ray, vehicle, ...), never on which thread made it or in what order.
inline std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

}  // namespace velopose::sim
