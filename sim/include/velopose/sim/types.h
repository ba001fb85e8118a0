#pragma once
// Small value types of the testbed. Frames and units: ../../../../docs (design: world x east,
// y north; sensor x forward, y left, z up; metres, seconds, radians; yaw counter-clockwise).

#include <cmath>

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

}  // namespace velopose::sim
