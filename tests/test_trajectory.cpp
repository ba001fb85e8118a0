// The ego's circle trajectories (the open-square scenario, the paper's Table I protocol).
#include <cmath>

#include <gtest/gtest.h>

#include "velopose/sim/trajectory.h"

namespace velopose::sim {
namespace {

TEST(CircleTrajectory, DrivesEachRadiusBothWaysAlongTheCircle) {
  CircleTrajectory c;
  c.center_x = 2;
  c.center_y = -1;
  c.radii = {5, 10, 15, 20, 25};
  c.clockwise = {true, false};
  c.speed = 4;
  c.segment_duration = 20;
  c.start_angle = -M_PI_2;
  std::string error;
  ASSERT_TRUE(c.Validate(&error)) << error;
  EXPECT_EQ(c.segments(), 10);
  // 2000 scans at 10 Hz: 200 on each of the ten (radius, direction) segments.
  for (int k = 0; k < 2000; ++k) {
    const double t = k * 0.1;
    const int seg = k / 200;
    const double r = c.radii[seg / 2];
    const bool cw = seg % 2 == 0;
    const PlanarPose p = c.At(t);
    EXPECT_NEAR(std::hypot(p.x - 2, p.y + 1), r, 1e-9) << k;
    // Heading along the circle: perpendicular to the radius, turning the right way.
    const double radial = std::atan2(p.y + 1, p.x - 2);
    EXPECT_NEAR(std::remainder(p.yaw - radial - (cw ? -M_PI_2 : M_PI_2), 2 * M_PI), 0.0, 1e-9) << k;
    // Moving at the given speed.
    if (k % 200 < 199) {
      const PlanarPose q = c.At(t + 0.1);
      EXPECT_NEAR(std::hypot(q.x - p.x, q.y - p.y), 4 * 0.1, 1e-3) << k;
    }
  }
  // A spin that starts on a segment ends on it: no jump to the next circle in mid-spin.
  const PlanarPose last = c.At(19.9), end = c.At(20.0, c.SegmentOf(19.9));
  EXPECT_NEAR(std::hypot(end.x - 2, end.y + 1), 5.0, 1e-9);
  EXPECT_NEAR(std::hypot(end.x - last.x, end.y - last.y), 0.4, 1e-3);
  EXPECT_EQ(c.SegmentOf(20.0), 1);
  c.radii = {};
  EXPECT_FALSE(c.Validate(&error));
  EXPECT_EQ(error, "CircleTrajectory::radii must list at least one radius");
}

}  // namespace
}  // namespace velopose::sim
