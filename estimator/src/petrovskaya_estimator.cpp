#include "velopose/estimator/petrovskaya_estimator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "velopose/estimator/lfm_estimator.h"

namespace velopose::estimator {

namespace {

ScalingSeriesParams RaySearchParams(const EstimatorParams& p) {
  ScalingSeriesParams s = p.search;
  s.particles_per_neighbourhood = p.petrovskaya.particles_per_neighbourhood;
  s.max_neighbourhoods = p.petrovskaya.max_neighbourhoods;
  return s;
}

}  // namespace

PetrovskayaEstimator::PetrovskayaEstimator(const EstimatorParams& params)
    : params_(params), search_(RaySearchParams(params)) {
  std::string error;
  if (!params_.Validate(&error)) throw std::invalid_argument(error);
  inflations_ = search_.Inflations();
}

namespace {

// Entry and exit distances of the ray o + t d (box frame) through the box |x| <= hx, |y| <= hy;
// false when it misses.
bool Slabs(double ox, double oy, double dx, double dy, double hx, double hy, double* t_in, double* t_out) {
  double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
  const double o[2] = {ox, oy}, d[2] = {dx, dy}, h[2] = {hx, hy};
  for (int a = 0; a < 2; ++a) {
    if (std::abs(d[a]) < 1e-12) {
      if (std::abs(o[a]) > h[a]) return false;
      continue;
    }
    double t0 = (-h[a] - o[a]) / d[a], t1 = (h[a] - o[a]) / d[a];
    if (t0 > t1) std::swap(t0, t1);
    lo = std::max(lo, t0);
    hi = std::min(hi, t1);
  }
  *t_in = lo;
  *t_out = hi;
  return lo <= hi && hi > 0;
}

}  // namespace

double PetrovskayaEstimator::LogLikelihood(const VirtualScan& scan, const Pose2& pose, double inflation,
                                           int* rays_scored) const {
  const PetrovskayaParams& p = params_.petrovskaya;
  return RayModelLogLikelihood(scan, pose, p.length, p.width, p, inflation, rays_scored);
}

double RayModelLogLikelihood(const VirtualScan& scan, const Pose2& pose, double length, double width,
                             const PetrovskayaParams& p, double inflation, int* rays_scored) {
  const double hl = 0.5 * length, hw = 0.5 * width;
  // The free space the vehicle clears around itself: the box grown by free_band.
  const double gl = hl + p.free_band, gw = hw + p.free_band;
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  // The sensor in the box frame.
  const double ox = pose.x - scan.origin.x(), oy = pose.y - scan.origin.y();
  const double sx = -(c * ox + s * oy), sy = -(-s * ox + c * oy);
  if (rays_scored != nullptr) *rays_scored = 0;
  const int n = scan.num_bins();
  if (std::abs(sx) <= gl && std::abs(sy) <= gw) {
    // The sensor inside the vehicle or its free space: no ray can be scored. As bad as it gets.
    return -std::max(p.cost_through, p.cost_free) * n;
  }
  // The angular extent of the grown box: its corners' bearings relative to its centre's.
  const double centre_bearing = std::atan2(oy, ox);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const double u : {-gl, gl}) {
    for (const double v : {-gw, gw}) {
      const double wx = ox + c * u - s * v, wy = oy + s * u + c * v;
      const double d = WrapPi(std::atan2(wy, wx) - centre_bearing);
      lo = std::min(lo, d);
      hi = std::max(hi, d);
    }
  }
  const double band = p.surface_band + inflation;
  const double scale = p.surface_band / band;
  const double first = std::floor((centre_bearing + lo + M_PI) / scan.bin_width);
  const double last = std::floor((centre_bearing + hi + M_PI) / scan.bin_width);
  double cost = 0.0;
  int scored = 0;
  for (double k = first; k <= last; ++k) {
    int bin = static_cast<int>(k) % n;
    if (bin < 0) bin += n;
    // The ray through the bin's centre, in the box frame.
    const double bearing = -M_PI + (bin + 0.5) * scan.bin_width;
    const double dxw = std::cos(bearing), dyw = std::sin(bearing);
    const double dx = c * dxw + s * dyw, dy = -s * dxw + c * dyw;
    double g_in, g_out;
    if (!Slabs(sx, sy, dx, dy, gl, gw, &g_in, &g_out)) continue;  // passes beside vehicle and free space
    const double z = scan.range[bin];  // +inf: no return in this bearing
    double t_in, t_out;
    if (!Slabs(sx, sy, dx, dy, hl, hw, &t_in, &t_out)) {
      // Beside the box, through its free space: a return there contradicts the hypothesis;
      // anything else says nothing about it.
      if (z >= g_in && z <= g_out) cost += p.cost_free;
      continue;
    }
    ++scored;
    if (z > t_in + band) {
      cost += p.cost_through;  // the ray went through where the side should be
    } else if (z >= t_in - band) {
      cost += p.cost_surface;
    } else if (z >= g_in) {
      cost += p.cost_free;  // a return in the free space in front of the side
    } else {
      cost += p.cost_occluded;  // something in front hides the vehicle
    }
  }
  if (rays_scored != nullptr) *rays_scored = scored;
  return -scale * cost;
}

