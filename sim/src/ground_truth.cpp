// SpinGroundTruth (ground_truth.h) and XyOccluded (hdl64e_scanner.h): the top view of a spin.
#include "ground_truth.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Core>

#include "velopose/sim/hdl64e_scanner.h"

namespace velopose::sim {
namespace {

// A target's extent as seen from the sensor: bearing of its centre, angular half-width and
// the distance of its far corner.
struct Sector {
  double bearing, half_width, far;
  // The bearing's direction and the cosine and sine of the half-width, for Disc::Overlaps's
  // quick test.
  double cos_bearing, sin_bearing, cos_half, sin_half;
};

Sector SectorOf(const Eigen::Vector2d& sensor, const std::vector<Eigen::Vector2d>& poly) {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const auto& p : poly) c += p;
  c /= static_cast<double>(poly.size());
  double r = 0, far = 0;
  for (const auto& p : poly) {
    r = std::max(r, (p - c).norm());
    far = std::max(far, (p - sensor).norm());
  }
  const double d = (c - sensor).norm();
  const double bearing = std::atan2(c.y() - sensor.y(), c.x() - sensor.x()), half = d > r ? std::asin(r / d) : M_PI;
  return {bearing, half, far, std::cos(bearing), std::sin(bearing), std::cos(half), std::sin(half)};
}

// A bounding disc; Overlaps: could anything in it lie nearer than the sector's far corner at
// one of its bearings?
struct Disc {
  Eigen::Vector2d centre;
  double radius;
  const std::vector<Eigen::Vector2d>* polygon;
  bool Overlaps(const Eigen::Vector2d& sensor, const Sector& s) const {
    const double d = (centre - sensor).norm();
    if (d - radius >= s.far) return false;
    if (d <= radius) return true;
    const double ux = centre.x() - sensor.x(), uy = centre.y() - sensor.y();
    if (s.half_width < M_PI) {
      // The test below, gap <= half_width + asin(radius / d) with both sides in [0, pi), by
      // their cosines, without atan2 and asin: cos(gap) from the dot product, cos of the sum
      // from the parts'. Both are within 1e-15 of the exact values, so a difference of more
      // than 1e-9 decides as the angles would; the rare closer calls take the angles.
      const double q = radius / d;
      const double cos_gap = (ux * s.cos_bearing + uy * s.sin_bearing) / d;
      const double cos_limit = s.cos_half * std::sqrt(1 - q * q) - s.sin_half * q;
      constexpr double kMargin = 1e-9;
      if (cos_gap < cos_limit - kMargin) return false;
      if (cos_gap > cos_limit + kMargin) return true;
    }
    const double gap = std::abs(WrapAngle(std::atan2(uy, ux) - s.bearing));
    return gap <= s.half_width + std::asin(radius / d);
  }
};

Disc DiscOf(const std::vector<Eigen::Vector2d>& poly) {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const auto& p : poly) c += p;
  c /= static_cast<double>(poly.size());
  double r = 0;
  for (const auto& p : poly) r = std::max(r, (p - c).norm());
  return {c, r, &poly};
}

// Nearest distance along the ray from `o` with unit direction `d` to the polygon's boundary, or
// +inf if it misses.
double RayPolygon(const Eigen::Vector2d& o, const Eigen::Vector2d& d, const std::vector<Eigen::Vector2d>& poly) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d a = poly[i], e = poly[(i + 1) % poly.size()] - a;
    const double den = d.x() * e.y() - d.y() * e.x();
    if (std::abs(den) < 1e-12) continue;
    const Eigen::Vector2d w = a - o;
    const double t = (w.x() * e.y() - w.y() * e.x()) / den;  // along the ray
    const double u = (w.x() * d.y() - w.y() * d.x()) / den;  // along the edge
    if (t >= 0 && u >= 0 && u <= 1) best = std::min(best, t);
  }
  return best;
}


