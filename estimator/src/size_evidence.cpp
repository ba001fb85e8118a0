#include "size_evidence.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "velopose/estimator/point_preparation.h"

namespace velopose::estimator {

HeightEvidence HeightEvidenceOf(const Cluster& cluster, const RangeImage* image, const SizeClassParams& sp,
                                double max_abs_coordinate) {
  HeightEvidence height;
  const std::ptrdiff_t top_index = HighestValidPoint(cluster, max_abs_coordinate);
  if (std::isfinite(cluster.ground_z) && top_index >= 0) {
    const Eigen::Vector3f& p = cluster.points[static_cast<std::size_t>(top_index)];
    const double top = p.z() - cluster.ground_z;
    height.low = top - sp.height_tolerance;
    const double dx = p.x() - cluster.sensor_origin.x(), dy = p.y() - cluster.sensor_origin.y();
    const double r = std::hypot(dx, dy);
    const double above = image != nullptr ? HeightOfRayAbove(*image, p, r, std::atan2(dy, dx), sp.range_tolerance)
                                          : std::numeric_limits<double>::quiet_NaN();
    if (std::isfinite(above)) {
      height.high = above - cluster.ground_z + sp.height_tolerance;
      height.ray_above = true;
    } else {
      double top_elevation = -M_PI_2;
      for (const Eigen::Vector3f& q : cluster.points) {
        if (!q.allFinite()) continue;
        const double rq = std::hypot(q.x() - cluster.sensor_origin.x(), q.y() - cluster.sensor_origin.y());
        top_elevation = std::max(top_elevation, std::atan2(static_cast<double>(q.z()), rq));
      }
      if (top_elevation < (sp.max_elevation_deg - sp.elevation_margin_deg) * M_PI / 180.0)
        height.high = top + sp.height_tolerance;
    }
  }
  return height;
}

double HeightOfRayAbove(const RangeImage& image, const Eigen::Vector3f& top, double r, double a, double tolerance) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (image.num_rings <= 0 || image.num_bins <= 0 || !(r > 0)) return nan;
  const int bin = image.BinOf(a);
  const double tan_top = top.z() / r;
  // The point's ring: of the rings whose cell holds a return at its range and bearing (on a
  // vertical face every ring of one firing does), the one of nearest elevation; else, when the
  // point is not its cell's nearest return, the ring of nearest elevation.
  int ring = -1, held = -1;
  double nearest = std::numeric_limits<double>::infinity(), nearest_held = nearest;
  for (int k = 0; k < image.num_rings; ++k) {
    const double t = image.tan_elevation[k];
    if (!std::isfinite(t)) continue;
    const double d = std::abs(t - tan_top);
    const std::size_t cell = static_cast<std::size_t>(k) * image.num_bins + bin;
    if (std::abs(image.range[cell] - r) < 1e-3 && std::abs(image.bearing[cell] - a) < 1e-5 && d < nearest_held) {
      nearest_held = d;
      held = k;
    }
    if (d < nearest) {
      nearest = d;
      ring = k;
    }
  }
  if (held >= 0) ring = held;
  if (ring < 0) return nan;
  // Rings above with no return at all (NaN) passed too, at an elevation not known: skipped.
  for (int j = ring + 1; j < image.num_rings; ++j) {
    const double t = image.tan_elevation[j];
    if (!std::isfinite(t)) continue;
    for (int d = -1; d <= 1; ++d) {
      const int b = (bin + d + image.num_bins) % image.num_bins;
      if (image.range[static_cast<std::size_t>(j) * image.num_bins + b] < r - tolerance) return nan;
    }
    return r * t;
  }
  return nan;
}

double ShareWithin(const SizeClass& c, const HeightEvidence& h) {
  const double lo = std::max(c.min_height, h.low), hi = std::min(c.max_height, h.high);
  if (!(hi >= lo)) return 0.0;
  if (!(c.max_height > c.min_height)) return 1.0;
  return (hi - lo) / (c.max_height - c.min_height);
}

}  // namespace velopose::estimator