std::vector<int> PetrovskayaEstimator::RaysOnVehicle(const VirtualScan& scan, const PointsXY& points) const {
  std::vector<int> bins;
  const double tol = params_.petrovskaya.ray_match_tolerance;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double dx = points.x[i] - scan.origin.x(), dy = points.y[i] - scan.origin.y();
    const int bin = scan.BinOf(std::atan2(dy, dx));
    const double z = scan.range[bin];
    if (std::isfinite(z) && std::abs(std::sqrt(dx * dx + dy * dy) - z) <= tol) bins.push_back(bin);
  }
  std::sort(bins.begin(), bins.end());
  bins.erase(std::unique(bins.begin(), bins.end()), bins.end());
  return bins;
}

PoseEstimate PetrovskayaEstimator::DoEstimate(const Cluster& cluster, const ScanContext& context, Rng& rng) const {
  PoseEstimate e;
  const PreparedPoints prep = PreparePoints(cluster, 0.0, params_.max_abs_coordinate, 1.0,
                                             static_cast<std::size_t>(params_.max_points));
  e.num_dropped = prep.num_dropped;
  if (prep.num_valid < static_cast<std::size_t>(params_.min_points)) {
    e.status = Status::kTooFewPoints;
    e.reason = "needs at least " + std::to_string(params_.min_points) + " valid points, got " +
               std::to_string(prep.num_valid);
    return e;
  }
  if (!context.virtual_scan || context.virtual_scan->num_bins() == 0) {
    e.status = Status::kError;
    e.reason = "petrovskaya needs the scan's virtual scan (ScanContext::virtual_scan), and none was given";
    return e;
  }
  const VirtualScan& scan = *context.virtual_scan;
  if ((scan.origin - cluster.sensor_origin).norm() > 1e-6) {
    e.status = Status::kError;
    e.reason = "the virtual scan's origin is not the cluster's sensor origin";
    return e;
  }
  // The method sees the vehicle only through the rays that end on it.
  const std::vector<int> rays = RaysOnVehicle(scan, prep.points);
  e.num_used = rays.size();
  if (rays.size() < static_cast<std::size_t>(params_.petrovskaya.min_rays)) {
    e.status = Status::kNotVisible;
    e.reason = "no ray of the virtual scan ends on the vehicle (" + std::to_string(rays.size()) + " of at least " +
               std::to_string(params_.petrovskaya.min_rays) + "): hidden in the top view";
    return e;
  }
  // Start where the paper starts its own search: the min-area rectangle of what the method sees,
  // the virtual scan's returns on the vehicle.
  PointsXY seen;
  for (const int bin : rays) {
    const double bearing = -M_PI + (bin + 0.5) * scan.bin_width;
    seen.x.push_back(static_cast<float>(scan.origin.x() + scan.range[bin] * std::cos(bearing)));
    seen.y.push_back(static_cast<float>(scan.origin.y() + scan.range[bin] * std::sin(bearing)));
    seen.weight.push_back(1.0f);
  }
  Pose2 initial;
  MinAreaRectPose(seen, &initial, nullptr, nullptr);
  const PoseScorer score = [&](const Pose2& pose, int level) {
    return LogLikelihood(scan, pose, inflations_[level]);
  };
  const ScalingSeriesResult r = search_.Estimate(initial, 0.5 * params_.petrovskaya.length, score, rng);
  e.pose = {r.best.x, r.best.y, WrapHalfPi(r.best.yaw)};
  e.score = r.score;
  e.poses_evaluated = r.poses_evaluated;
  e.status = Status::kOk;
  return e;
}

}  // namespace velopose::estimator
