#include "velopose/sim/trajectory.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace velopose::sim {

bool CircleTrajectory::Validate(std::string* error) const {
  auto fail = [&](const char* m) {
    if (error != nullptr) *error = m;
    return false;
  };
  if (radii.empty()) return fail("CircleTrajectory::radii must list at least one radius");
  for (double r : radii) {
    if (!(r > 0 && std::isfinite(r))) return fail("CircleTrajectory::radii must be > 0");
  }
  if (clockwise.empty()) return fail("CircleTrajectory::clockwise must list at least one direction");
  if (!(speed > 0 && std::isfinite(speed))) return fail("CircleTrajectory::speed must be > 0");
  if (!(segment_duration > 0 && std::isfinite(segment_duration))) return fail("CircleTrajectory::segment_duration must be > 0");
  if (!std::isfinite(center_x + center_y + start_angle)) return fail("CircleTrajectory::center and start_angle must be finite");
  return true;
}

int CircleTrajectory::SegmentOf(double t) const {
  return std::clamp(static_cast<int>(std::floor(t / segment_duration + 1e-9)), 0, segments() - 1);
}

PlanarPose CircleTrajectory::At(double t, int seg) const {
  const double tau = t - seg * segment_duration;
  const double r = radii[static_cast<std::size_t>(seg) / clockwise.size()];
  const bool cw = clockwise[static_cast<std::size_t>(seg) % clockwise.size()];
  const double theta = start_angle + (cw ? -1.0 : 1.0) * speed * tau / r;
  // Counter-clockwise motion heads 90 degrees left of the radius, clockwise 90 degrees right.
  return {center_x + r * std::cos(theta), center_y + r * std::sin(theta), WrapAngle(theta + (cw ? -M_PI_2 : M_PI_2))};
}

}  // namespace velopose::sim