// The spin's top view: the vehicles' outlines at any time of the spin, and bounding discs of
// every footprint over the spin, for a cheap first cut of the occluders.
class TopView {
 public:
  explicit TopView(const SpinTruthInputs& in) : in_(in), vehicles_(*in.vehicles) {
    swept_.resize(vehicles_.size());
    for (std::size_t j = 0; j < vehicles_.size(); ++j) {
      const SpinVehicle& w = vehicles_[j];
      const Eigen::Vector2d a(w.box.pose.x, w.box.pose.y), b(w.end.x, w.end.y);
      swept_[j] = {0.5 * (a + b), 0.5 * (a - b).norm() + 0.5 * std::hypot(w.box.length, w.box.width), nullptr};
    }
    for (const StaticBox& b : in.world->boxes) scenery_polygons_.push_back(Footprint(b.pose, b.length, b.width));
    for (const Building& b : in.world->buildings) scenery_polygons_.push_back(b.footprint);
    for (const auto& poly : scenery_polygons_) scenery_.push_back(DiscOf(poly));
  }

  // A vehicle's silhouette in the top view at a pose: its body's outline, or its box's footprint.
  std::vector<Eigen::Vector2d> Outline(std::size_t k, const PlanarPose& pose) const {
    const VehicleBox& b = vehicles_[k].box;
    if (in_.outlines[k] == nullptr) return Footprint(pose, b.length, b.width);
    std::vector<Eigen::Vector2d> out;
    const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
    for (const auto& q : *in_.outlines[k]) out.emplace_back(pose.x + c * q[0] - s * q[1], pose.y + s * q[0] + c * q[1]);
    return out;
  }

  // Vehicle k at `pose` (spin fraction s) seen from `sensor`. Occluders: other vehicles where
  // they were at s, and the scenery; only those whose footprint (over the whole spin) comes
  // nearer than this one's far corner and overlaps its bearings can hide it.
  bool Occluded(std::size_t k, const PlanarPose& pose, double s, const Eigen::Vector2d& sensor) const {
    const std::vector<Eigen::Vector2d> target = Outline(k, pose);
    const Sector mine = SectorOf(sensor, target);
    std::vector<std::vector<Eigen::Vector2d>> others;
    for (std::size_t j = 0; j < vehicles_.size(); ++j) {
      if (j == k || !swept_[j].Overlaps(sensor, mine)) continue;
      others.push_back(Outline(j, vehicles_[j].At(s)));
    }
    for (const Disc& d : scenery_) {
      if (d.Overlaps(sensor, mine)) others.push_back(*d.polygon);
    }
    const Hdl64eParams& p = *in_.params;
    const double bearing_step = 2.0 * M_PI * p.rate_hz / p.firing_rate_hz;  // the sensor's resolution
    return XyOccluded(sensor, target, others, bearing_step);
  }

 private:
  const SpinTruthInputs& in_;
  const std::vector<SpinVehicle>& vehicles_;
  std::vector<Disc> swept_, scenery_;
  std::vector<std::vector<Eigen::Vector2d>> scenery_polygons_;
};

// Vehicle k's truth: its pose at its reference time (its points' mean firing time), in the
// world and in the sensor frame of that time, and at the spin's end.
ObjectTruth ObjectTruthOf(const SpinTruthInputs& in, const TopView& view, std::size_t k) {
  const SpinVehicle& v = (*in.vehicles)[k];
  ObjectTruth o;
  o.id = v.box.id;
  o.sumo_id = v.box.sumo_id;
  o.type = v.box.type;
  o.length = v.box.length;
  o.width = v.box.width;
  o.height = v.box.height;
  o.body = v.box.body;
  o.num_points = in.points[k];
  o.reference_time = o.num_points > 0 ? static_cast<double>(in.column_sum[k]) / static_cast<double>(o.num_points) /
                                            in.params->firing_rate_hz
                                      : 0.0;
  const double s_ref = o.reference_time / in.duration;
  const SensorPose s0 = in.sensor.At(s_ref), s1 = in.sensor.At(1.0);
  o.pose_world = v.At(s_ref);
  o.pose = Relative({s0.x, s0.y, s0.yaw}, o.pose_world);
  o.pose_end_world = v.At(1.0);
  o.pose_end = Relative({s1.x, s1.y, s1.yaw}, o.pose_end_world);
  if (in.duration > 0) {
    const PlanarPose a = v.At(0.0);
    o.vx_world = (o.pose_end_world.x - a.x) / in.duration;
    o.vy_world = (o.pose_end_world.y - a.y) / in.duration;
    o.yaw_rate = WrapAngle(o.pose_end_world.yaw - a.yaw) / in.duration;
  }
  o.range = std::hypot(o.pose.x, o.pose.y);
  if (o.num_points > 0) o.xy_occluded = view.Occluded(k, o.pose_world, s_ref, Eigen::Vector2d(s0.x, s0.y));
  return o;
}


}  // namespace

