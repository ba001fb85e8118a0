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

// The highest z of the cluster's valid points, -inf when none.
double HighestValidZ(const Cluster& cluster, double max_abs_coordinate) {
  const std::ptrdiff_t i = HighestValidPoint(cluster, max_abs_coordinate);
  return i < 0 ? -std::numeric_limits<double>::infinity() : static_cast<double>(cluster.points[i].z());
}

}  // namespace

Pose2 MovedFromTheSidesSeen(const Pose2& pose, const Eigen::Vector2d& sensor_origin, double length, double width,
                            double along, double across) {
  // In the box's frame, mirrored so the sensor lies at x >= 0, y >= 0 (Section III-A's rule).
  const Eigen::Vector2d o = SensorInVehicleFrame(pose, sensor_origin);
  const Visibility vis = VisibleSides(o, length, width);
  const double dx = (vis & kWidthSide) != 0 ? (o.x() >= 0 ? -along : along) : 0.0;
  const double dy = (vis & kLengthSide) != 0 ? (o.y() >= 0 ? -across : across) : 0.0;
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  return {pose.x + c * dx - s * dy, pose.y + s * dx + c * dy, pose.yaw};
}

Pose2 TurnedKeepingTheSidesSeen(const Pose2& pose, const Eigen::Vector2d& sensor_origin, double length,
                                double width) {
  // The turned box (its length along y) on the far side of the faces seen, its corner on the
  // visible corner: (L - W) / 2 towards the sensor along the length, as much away across it.
  const double half = 0.5 * (length - width);
  Pose2 p = MovedFromTheSidesSeen(pose, sensor_origin, length, width, -half, half);
  p.yaw = WrapHalfPi(pose.yaw + M_PI_2);
  return p;
}

ScalingSeriesParams FlipSearchParams(const EstimatorParams& p) {
  ScalingSeriesParams s = p.search;
  s.initial_yaw_radius = std::min(p.flip_check.yaw_radius, s.initial_yaw_radius);
  return s;
}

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
      fields_.emplace_back(models_.back(), real ? params_.field_resolution : params_.relaxed_field_resolution,
                           real ? FieldLookup::kBilinear : params_.relaxed_field_lookup);
    }
  }
}

