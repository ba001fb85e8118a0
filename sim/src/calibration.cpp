#include "velopose/sim/calibration.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace velopose::sim {

bool Hdl64eCalibration::Validate(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error != nullptr) *error = m;
    return false;
  };
  if (lasers.size() != 64) return fail("lasers: an HDL-64E has 64 lasers, got " + std::to_string(lasers.size()));
  std::vector<bool> seen(64, false);
  for (std::size_t i = 0; i < lasers.size(); ++i) {
    const LaserCalibration& l = lasers[i];
    const std::string where = "lasers[" + std::to_string(i) + "]";
    if (l.laser_id < 0 || l.laser_id >= 64) return fail(where + ".laser_id must be in [0, 63] (got " + std::to_string(l.laser_id) + ")");
    if (seen[l.laser_id]) return fail(where + ".laser_id " + std::to_string(l.laser_id) + " appears twice");
    seen[l.laser_id] = true;
    if (!std::isfinite(l.vert_correction) || std::abs(l.vert_correction) >= M_PI_2) return fail(where + ".vert_correction must be in (-pi/2, pi/2)");
    if (!std::isfinite(l.rot_correction) || std::abs(l.rot_correction) > M_PI) return fail(where + ".rot_correction must be in [-pi, pi]");
    if (!std::isfinite(l.vert_offset_correction) || std::abs(l.vert_offset_correction) > 1.0) return fail(where + ".vert_offset_correction must be within 1 m");
    if (!std::isfinite(l.horiz_offset_correction) || std::abs(l.horiz_offset_correction) > 1.0) return fail(where + ".horiz_offset_correction must be within 1 m");
  }
  return true;
}

std::vector<int> Hdl64eCalibration::RingOfLaser() const {
  std::vector<int> order(lasers.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return lasers[a].vert_correction < lasers[b].vert_correction; });
  std::vector<int> ring(lasers.size());
  for (std::size_t r = 0; r < order.size(); ++r) ring[lasers[order[r]].laser_id] = static_cast<int>(r);
  return ring;
}

}  // namespace velopose::sim
