#include "velopose/estimator/lfm_estimator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "velopose/estimator/petrovskaya_estimator.h"
#include "velopose/estimator/range_image.h"

namespace velopose::estimator {

bool MinAreaRectPose(const PointsXY& points, Pose2* pose, double* long_side, double* short_side) {
  if (points.size() == 0) return false;  // cv::minAreaRect asserts on an empty set
  std::vector<cv::Point2f> cv_points(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) cv_points[i] = {points.x[i], points.y[i]};
  const cv::RotatedRect r = cv::minAreaRect(cv_points);
  // OpenCV 4.6: angle in (0, 90] degrees, the direction of `width`. Length axis = longer side.
  double yaw = r.angle * M_PI / 180.0;
  double a = r.size.width, b = r.size.height;
  if (b > a) {
    yaw += M_PI_2;
    std::swap(a, b);
  }
  *pose = {r.center.x, r.center.y, WrapHalfPi(yaw)};
  if (long_side != nullptr) *long_side = a;
  if (short_side != nullptr) *short_side = b;
  return true;
}

namespace {

// The index of the cluster's highest valid point (those PreparePoints keeps), -1 when none.
std::ptrdiff_t HighestValidPoint(const Cluster& cluster, double max_abs_coordinate) {
  std::ptrdiff_t top = -1;
  for (std::size_t i = 0; i < cluster.points.size(); ++i) {
    const Eigen::Vector3f& p = cluster.points[i];
    if (p.allFinite() && std::abs(p.x()) <= max_abs_coordinate && std::abs(p.y()) <= max_abs_coordinate &&
        (top < 0 || p.z() > cluster.points[static_cast<std::size_t>(top)].z()))
      top = static_cast<std::ptrdiff_t>(i);
  }
  return top;
}

// The highest z of the cluster's valid points, -inf when none.
double HighestValidZ(const Cluster& cluster, double max_abs_coordinate) {
  const std::ptrdiff_t i = HighestValidPoint(cluster, max_abs_coordinate);
  return i < 0 ? -std::numeric_limits<double>::infinity() : static_cast<double>(cluster.points[i].z());
}

// What the scan says of a vehicle's height above the ground [m]: at least `low`, at most `high`
// (+inf when unbounded). Both -inf/+inf without a ground (every class then admitted alike).
struct HeightEvidence {
  double low = -std::numeric_limits<double>::infinity();
  double high = std::numeric_limits<double>::infinity();
};

// The highest point `top` (sensor frame, xy range `r` from the origin, bearing `a`) came from one
// ring; the next ring up that got returns anywhere passed the same bearing at range r at height
// r * tan(elevation), above `top`, and did not hit the vehicle there (or a point higher than top
// would be in the cluster), so the vehicle is lower than that: unless something nearer than the
// vehicle stopped that ray (a return more than `tolerance` short of r in the bin or its two
// neighbours) or no ring lies above (the top of the field of view): then NaN.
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

// The share of a class's height band [min_height, max_height] within [low, high] (heights
// uniform in the band; a band of no width counts 1 inside, 0 outside).
double ShareWithin(const SizeClass& c, const HeightEvidence& h) {
  const double lo = std::max(c.min_height, h.low), hi = std::min(c.max_height, h.high);
  if (!(hi >= lo)) return 0.0;
  if (!(c.max_height > c.min_height)) return 1.0;
  return (hi - lo) / (c.max_height - c.min_height);
}

ScalingSeriesParams FlipSearchParams(const EstimatorParams& p) {
  ScalingSeriesParams s = p.search;
  s.initial_yaw_radius = std::min(p.flip_check.yaw_radius, s.initial_yaw_radius);
  return s;
}

}  // namespace

LikelihoodFieldEstimator::LikelihoodFieldEstimator(const EstimatorParams& params)
    : params_(params), search_(params.search), flip_search_(FlipSearchParams(params)) {
  std::string error;
  if (!params_.Validate(&error)) throw std::invalid_argument(error);
  alpha_ = params_.model.alpha > 0 ? params_.model.alpha : PaperAlpha(params_.model);
  const std::vector<double> inflations = search_.Inflations();
  for (std::size_t level = 0; level < inflations.size(); ++level) {
    models_.emplace_back(params_.model, inflations[level]);
    const bool real = level + 1 == inflations.size();
    if (params_.use_precomputed_field) {
      fields_.emplace_back(models_.back(), real ? params_.field_resolution : 2 * params_.field_resolution);
    }
  }
}

double LikelihoodFieldEstimator::LogLikelihood(const PointsXY& points, const Eigen::Vector2d& sensor_origin,
                                               const Pose2& pose, int level, bool exact) const {
  const LikelihoodFieldParams& p = params_.model;
  // Eq. 3: q^V = R(theta)^T (q - (x, y)); then mirror so the sensor lies at x >= 0, y >= 0.
  const Eigen::Vector2d o = SensorInVehicleFrame(pose, sensor_origin);
  const Visibility vis = VisibleSides(o, p.length, p.width);
  const double mx = o.x() >= 0 ? 1.0 : -1.0;
  const double my = o.y() >= 0 ? 1.0 : -1.0;
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  const std::size_t n = points.size();
  double sum = 0.0;
  if (exact) {
    const LikelihoodFieldModel& model = models_[level];
    for (std::size_t i = 0; i < n; ++i) {
      const double dx = points.x[i] - pose.x, dy = points.y[i] - pose.y;
      sum += points.weight[i] * model.PointScore({mx * (c * dx + s * dy), my * (-s * dx + c * dy)}, vis);
    }
  } else {
    // The hot path: rotation folded with the mirror, one bilinear read per point.
    sum = fields_[level].WeightedSum(points.x.data(), points.y.data(), points.weight.data(), n,
                                     static_cast<float>(mx * c), static_cast<float>(mx * s),
                                     static_cast<float>(-my * s), static_cast<float>(my * c),
                                     static_cast<float>(pose.x), static_cast<float>(pose.y), vis);
  }
  return alpha_ * sum;  // Eq. 2 in logs: log p(Z|X) = sum_i log p(q_i|X), eta_i dropped
}

PoseEstimate LikelihoodFieldEstimator::DoEstimate(const Cluster& cluster, Rng& rng) const {
  return EstimateWith(cluster, rng, params_.flip_check.enabled);
}

PoseEstimate LikelihoodFieldEstimator::EstimateWith(const Cluster& cluster, Rng& rng, bool flip_check) const {
  PoseEstimate e;
  e.num_points = cluster.points.size();
  const PreparedPoints prep = PreparePoints(cluster, params_.voxel_size, params_.max_abs_coordinate, params_.voxel_weight_exponent,
                                             static_cast<std::size_t>(params_.max_points));
  e.num_dropped = prep.num_dropped;
  e.num_used = prep.points.size();
  if (prep.num_valid < static_cast<std::size_t>(params_.min_points)) {
    e.status = Status::kTooFewPoints;
    e.reason = "needs at least " + std::to_string(params_.min_points) + " valid points, got " +
               std::to_string(prep.num_valid) +
               (prep.num_dropped > 0 ? " (" + std::to_string(prep.num_dropped) + " dropped as non-finite or too far)"
                                     : std::string());
    return e;
  }
  try {
    // Algorithm 1, line 1: C_mb, theta_mb = minAreaRect(Z).
    Pose2 initial;
    MinAreaRectPose(prep.points, &initial, nullptr, nullptr);
    const bool exact = !params_.use_precomputed_field;
    const PoseScorer score = [&](const Pose2& pose, int level) {
      return LogLikelihood(prep.points, cluster.sensor_origin, pose, level, exact);
    };
    // Lines 2-12, V0 of radius L/2 in position.
    ScalingSeriesResult r = search_.Estimate(initial, 0.5 * params_.model.length, score, rng);
    std::size_t evaluated = r.poses_evaluated;
    if (flip_check && cluster.virtual_scan && cluster.virtual_scan->num_bins() > 0) {
      // Beyond the paper (params.h, FlipCheckParams): the same search around the pose turned by
      // 90 degrees; on a tie, the virtual scan's free space decides.
      const Pose2 turned{r.best.x, r.best.y, WrapHalfPi(r.best.yaw + M_PI_2)};
      const ScalingSeriesResult f = flip_search_.Estimate(turned, 0.5 * params_.model.length, score, rng);
      evaluated += f.poses_evaluated;
      const double per_point = alpha_ * static_cast<double>(prep.points.size());
      if (OrientationError(f.best.yaw, r.best.yaw) > M_PI_4 &&
          f.score >= r.score - params_.flip_check.margin * per_point) {
        const LikelihoodFieldParams& m = params_.model;
        const double keep = RayModelLogLikelihood(*cluster.virtual_scan, r.best, m.length, m.width,
                                                  params_.petrovskaya, 0.0);
        const double flip = RayModelLogLikelihood(*cluster.virtual_scan, f.best, m.length, m.width,
                                                  params_.petrovskaya, 0.0);
        if (flip > keep) r = f;
      }
    }
    if (params_.see_through.enabled && cluster.range_image && std::isfinite(cluster.ground_z)) {
      evaluated += SeeThroughShift(cluster, prep.points, score, &r);
    }
    e.pose = {r.best.x, r.best.y, WrapHalfPi(r.best.yaw)};
    e.score = r.score;
    e.poses_evaluated = evaluated;
    e.status = Status::kOk;
  } catch (const std::exception& ex) {
    e.status = Status::kError;
    e.reason = std::string("estimation failed: ") + ex.what();
  }
  return e;
}

std::size_t LikelihoodFieldEstimator::SeeThroughShift(const Cluster& cluster, const PointsXY& points,
                                                       const PoseScorer& score, ScalingSeriesResult* result) const {
  const SeeThroughParams& st = params_.see_through;
  const double z_low = cluster.ground_z + st.height_margin;
  const double z_top = HighestValidZ(cluster, params_.max_abs_coordinate) - st.height_margin;
  if (!(z_top > z_low)) return 0;
  const RangeImage& image = *cluster.range_image;
  const double length = params_.model.length, width = params_.model.width;
  const Pose2 start = result->best;
  int best_rays = SeeThroughRays(image, start, length, width, z_low, z_top, st.range_tolerance, st.empty_rays);
  if (best_rays == 0) return 0;
  const int real = num_levels() - 1;
  // result->score is `start`'s score under the real model (ScalingSeriesResult).
  const double floor = result->score - st.margin * alpha_ * static_cast<double>(points.size());
  const double c = std::cos(start.yaw), s = std::sin(start.yaw);
  Pose2 best = start;
  double best_shift = 0.0;
  std::size_t evaluated = 0;
  // Shifts of `centre` along and across the box, up to `reach`, in steps of `step`: fewest rays
  // win, then the smallest shift from the search's answer. First in the params' steps over
  // the box's length and width, then in fifths of a step around the best.
  const auto sweep = [&](const Pose2 centre, double step, double reach_along, double reach_across) {
    for (const auto& [ax, ay, reach] : {std::tuple{c, s, reach_along}, std::tuple{-s, c, reach_across}}) {
      const int steps = static_cast<int>(std::floor(reach / step + 1e-9));
      for (int k = -steps; k <= steps; ++k) {
        const double d = k * step;
        const Pose2 q{centre.x + d * ax, centre.y + d * ay, centre.yaw};
        const double shift = std::hypot(q.x - start.x, q.y - start.y);
        if (k == 0 || (best_rays == 0 && shift >= best_shift)) continue;  // cannot win
        ++evaluated;
        if (score(q, real) < floor) continue;
        const int rays = SeeThroughRays(image, q, length, width, z_low, z_top, st.range_tolerance, st.empty_rays);
        if (rays < best_rays || (rays == best_rays && shift < best_shift)) {
          best_rays = rays;
          best = q;
          best_shift = shift;
        }
      }
    }
  };
  sweep(start, st.step, length, width);
  if (best_shift > 0.0) sweep(best, 0.2 * st.step, st.step, st.step);
  if (best_shift > 0.0) {
    result->best = best;
    result->score = score(best, real);
  }
  return evaluated;
}

SizedLikelihoodFieldEstimator::SizedLikelihoodFieldEstimator(const EstimatorParams& params) : params_(params) {
  std::string error;
  if (!params_.Validate(&error)) throw std::invalid_argument(error);
  classes_ = params_.size_classes.classes;
  std::stable_sort(classes_.begin(), classes_.end(),
                   [](const SizeClass& a, const SizeClass& b) { return a.length * a.width < b.length * b.width; });
  for (const SizeClass& c : classes_) {
    EstimatorParams p = params_;
    p.model.length = c.length;
    p.model.width = c.width;
    p.model.visible_band = std::min(p.model.visible_band, c.width);
    per_class_.push_back(std::make_unique<LikelihoodFieldEstimator>(p));
  }
}

PoseEstimate SizedLikelihoodFieldEstimator::DoEstimate(const Cluster& cluster, Rng& rng) const {
  // Every class searches from the same generator state: the choice does not depend on the order.
  const Rng start = rng;
  std::vector<PoseEstimate> estimates;
  std::vector<double> mean_score;
  double best = -std::numeric_limits<double>::infinity();
  std::size_t evaluated = 0;
  // The vehicle's height, when the ground is known: at least its highest valid point's above
  // it, at most where the next ring up passed over (HeightOfRayAbove); without a range image, or
  // when that ray was stopped short, the top counts as the height when it lies below the top of
  // the field of view (occluders hide bottoms, not tops) and as a lower bound when above.
  const SizeClassParams& sp = params_.size_classes;
  HeightEvidence height;
  double top = -std::numeric_limits<double>::infinity();
  const std::ptrdiff_t top_index = HighestValidPoint(cluster, params_.max_abs_coordinate);
  if (std::isfinite(cluster.ground_z) && top_index >= 0) {
    const Eigen::Vector3f& p = cluster.points[static_cast<std::size_t>(top_index)];
    top = p.z() - cluster.ground_z;
    height.low = top - sp.height_tolerance;
    const double dx = p.x() - cluster.sensor_origin.x(), dy = p.y() - cluster.sensor_origin.y();
    const double r = std::hypot(dx, dy);
    const double above = cluster.range_image
                             ? HeightOfRayAbove(*cluster.range_image, p, r, std::atan2(dy, dx), sp.range_tolerance)
                             : std::numeric_limits<double>::quiet_NaN();
    if (std::isfinite(above)) {
      height.high = above - cluster.ground_z + sp.height_tolerance;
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
  // The extremes, for a height no class admits.
  std::size_t tallest = 0;
  for (std::size_t k = 0; k < classes_.size(); ++k) {
    if (classes_[k].max_height > classes_[tallest].max_height) tallest = k;
  }
  std::vector<std::size_t> candidates;
  for (std::size_t k = 0; k < classes_.size(); ++k) {
    if (classes_[k].max_height < height.low || classes_[k].min_height > height.high) continue;
    if (classes_[k].needs_height && !std::isfinite(height.low)) continue;
    candidates.push_back(k);
  }
  if (candidates.empty()) {
    // Taller than every class: the tallest; lower than every class: the lowest.
    std::size_t lowest = 0;
    for (std::size_t k = 0; k < classes_.size(); ++k) {
      if (classes_[k].min_height < classes_[lowest].min_height) lowest = k;
    }
    candidates.push_back(height.low > classes_[tallest].max_height ? tallest : lowest);
  }
  std::vector<std::size_t> index;
  for (const std::size_t k : candidates) {
    const auto& est = per_class_[k];
    Rng r = start;
    PoseEstimate e = est->EstimateWith(cluster, r, false);
    if (!e.ok()) return e;  // too few points or bad input: the same for every class
    evaluated += e.poses_evaluated;
    // Eq. 2's sum per point without alpha (which depends on the class's area); weights average 1.
    const double m = e.score / (est->alpha() * static_cast<double>(std::max<std::size_t>(1, e.num_used)));
    best = std::max(best, m);
    mean_score.push_back(m);
    estimates.push_back(std::move(e));
    index.push_back(k);
  }
  rng = start;
  rng.discard(1);  // the caller's generator moves on, as with any other method
  // Among the classes that explain the points (mean score within the margin of the best), the
  // one of highest P(height evidence | class) / area (params.h, SizeClassParams).
  std::size_t k = 0;  // candidates are in increasing area
  double best_weight = -1.0;
  for (std::size_t i = 0; i < index.size(); ++i) {
    if (mean_score[i] < best - sp.margin) continue;
    const SizeClass& c = classes_[index[i]];
    const double weight = ShareWithin(c, height) / (c.length * c.width);
    if (weight > best_weight) {
      best_weight = weight;
      k = i;
    }
  }
  PoseEstimate e = estimates[k];
  if (params_.flip_check.enabled) {
    // The flip check once, for the class kept: the same first search, then the turned one.
    Rng r = start;
    e = per_class_[index[k]]->EstimateWith(cluster, r, true);
    evaluated += e.poses_evaluated;
  }
  e.poses_evaluated = evaluated;
  e.has_size = true;
  e.length = classes_[index[k]].length;
  e.width = classes_[index[k]].width;
  return e;
}

GivenSizeLikelihoodFieldEstimator::GivenSizeLikelihoodFieldEstimator(const EstimatorParams& params)
    : params_(params) {
  std::string error;
  if (!params_.Validate(&error)) throw std::invalid_argument(error);
}

const LikelihoodFieldEstimator& GivenSizeLikelihoodFieldEstimator::ForSize(double length, double width) const {
  const std::pair<long, long> key{std::lround(length * 1000.0), std::lround(width * 1000.0)};
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = per_size_.find(key);
  if (it == per_size_.end()) {
    EstimatorParams p = params_;
    p.model.length = static_cast<double>(key.first) / 1000.0;
    p.model.width = static_cast<double>(key.second) / 1000.0;
    p.model.visible_band = std::min(p.model.visible_band, p.model.width);
    it = per_size_.emplace(key, std::make_unique<LikelihoodFieldEstimator>(p)).first;
  }
  return *it->second;
}

PoseEstimate GivenSizeLikelihoodFieldEstimator::DoEstimate(const Cluster& cluster, Rng& rng) const {
  // Sizes a vehicle can have: 0.5-30 m long, 0.3-5 m wide, length the longer side.
  if (!(cluster.length >= 0.5 && cluster.length <= 30.0 && cluster.width >= 0.3 && cluster.width <= 5.0 &&
        cluster.width <= cluster.length)) {
    PoseEstimate e;
    e.status = Status::kError;
    e.reason = std::isfinite(cluster.length) || std::isfinite(cluster.width)
                   ? "needs a vehicle size with 0.5 <= length <= 30 m, 0.3 <= width <= 5 m, width <= length"
                   : "needs the vehicle's size from a recognition step (Cluster::length, Cluster::width)";
    return e;
  }
  const LikelihoodFieldEstimator& est = ForSize(cluster.length, cluster.width);
  PoseEstimate e = est.EstimateWith(cluster, rng, params_.flip_check.enabled);
  e.has_size = true;
  e.length = est.params().model.length;
  e.width = est.params().model.width;
  return e;
}

}  // namespace velopose::estimator
