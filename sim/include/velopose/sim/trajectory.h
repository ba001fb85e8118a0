#pragma once
// Scripted ego motion: circles round a point, as the paper's Table I protocol drives round its
// target (clockwise and counter-clockwise at several radii).

#include <string>
#include <vector>

#include "velopose/sim/types.h"

namespace velopose::sim {

struct CircleTrajectory {
  double center_x = 0, center_y = 0;  // [m]
  std::vector<double> radii{10.0};    // [m], driven one after the other
  std::vector<bool> clockwise{true};  // for each radius, every direction listed, in this order
  double speed = 5.0;                 // [m/s] along the circle
  double segment_duration = 20.0;     // [s] on each (radius, direction) before the next
  double start_angle = 0.0;           // [rad], bearing of the start point from the centre

  bool Validate(std::string* error) const;
  // The ego's pose at time t [s] since the start: position on the circle, heading along it.
  // Past the last segment the ego stays on it.
  PlanarPose At(double t) const { return At(t, SegmentOf(t)); }
  // The same on a given segment, continued past its end: a spin that starts on one segment
  // ends on it too, rather than jumping to the next circle in mid-spin.
  PlanarPose At(double t, int segment) const;
  int SegmentOf(double t) const;
  int segments() const { return static_cast<int>(radii.size() * clockwise.size()); }
};

}  // namespace velopose::sim
