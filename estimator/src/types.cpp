#include "velopose/estimator/types.h"

#include <cmath>
#include <utility>

namespace velopose::estimator {

const char* ToString(Status status) {
  switch (status) {
    case Status::kOk: return "ok";
    case Status::kTooFewPoints: return "too_few_points";
    case Status::kNotVisible: return "not_visible";
    case Status::kError: return "error";
  }
  return "error";
}

namespace {

constexpr std::pair<Check, const char*> kCheckNames[] = {
    {kFlipCheck, "flip"}, {kSeeThroughCheck, "see_through"}, {kRayAboveHeight, "ray_above_height"},
    {kFrontCheck, "front"}};

}  // namespace

std::vector<std::string> CheckNames(std::uint32_t checks) {
  std::vector<std::string> names;
  for (const auto& [bit, name] : kCheckNames) {
    if (checks & bit) names.emplace_back(name);
  }
  return names;
}

bool CheckOfName(const std::string& name, std::uint32_t* bit) {
  for (const auto& [b, n] : kCheckNames) {
    if (name == n) {
      *bit = b;
      return true;
    }
  }
  return false;
}

double WrapPi(double angle) {
  double a = std::remainder(angle, 2.0 * M_PI);  // [-pi, pi]
  if (a <= -M_PI) a += 2.0 * M_PI;
  return a;
}

double WrapHalfPiFar(double angle) {
  double a = std::remainder(angle, M_PI);  // [-pi/2, pi/2]
  if (a <= -M_PI_2) a += M_PI;
  return a;
}

Pose2 Compose(const Pose2& frame, const Pose2& p) {
  const double c = std::cos(frame.yaw), s = std::sin(frame.yaw);
  return {frame.x + c * p.x - s * p.y, frame.y + s * p.x + c * p.y, WrapPi(frame.yaw + p.yaw)};
}

Pose2 Relative(const Pose2& frame, const Pose2& p) {
  const double c = std::cos(frame.yaw), s = std::sin(frame.yaw);
  const double dx = p.x - frame.x, dy = p.y - frame.y;
  return {c * dx + s * dy, -s * dx + c * dy, p.yaw - frame.yaw};
}

Pose2 Interpolate(const Pose2& a, const Pose2& b, double s) {
  return {a.x + s * (b.x - a.x), a.y + s * (b.y - a.y), WrapPi(a.yaw + s * WrapPi(b.yaw - a.yaw))};
}

double OrientationError(double yaw_a, double yaw_b) { return std::abs(WrapHalfPi(yaw_a - yaw_b)); }
double HeadingError(double yaw_a, double yaw_b) { return std::abs(WrapPi(yaw_a - yaw_b)); }

int VirtualScan::BinOf(double angle) const {
  const int n = num_bins();
  if (n == 0) return 0;
  int bin = static_cast<int>(std::floor((WrapPi(angle) + M_PI) / bin_width));
  if (bin >= n) bin -= n;  // bearing pi is bin 0's -pi
  if (bin < 0) bin = 0;
  return bin;
}

}  // namespace velopose::estimator
