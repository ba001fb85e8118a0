#include "velopose/estimator/types.h"

#include <cmath>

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

std::vector<std::string> CheckNames(std::uint32_t checks) {
  std::vector<std::string> names;
  if (checks & kFlipCheck) names.emplace_back("flip");
  if (checks & kSeeThroughCheck) names.emplace_back("see_through");
  if (checks & kRayAboveHeight) names.emplace_back("ray_above_height");
  return names;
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