double LikelihoodFieldEstimator::LogLikelihood(const PointsXY& points, const Eigen::Vector2d& sensor_origin,
                                               const Pose2& pose, int level, bool exact) const {
  const LikelihoodFieldParams& p = params_.model;
  // Eq. 3: q^V = R(theta)^T (q - (x, y)); then mirror so the sensor lies at x >= 0, y >= 0.
  // (SensorInVehicleFrame's arithmetic, with the one cos and sin the points need too.)
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  const double ox = sensor_origin.x() - pose.x, oy = sensor_origin.y() - pose.y;
  const Eigen::Vector2d o(c * ox + s * oy, -s * ox + c * oy);
  const Visibility vis = VisibleSides(o, p.length, p.width);
  const double mx = o.x() >= 0 ? 1.0 : -1.0;
  const double my = o.y() >= 0 ? 1.0 : -1.0;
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

PointRule LikelihoodFieldPointRule(const EstimatorParams& params) {
  PointRule rule;
  rule.max_abs_coordinate = params.max_abs_coordinate;
  rule.voxel_size = params.voxel_size;
  rule.weight_exponent = params.voxel_weight_exponent;
  rule.max_points = static_cast<std::size_t>(params.max_points);
  rule.min_points = static_cast<std::size_t>(params.min_points);
  return rule;
}

PoseEstimate LikelihoodFieldEstimator::EstimateFromPoints(const Cluster& cluster, const ScanContext& scan,
                                                          const PreparedPoints& points, Rng& rng) const {
  return EstimateWith(cluster, scan, points, rng, params_.flip_check.enabled);
}

PoseEstimate LikelihoodFieldEstimator::EstimateWith(const Cluster& cluster, const ScanContext& scan,
                                                    const PreparedPoints& prep, Rng& rng, bool flip_check) const {
  ScalingSeriesResult r = Search(cluster, prep, rng);
  std::size_t evaluated = r.poses_evaluated;
  bool turned = false;
  const bool flipped = flip_check && FlipCheck(cluster, scan, prep, rng, &r, &turned, &evaluated);
  return Finish(cluster, scan, prep, r, evaluated, flipped ? kFlipCheck : 0u);
}

PoseScorer LikelihoodFieldEstimator::ScorerOf(const Cluster& cluster, const PreparedPoints& prep) const {
  const bool exact = !params_.use_precomputed_field;
  return [this, &cluster, &prep, exact](const Pose2& pose, int level) {
    return LogLikelihood(prep.points, cluster.sensor_origin, pose, level, exact);
  };
}

ScalingSeriesRun LikelihoodFieldEstimator::StartSearch(const PreparedPoints& prep) const {
  // Algorithm 1, line 1: C_mb, theta_mb = minAreaRect(Z).
  Pose2 initial;
  MinAreaRectPose(prep.points, &initial, nullptr, nullptr);
  // Line 2, V0 of radius L/2 in position.
  return ScalingSeriesRun(params_.search, initial, 0.5 * params_.model.length);
}

ScalingSeriesResult LikelihoodFieldEstimator::Search(const Cluster& cluster, const PreparedPoints& prep,
                                                     Rng& rng) const {
  ScalingSeriesRun run = StartSearch(prep);
  const PoseScorer score = ScorerOf(cluster, prep);
  while (!run.relaxed_done()) run.Step(score, rng);  // lines 3-9
  return run.Finish(score, rng);                     // lines 10-12
}

bool LikelihoodFieldEstimator::FlipCheck(const Cluster& cluster, const ScanContext& scan, const PreparedPoints& prep,
                                         Rng& rng, ScalingSeriesResult* result, bool* turned,
                                         std::size_t* evaluated) const {
  *turned = false;
  if (!scan.virtual_scan || scan.virtual_scan->num_bins() == 0) return false;
  // Beyond the paper (params.h, FlipCheckParams): the same search around the pose turned by
  // 90 degrees; on a tie, the virtual scan's free space decides.
  const ScalingSeriesResult& r = *result;
  const Pose2 turned_pose = TurnedKeepingTheSidesSeen(r.best, cluster.sensor_origin, params_.model.length,
                                                      params_.model.width);
  const ScalingSeriesResult f = flip_search_.Estimate(turned_pose, 0.5 * params_.model.length, ScorerOf(cluster, prep), rng);
  *evaluated += f.poses_evaluated;
  const double per_point = alpha_ * static_cast<double>(prep.points.size());
  if (OrientationError(f.best.yaw, r.best.yaw) > M_PI_4 && f.score >= r.score - params_.flip_check.margin * per_point) {
    const LikelihoodFieldParams& m = params_.model;
    const double keep = RayModelLogLikelihood(*scan.virtual_scan, r.best, m.length, m.width, params_.petrovskaya, 0.0);
    const double flip = RayModelLogLikelihood(*scan.virtual_scan, f.best, m.length, m.width, params_.petrovskaya, 0.0);
    if (flip > keep) {
      *result = f;
      *turned = true;
    }
  }
  return true;
}

PoseEstimate LikelihoodFieldEstimator::Finish(const Cluster& cluster, const ScanContext& scan,
                                              const PreparedPoints& prep, ScalingSeriesResult r, std::size_t evaluated,
                                              std::uint32_t checks) const {
  PoseEstimate e;
  e.checks = checks;
  if (params_.see_through.enabled && scan.range_image && std::isfinite(cluster.ground_z)) {
    e.checks |= kSeeThroughCheck;
    evaluated += SeeThroughShift(cluster, *scan.range_image, prep.points, ScorerOf(cluster, prep), &r);
  }
  if (params_.model.raked_front && params_.front_check.enabled && scan.range_image && std::isfinite(cluster.ground_z) &&
      FrontShift(cluster, *scan.range_image, &r.best)) {
    e.checks |= kFrontCheck;
  }
  e.pose = {r.best.x, r.best.y, WrapHalfPi(r.best.yaw)};
  e.score = r.score;
  e.poses_evaluated = evaluated;
  e.status = Status::kOk;
  return e;
}

bool LikelihoodFieldEstimator::FrontShift(const Cluster& cluster, const RangeImage& image, Pose2* pose) const {
  const FrontCheckParams& fc = params_.front_check;
  const double length = params_.model.length, width = params_.model.width;
  const double ground = cluster.ground_z;
  const double top = HighestValidZ(cluster, params_.max_abs_coordinate);
  const double height = top - ground;
  if (!(height > 0.0)) return false;
  const Pose2 b = *pose;
  const double c = std::cos(b.yaw), s = std::sin(b.yaw);
  // The end the sensor sees: on the sensor's side of the centre along the box.
  const double sign = c * (image.origin.x() - b.x) + s * (image.origin.y() - b.y) >= 0.0 ? 1.0 : -1.0;
  const auto valid = [&](const Eigen::Vector3f& p) {
    return IsValidPoint(p, cluster.sensor_origin, params_.max_abs_coordinate);
  };
  const auto along = [&](const Eigen::Vector3f& p) { return sign * (c * (p.x() - b.x) + s * (p.y() - b.y)); };
  // The frontmost point along the box, and the front each point puts on the raked profile.
  double seen = -std::numeric_limits<double>::infinity(), front = seen;
  for (const Eigen::Vector3f& p : cluster.points) {
    if (!valid(p)) continue;
    const double a = along(p);
    seen = std::max(seen, a);
    front = std::max(front, a + length * fc.SetBack((p.z() - ground) / height));
  }
  const double z_low = ground + fc.windscreen_height * height, z_high = top - fc.top_margin;
  if (!std::isfinite(seen) || !(z_high > z_low)) return false;
  // The rays the slab stopped: the cluster's own points in it (or within range_tolerance behind).
  // A point within `depth` of the seen end below the bonnet's height is the front face or the
  // bonnet in view: the search's end is the vehicle's.
  const double z_bonnet = ground + fc.bonnet_height * height;
  const double half_across = std::max(0.5 * width - fc.inset, 0.05);
  int on = 0;
  for (const Eigen::Vector3f& p : cluster.points) {
    if (!valid(p)) continue;
    const double a = along(p);
    if (a > seen - fc.depth && p.z() <= z_bonnet) return true;
    on += a > seen - fc.depth - fc.range_tolerance && p.z() >= z_low && p.z() <= z_high &&
          std::abs(-s * (p.x() - b.x) + c * (p.y() - b.y)) <= half_across;
  }
  const double mid = seen - 0.5 * fc.depth;
  const Pose2 slab{b.x + sign * mid * c, b.y + sign * mid * s, b.yaw};
  const int through = SeeThroughRays(image, slab, fc.depth, 2.0 * half_across, z_low, z_high,
                                     fc.range_tolerance, true);
  const double shift = front - 0.5 * length;
  if (through >= fc.min_rays && through >= fc.ratio * (on + 1) && shift >= fc.min_shift) {
    *pose = {b.x + sign * shift * c, b.y + sign * shift * s, b.yaw};
  }
  return true;
}

std::size_t LikelihoodFieldEstimator::SeeThroughShift(const Cluster& cluster, const RangeImage& image,
                                                       const PointsXY& points, const PoseScorer& score,
                                                       ScalingSeriesResult* result) const {
  const SeeThroughParams& st = params_.see_through;
  const double z_low = cluster.ground_z + st.height_margin;
  const double z_top = HighestValidZ(cluster, params_.max_abs_coordinate) - st.height_margin;
  if (!(z_top > z_low)) return 0;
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
        // Counted only as far as it could win: up to best_rays when it is the smaller shift.
        const int rays = SeeThroughRays(image, q, length, width, z_low, z_top, st.range_tolerance, st.empty_rays,
                                        shift < best_shift ? best_rays : best_rays - 1);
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

}  // namespace velopose::estimator
