#include "velopose/sim/types.h"

#include "velopose/sim/world.h"

namespace velopose::sim {

double WrapAngle(double a) {
  if (a > -M_PI && a <= M_PI) return a;
  if (a > M_PI && a <= 3 * M_PI) return a - 2 * M_PI;
  if (a > -3 * M_PI && a <= -M_PI) return a + 2 * M_PI;
  a = std::remainder(a, 2.0 * M_PI);
  if (a <= -M_PI) a += 2.0 * M_PI;
  return a;
}

PlanarPose Interpolate(const PlanarPose& a, const PlanarPose& b, double s) {
  return {a.x + s * (b.x - a.x), a.y + s * (b.y - a.y), WrapAngle(a.yaw + s * WrapAngle(b.yaw - a.yaw))};
}

PlanarPose Relative(const PlanarPose& frame, const PlanarPose& p) {
  const double c = std::cos(frame.yaw), s = std::sin(frame.yaw);
  const double dx = p.x - frame.x, dy = p.y - frame.y;
  return {c * dx + s * dy, -s * dx + c * dy, WrapAngle(p.yaw - frame.yaw)};
}

PlanarPose Compose(const PlanarPose& frame, const PlanarPose& p) {
  const double c = std::cos(frame.yaw), s = std::sin(frame.yaw);
  return {frame.x + c * p.x - s * p.y, frame.y + s * p.x + c * p.y, WrapAngle(frame.yaw + p.yaw)};
}

std::vector<Eigen::Vector2d> Footprint(const PlanarPose& pose, double length, double width) {
  std::vector<Eigen::Vector2d> corners;
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  for (const auto& [u, v] : {std::pair{0.5, 0.5}, {-0.5, 0.5}, {-0.5, -0.5}, {0.5, -0.5}}) {
    const double x = u * length, y = v * width;
    corners.emplace_back(pose.x + c * x - s * y, pose.y + s * x + c * y);
  }
  return corners;
}

}  // namespace velopose::sim