GroundTruth SpinGroundTruth(const SpinTruthInputs& in) {
  GroundTruth gt;
  gt.frame = in.frame;
  gt.time_start = in.time_start;
  gt.time_end = in.time_start + in.duration;
  gt.sensor_pose_world = in.sensor.At(0.0);
  gt.sensor_pose_end_world = in.sensor.At(1.0);
  gt.objects.resize(in.vehicles->size());
  const TopView view(in);
  tbb::parallel_for(std::size_t{0}, in.vehicles->size(), [&](std::size_t k) { gt.objects[k] = ObjectTruthOf(in, view, k); });
  return gt;
}

bool XyOccluded(const Eigen::Vector2d& sensor, const std::vector<Eigen::Vector2d>& target,
                const std::vector<std::vector<Eigen::Vector2d>>& others, double bearing_step) {
  if (target.size() < 3) return false;
  // The bearings the target spans, relative to its first corner's (no wrap-around issues), and
  // its farthest corner.
  const double ref = std::atan2(target[0].y() - sensor.y(), target[0].x() - sensor.x());
  auto bearing_span = [&](const std::vector<Eigen::Vector2d>& poly, double* lo, double* hi) {
    *lo = INFINITY;
    *hi = -INFINITY;
    for (const Eigen::Vector2d& c : poly) {
      const double b = WrapAngle(std::atan2(c.y() - sensor.y(), c.x() - sensor.x()) - ref);
      *lo = std::min(*lo, b);
      *hi = std::max(*hi, b);
    }
  };
  double lo, hi;
  bearing_span(target, &lo, &hi);
  double farthest = 0;
  for (const Eigen::Vector2d& c : target) farthest = std::max(farthest, (c - sensor).norm());
  // Only footprints that overlap those bearings and come nearer than the target's far corner
  // can hide it. (A footprint spanning more than pi, e.g. one round the sensor, is kept.)
  std::vector<const std::vector<Eigen::Vector2d>*> candidates;
  for (const auto& other : others) {
    if (other.size() < 2) continue;
    double olo, ohi;
    bearing_span(other, &olo, &ohi);
    if (ohi - olo < M_PI && (ohi < lo || olo > hi)) continue;
    double nearest = INFINITY;
    for (std::size_t i = 0; i < other.size(); ++i) {
      const Eigen::Vector2d a = other[i], e = other[(i + 1) % other.size()] - a;
      const double t = std::clamp((sensor - a).dot(e) / std::max(e.squaredNorm(), 1e-12), 0.0, 1.0);
      nearest = std::min(nearest, (a + t * e - sensor).norm());
    }
    if (nearest < farthest) candidates.push_back(&other);
  }
  if (candidates.empty()) return false;
  // The footprint's outline is hit at every bearing strictly inside the span.
  const int n = std::max(2, static_cast<int>(std::ceil((hi - lo) / bearing_step)));
  for (int i = 0; i <= n; ++i) {
    const double b = ref + lo + (hi - lo) * (0.001 + 0.998 * i / n);
    const Eigen::Vector2d d(std::cos(b), std::sin(b));
    const double own = RayPolygon(sensor, d, target);
    if (!std::isfinite(own)) continue;
    bool hidden = false;
    for (const auto* other : candidates) {
      if (RayPolygon(sensor, d, *other) < own) {
        hidden = true;
        break;
      }
    }
    if (!hidden) return false;
  }
  return true;
}

}  // namespace velopose::sim
