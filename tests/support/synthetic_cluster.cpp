#include "support/synthetic_cluster.h"

#include <algorithm>
#include <cmath>

namespace velopose::synthetic {

std::vector<double> Hdl64eElevations() {
  std::vector<double> e;
  for (int i = 0; i < 32; ++i) e.push_back((-24.33 + 0.5 * i) * M_PI / 180.0);       // lower block
  for (int i = 0; i < 32; ++i) e.push_back((-8.33 + (10.33 / 31.0) * i) * M_PI / 180.0);  // upper block
  std::sort(e.begin(), e.end());
  return e;
}

double Gaussian(estimator::Rng& rng) {
  const double u1 = 1.0 - estimator::UniformUnit(rng);  // (0, 1]
  const double u2 = estimator::UniformUnit(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

std::vector<BoxTarget> TargetGrid(int headings) {
  std::vector<BoxTarget> targets;
  for (double range : {5.0, 7.5, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0}) {
    for (int b = 0; b < 8; ++b) {
      const double bearing = b * M_PI / 4 + 0.1 * range;
      for (int h = 0; h < headings; ++h) {
        BoxTarget t;
        t.pose = {range * std::cos(bearing), range * std::sin(bearing),
                  estimator::WrapHalfPi(h * M_PI / headings + 0.05 * b)};
        targets.push_back(t);
      }
    }
  }
  return targets;
}

estimator::Cluster SyntheticCluster(const BoxTarget& box, const SyntheticScanParams& params, estimator::Rng& rng) {
  const double c = std::cos(box.pose.yaw), s = std::sin(box.pose.yaw);
  const double hx = 0.5 * box.length, hy = 0.5 * box.width;
  // Bearing span of the box's corners, relative to the bearing of its centre.
  const double centre_bearing = std::atan2(box.pose.y, box.pose.x);
  double lo = 0, hi = 0;
  for (double sx : {-1.0, 1.0}) {
    for (double sy : {-1.0, 1.0}) {
      const double x = box.pose.x + c * sx * hx - s * sy * hy;
      const double y = box.pose.y + s * sx * hx + c * sy * hy;
      const double b = estimator::WrapPi(std::atan2(y, x) - centre_bearing);
      lo = std::min(lo, b);
      hi = std::max(hi, b);
    }
  }
  const double step = params.azimuth_step_deg * M_PI / 180.0;
  // Azimuths on the sensor's fixed firing grid k * step.
  const long k0 = static_cast<long>(std::floor((centre_bearing + lo) / step)) - 1;
  const long k1 = static_cast<long>(std::ceil((centre_bearing + hi) / step)) + 1;
  const double h = params.sensor_height;
  // Ray origin in the box frame (box base at z = 0).
  const double ox = c * (0 - box.pose.x) + s * (0 - box.pose.y);
  const double oy = -s * (0 - box.pose.x) + c * (0 - box.pose.y);
  const double oz = h;
  estimator::Cluster cluster;
  for (double elevation : Hdl64eElevations()) {
    const double ce = std::cos(elevation), se = std::sin(elevation);
    for (long k = k0; k <= k1; ++k) {
      const double az = k * step;
      const double dx_s = ce * std::cos(az), dy_s = ce * std::sin(az), dz = se;
      const double dx = c * dx_s + s * dy_s, dy = -s * dx_s + c * dy_s;
      // Slab test against [-hx, hx] x [-hy, hy] x [0, height].
      double t0 = 0.0, t1 = 1e9;
      const double o[3] = {ox, oy, oz}, d[3] = {dx, dy, dz};
      const double lo_b[3] = {-hx, -hy, 0.0}, hi_b[3] = {hx, hy, box.height};
      bool hit = true;
      for (int a = 0; a < 3 && hit; ++a) {
        if (std::abs(d[a]) < 1e-12) {
          hit = o[a] >= lo_b[a] && o[a] <= hi_b[a];
          continue;
        }
        double ta = (lo_b[a] - o[a]) / d[a], tb = (hi_b[a] - o[a]) / d[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
        hit = t0 <= t1;
      }
      if (!hit || t0 <= 0.0) continue;
      const double r = t0 + params.range_noise * Gaussian(rng);
      const double z = h + r * dz;
      if (z < params.min_z) continue;
      if (!params.roof && h + t0 * dz > box.height - 1e-6) continue;
      cluster.points.emplace_back(static_cast<float>(r * dx_s), static_cast<float>(r * dy_s),
                                  static_cast<float>(r * dz));
    }
  }
  return cluster;
}

}  // namespace velopose::synthetic
