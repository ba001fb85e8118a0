#include "velopose/estimator/point_preparation.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>

namespace velopose::estimator {

bool IsValidPoint(const Eigen::Vector3f& p, const Eigen::Vector2d& origin, double max_abs_coordinate) {
  const bool finite = std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
  return finite && std::abs(p.x() - origin.x()) <= max_abs_coordinate &&
         std::abs(p.y() - origin.y()) <= max_abs_coordinate;
}

std::ptrdiff_t HighestValidPoint(const Cluster& cluster, double max_abs_coordinate) {
  std::ptrdiff_t top = -1;
  for (std::size_t i = 0; i < cluster.points.size(); ++i) {
    const Eigen::Vector3f& p = cluster.points[i];
    if (IsValidPoint(p, cluster.sensor_origin, max_abs_coordinate) &&
        (top < 0 || p.z() > cluster.points[static_cast<std::size_t>(top)].z()))
      top = static_cast<std::ptrdiff_t>(i);
  }
  return top;
}

std::string TooFewPointsReason(const PreparedPoints& prep, std::size_t needed) {
  return "needs at least " + std::to_string(needed) + " valid points, got " + std::to_string(prep.num_valid) +
         (prep.num_dropped > 0 ? " (" + std::to_string(prep.num_dropped) + " dropped as non-finite or too far)"
                               : std::string());
}

PreparedPoints PreparePoints(const Cluster& cluster, const PointRule& rule) {
  return PreparePoints(cluster, rule.voxel_size, rule.max_abs_coordinate, rule.weight_exponent, rule.max_points);
}

PreparedPoints PreparePoints(const Cluster& cluster, double voxel_size, double max_abs_coordinate,
                             double weight_exponent, std::size_t max_points) {
  PreparedPoints out;
  const double ox = cluster.sensor_origin.x(), oy = cluster.sensor_origin.y();
  auto valid = [&](const Eigen::Vector3f& p) { return IsValidPoint(p, cluster.sensor_origin, max_abs_coordinate); };
  // A first pass counts the valid points, so that the copies below never hold more than
  // max_points of them, however large the cluster.
  for (const Eigen::Vector3f& p : cluster.points) out.num_valid += valid(p);
  out.num_dropped = cluster.points.size() - out.num_valid;
  max_points = std::max<std::size_t>(max_points, 1);
  const std::size_t stride = (out.num_valid + max_points - 1) / max_points;
  std::vector<double> xs, ys;
  xs.reserve(std::min(out.num_valid, max_points));
  ys.reserve(std::min(out.num_valid, max_points));
  std::size_t seen = 0;
  for (const Eigen::Vector3f& p : cluster.points) {
    if (!valid(p)) continue;
    if (seen++ % std::max<std::size_t>(stride, 1) != 0) continue;
    xs.push_back(p.x());
    ys.push_back(p.y());
  }
  out.num_thinned = out.num_valid - xs.size();
  if (voxel_size <= 0) {
    out.points.x.assign(xs.begin(), xs.end());
    out.points.y.assign(ys.begin(), ys.end());
    out.points.weight.assign(xs.size(), 1.f);
    return out;
  }
  // Cells sorted by (cx, cy), points within a cell in input order. |coordinate| <= 1e4 m and
  // voxel_size >= 1 mm keep each index within 2^24, so one 64-bit key holds both.
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(xs.size());
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const auto cx = static_cast<std::int64_t>(std::floor((xs[i] - ox) / voxel_size)) + (1 << 30);
    const auto cy = static_cast<std::int64_t>(std::floor((ys[i] - oy) / voxel_size)) + (1 << 30);
    keyed[i] = {(static_cast<std::uint64_t>(cx) << 32) | static_cast<std::uint64_t>(cy), static_cast<std::uint32_t>(i)};
  }
  std::sort(keyed.begin(), keyed.end());
  for (std::size_t k = 0; k < keyed.size();) {
    const std::uint64_t key = keyed[k].first;
    double sx = 0, sy = 0;
    std::size_t n = 0;
    for (; k < keyed.size() && keyed[k].first == key; ++k, ++n) {
      sx += xs[keyed[k].second];
      sy += ys[keyed[k].second];
    }
    out.points.x.push_back(static_cast<float>(sx / n));
    out.points.y.push_back(static_cast<float>(sy / n));
    out.points.weight.push_back(static_cast<float>(std::pow(static_cast<double>(n), weight_exponent)));
  }
  double total = 0;
  for (float w : out.points.weight) total += w;
  const double scale = out.points.weight.empty() ? 1.0 : out.points.weight.size() / total;
  for (float& w : out.points.weight) w = static_cast<float>(w * scale);
  return out;
}

}  // namespace velopose::estimator
