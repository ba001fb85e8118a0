#include "velopose/estimator/virtual_scan.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "velopose/estimator/check_field.h"

namespace velopose::estimator {

bool VirtualScanParams::Validate(std::string* error) const {
  auto fail = [&](const char* field, const char* bound, double v) {
    return CheckField(false, std::string("VirtualScanParams::") + field, bound, v, error);
  };
  if (!(std::isfinite(bin_width_deg) && bin_width_deg >= 0.01 && bin_width_deg <= 10))
    return fail("bin_width_deg", "in [0.01, 10]", bin_width_deg);
  if (!(std::isfinite(min_range) && min_range >= 0 && min_range <= 100)) return fail("min_range", "in [0, 100]", min_range);
  if (!std::isfinite(z_min)) return fail("z_min", "finite", z_min);
  if (!(std::isfinite(z_max) && z_max > z_min)) return fail("z_max", "finite and > z_min", z_max);
  return true;
}

VirtualScan BuildVirtualScan(const std::vector<Eigen::Vector3f>& obstacle_points, const Eigen::Vector2d& origin,
                             const VirtualScanParams& params) {
  std::string error;
  if (!params.Validate(&error)) throw std::invalid_argument(error);
  VirtualScan scan;
  scan.origin = origin;
  const int bins = std::max(1, static_cast<int>(std::lround(360.0 / params.bin_width_deg)));
  scan.bin_width = 2.0 * M_PI / bins;
  scan.range.assign(bins, std::numeric_limits<float>::infinity());
  const double min_r2 = params.min_range * params.min_range;
  for (const Eigen::Vector3f& p : obstacle_points) {
    if (!p.allFinite() || p.z() < params.z_min || p.z() > params.z_max) continue;
    const double dx = p.x() - origin.x(), dy = p.y() - origin.y();
    const double r2 = dx * dx + dy * dy;
    if (r2 < min_r2) continue;
    float& slot = scan.range[scan.BinOf(std::atan2(dy, dx))];
    slot = std::min(slot, static_cast<float>(std::sqrt(r2)));
  }
  return scan;
}

}  // namespace velopose::estimator
