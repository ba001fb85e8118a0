#include "velopose/estimator/lshape_estimator.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "velopose/estimator/lfm_estimator.h"

namespace velopose::estimator {
namespace {

// The points' mean, in double.
Eigen::Vector2d Centroid(const PointsXY& points) {
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    mx += points.x[i];
    my += points.y[i];
  }
  const double n = static_cast<double>(points.size());
  return {mx / n, my / n};
}

}  // namespace

// Not voxelised, since the criteria count returns (a face seen edge-on should weigh by its
// points, as in the paper's laser scans); never fewer than 3 points: two fix no rectangle's
// heading.
PointRule RectangleFitPointRule(const EstimatorParams& params) {
  PointRule rule;
  rule.max_abs_coordinate = params.max_abs_coordinate;
  rule.max_points = static_cast<std::size_t>(params.max_points);
  rule.min_points = static_cast<std::size_t>(std::max(params.min_points, 3));
  return rule;
}

namespace {

void ValidateOrThrow(const EstimatorParams& params) {
  std::string error;
  if (!params.Validate(&error)) throw std::invalid_argument(error);
}

// The sweep's headings: theta_k = k * delta for k = 0 .. K-1, all below pi/2 (Algorithm 1
// sweeps [0, pi/2) in steps of delta: a rectangle repeats itself every quarter turn). The epsilon
// keeps a step that divides 90 degrees exactly from adding pi/2 itself, a repeat of theta = 0.
std::size_t NumAngles(double step_deg) {
  return static_cast<std::size_t>(std::ceil(90.0 / step_deg - 1e-9));
}

// The per-heading loops keep kLanes independent accumulators: the additions of different lanes
// overlap in the pipeline, and the compiler can vectorise the sums without reassociating them
// (which it may not do on its own). The min/max of ProjectionSpans stay scalar (vectorising them
// needs -ffinite-math-only): ~1.0 of the 1.6 ms of 10^4 points at 90 headings. Float partial sums
// are flushed into double every kBlock points, which keeps them to ~1e-7 relative at any size.
constexpr std::size_t kLanes = 8;
constexpr std::size_t kBlock = 64 * kLanes;

// Calls point(i, lane) for i in [first, last), lane = i's accumulator.
template <typename Point>
void ForEachPoint(std::size_t first, std::size_t last, Point point) {
  const std::size_t whole = last - (last - first) % kLanes;
  for (std::size_t i = first; i < whole; i += kLanes) {
    for (std::size_t j = 0; j < kLanes; ++j) point(i + j, j);
  }
  for (std::size_t i = whole; i < last; ++i) point(i, 0);
}

// Calls block(first, last) over [0, n) in kBlock pieces.
template <typename Block>
void ForEachBlock(std::size_t n, Block block) {
  for (std::size_t first = 0; first < n; first += kBlock) block(first, std::min(n, first + kBlock));
}

// The spans of C1 = X e1 and C2 = X e2 at heading (c, s) = (cos, sin) theta.
struct Spans {
  float min1, max1, min2, max2;
};

Spans ProjectionSpans(const float* x, const float* y, std::size_t n, float c, float s) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  float mn1[kLanes], mx1[kLanes], mn2[kLanes], mx2[kLanes];
  std::fill(mn1, mn1 + kLanes, kInf);
  std::fill(mx1, mx1 + kLanes, -kInf);
  std::fill(mn2, mn2 + kLanes, kInf);
  std::fill(mx2, mx2 + kLanes, -kInf);
  ForEachPoint(0, n, [&](std::size_t i, std::size_t j) {
    const float c1 = c * x[i] + s * y[i], c2 = c * y[i] - s * x[i];
    mn1[j] = std::min(mn1[j], c1);
    mx1[j] = std::max(mx1[j], c1);
    mn2[j] = std::min(mn2[j], c2);
    mx2[j] = std::max(mx2[j], c2);
  });
  Spans r{kInf, -kInf, kInf, -kInf};
  for (std::size_t j = 0; j < kLanes; ++j) {
    r.min1 = std::min(r.min1, mn1[j]);
    r.max1 = std::max(r.max1, mx1[j]);
    r.min2 = std::min(r.min2, mn2[j]);
    r.max2 = std::max(r.max2, mx2[j]);
  }
  return r;
}

// The distances D1, D2 of a point to the chosen edge of each axis, as affine functions of the
// point: D1 = C1 - c1min = c x + s y - c1min for the min edge, c1max - C1 for the max edge (the
// same floating-point operations as C1 itself, so D >= +0 exactly at the extreme points).
struct EdgeDistances {
  float a1, b1, k1, a2, b2, k2;
  EdgeDistances(float c, float s, const Spans& sp, bool use_max1, bool use_max2)
      : a1(use_max1 ? -c : c), b1(use_max1 ? -s : s), k1(use_max1 ? sp.max1 : -sp.min1),
        a2(use_max2 ? s : -s), b2(use_max2 ? -c : c), k2(use_max2 ? sp.max2 : -sp.min2) {}
  float d1(float x, float y) const { return a1 * x + b1 * y + k1; }
  float d2(float x, float y) const { return a2 * x + b2 * y + k2; }
};

// The distances of a point to the nearer of each axis's two parallel edges, chosen point by
// point: D1 = min(C1 - c1min, c1max - C1), D2 likewise (LShapeParams::Edges::kPerPoint).
struct NearestEdgeDistances {
  float c, s, min1, max1, min2, max2;
  NearestEdgeDistances(float c_, float s_, const Spans& sp)
      : c(c_), s(s_), min1(sp.min1), max1(sp.max1), min2(sp.min2), max2(sp.max2) {}
  float d1(float x, float y) const {
    const float u = c * x + s * y;
    return std::min(u - min1, max1 - u);
  }
  float d2(float x, float y) const {
    const float v = c * y - s * x;
    return std::min(v - min2, max2 - v);
  }
};

// Algorithm 3: beta = sum_i 1 / max(min(D1(i), D2(i)), d0).
template <typename Edges>
double Closeness(const float* x, const float* y, std::size_t n, const Edges& e, float d0) {
  double beta = 0;
  ForEachBlock(n, [&](std::size_t first, std::size_t last) {
    float lane[kLanes] = {};
    ForEachPoint(first, last, [&](std::size_t i, std::size_t j) {
      const float d = std::min(e.d1(x[i], y[i]), e.d2(x[i], y[i]));
      lane[j] += 1.0f / std::max(d, d0);
    });
    for (float v : lane) beta += v;
  });
  return beta;
}

// 1 when v's sign bit is set (v < 0 or v = -0), else 0: a select the compiler vectorises, which
// it does not do for a float comparison under the default -ftrapping-math (measured: the
// comparison's branches made the variance criterion 4x slower than closeness on shuffled
// points).
float SignBit(float v) {
  std::uint32_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  return static_cast<float>(bits >> 31);
}

// Algorithm 4: E1 = {D1(i) : D1(i) <= D2(i)}, E2 = the other points' D2, gamma =
// -var(E1) - var(E2), population variances. Every point puts min(D1, D2) into E1 or E2, so sums
// over all points and over E2 give both sets. The distances are metres and the variances
// ~1e-4 m^2 or more: the one-pass formula loses nothing at float-rounding scale.
template <typename Edges>
double Variance(const float* x, const float* y, std::size_t n, const Edges& e) {
  double n2 = 0, s2 = 0, q2 = 0, s = 0, q = 0;
  ForEachBlock(n, [&](std::size_t first, std::size_t last) {
    float ln2[kLanes] = {}, ls2[kLanes] = {}, lq2[kLanes] = {}, ls[kLanes] = {}, lq[kLanes] = {};
    ForEachPoint(first, last, [&](std::size_t i, std::size_t j) {
      const float d1 = e.d1(x[i], y[i]), t = e.d2(x[i], y[i]) - d1;
      const float in2 = SignBit(t);  // D2 < D1; a tie (t = +0) stays in E1
      const float d = d1 + in2 * t, dd = d * d;
      ln2[j] += in2;
      ls2[j] += in2 * d;
      lq2[j] += in2 * dd;
      ls[j] += d;
      lq[j] += dd;
    });
    for (std::size_t j = 0; j < kLanes; ++j) {
      n2 += ln2[j];
      s2 += ls2[j];
      q2 += lq2[j];
      s += ls[j];
      q += lq[j];
    }
  });
  const double n1 = static_cast<double>(n) - n2, s1 = s - s2, q1 = q - q2;
  const double var1 = n1 > 0 ? std::max(0.0, q1 / n1 - (s1 / n1) * (s1 / n1)) : 0.0;
  const double var2 = n2 > 0 ? std::max(0.0, q2 / n2 - (s2 / n2) * (s2 / n2)) : 0.0;
  return -(var1 + var2);
}

// The criterion's value at heading theta (larger is better) of the centred points x, y.
double Criterion(const float* x, const float* y, std::size_t n, double theta, const LShapeParams& params) {
  // Algorithm 1: e1 = (cos, sin), e2 = (-sin, cos), C1 = X e1, C2 = X e2.
  const float c = static_cast<float>(std::cos(theta)), s = static_cast<float>(std::sin(theta));
  const Spans sp = ProjectionSpans(x, y, n, c, s);
  if (params.criterion == LShapeParams::Criterion::kArea) {
    // Algorithm 2: alpha = -(c1max - c1min)(c2max - c2min).
    return -static_cast<double>(sp.max1 - sp.min1) * static_cast<double>(sp.max2 - sp.min2);
  }
  const bool closeness = params.criterion == LShapeParams::Criterion::kCloseness;
  const float d0 = static_cast<float>(params.closeness_d0);
  if (params.edges == LShapeParams::Edges::kPerPoint) {
    const NearestEdgeDistances edges(c, s, sp);
    return closeness ? Closeness(x, y, n, edges, d0) : Variance(x, y, n, edges);
  }
  // Algorithms 3 and 4 as printed: per axis, D = argmin over {cmax - C, C - cmin} of the L2
  // norm, i.e. the distances to whichever of the two parallel edges lies nearer the points as a
  // whole. ||cmax - C||^2 - ||C - cmin||^2 = (cmax - cmin)(n (cmax + cmin) - 2 sum C), and
  // sum C = 0 here (the points are centred): the max edge is nearer iff cmax + cmin < 0 (a tie
  // takes the min edge).
  const bool use_max1 = sp.max1 + sp.min1 < 0, use_max2 = sp.max2 + sp.min2 < 0;
  const EdgeDistances edges(c, s, sp, use_max1, use_max2);
  return closeness ? Closeness(x, y, n, edges, d0) : Variance(x, y, n, edges);
}

// The rectangle with one side along `theta` that just holds the points (mean (mx, my)): its
// centre is the middle of both spans (the mean of the four corners), its yaw along the longer
// side. Computed in double, whatever the points' own precision.
void RectangleAlong(const PointsXY& points, double mx, double my, double theta, Pose2* pose, double* length,
                    double* width) {
  const double c = std::cos(theta), s = std::sin(theta);
  double min1 = std::numeric_limits<double>::infinity(), max1 = -min1, min2 = min1, max2 = -min1;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double dx = points.x[i] - mx, dy = points.y[i] - my;
    const double u = c * dx + s * dy, v = -s * dx + c * dy;
    min1 = std::min(min1, u);
    max1 = std::max(max1, u);
    min2 = std::min(min2, v);
    max2 = std::max(max2, v);
  }
  const double u = 0.5 * (min1 + max1), v = 0.5 * (min2 + max2);
  const double a = max1 - min1, b = max2 - min2;
  *pose = {mx + c * u - s * v, my + s * u + c * v, WrapHalfPi(a >= b ? theta : theta + M_PI_2)};
  *length = std::max(a, b);
  *width = std::min(a, b);
}

}  // namespace

LShapeFit FitLShape(const PointsXY& points, const LShapeParams& params) {
  const std::size_t n = points.size();
  if (n == 0) throw std::invalid_argument("FitLShape needs at least one point");
  // Centre the points (in double) first: the projections then stay within the cluster's extent,
  // so float keeps them to a micrometre at any range, and mean(C1) = mean(C2) = 0 at every
  // heading, which the per-axis edge choice relies on.
  const Eigen::Vector2d mean = Centroid(points);
  const double mx = mean.x(), my = mean.y();
  std::vector<float> xs(n), ys(n);
  for (std::size_t i = 0; i < n; ++i) {
    xs[i] = static_cast<float>(points.x[i] - mx);
    ys[i] = static_cast<float>(points.y[i] - my);
  }
  const float* x = xs.data();
  const float* y = ys.data();
  const double step = params.angle_step_deg * M_PI / 180.0;

  LShapeFit fit;
  const std::size_t sweep = NumAngles(params.angle_step_deg);
  double best = -std::numeric_limits<double>::infinity(), best_theta = 0.0;
  // Algorithm 1: theta* = argmax Q over the sweep; the first of equal scores wins (deterministic).
  for (std::size_t k = 0; k < sweep; ++k) {
    const double theta = static_cast<double>(k) * step;
    const double q = Criterion(x, y, n, theta, params);
    if (q > best) {
      best = q;
      best_theta = theta;
    }
  }
  fit.angles = sweep;
  if (params.refine && sweep >= 3) {
    // Beyond the paper: a golden-section search for the maximum between the sweep's neighbours
    // of theta* (the criteria repeat every quarter turn, so the bracket may cross 0 or pi/2),
    // down to refine_tolerance_deg. The criteria are not unimodal everywhere (a point changing
    // edge makes a kink), so the best heading scored anywhere, the sweep's included, is kept:
    // the refinement can only raise the criterion.
    const double tol = params.refine_tolerance_deg * M_PI / 180.0;
    constexpr double kInvPhi = 0.6180339887498949;
    double a = best_theta - step, b = best_theta + step;
    double c = b - kInvPhi * (b - a), d = a + kInvPhi * (b - a);
    double qc = Criterion(x, y, n, c, params), qd = Criterion(x, y, n, d, params);
    fit.angles += 2;
    auto keep = [&](double theta, double value) {
      if (value > best) {
        best = value;
        best_theta = theta;
      }
    };
    keep(c, qc);
    keep(d, qd);
    while (b - a > tol) {
      if (qc >= qd) {
        b = d;
        d = c;
        qd = qc;
        c = b - kInvPhi * (b - a);
        qc = Criterion(x, y, n, c, params);
        keep(c, qc);
      } else {
        a = c;
        c = d;
        qc = qd;
        d = a + kInvPhi * (b - a);
        qd = Criterion(x, y, n, d, params);
        keep(d, qd);
      }
      ++fit.angles;
    }
    // Into [0, pi/2): a heading and its quarter turns describe the same rectangle.
    best_theta = std::fmod(best_theta, M_PI_2);
    if (best_theta < 0) best_theta += M_PI_2;
  }

  // Algorithm 1, the fit: the rectangle's edges a_i x + b_i y = c_i at theta*, from the extremes
  // of C1* and C2* (recomputed in double: the answer's precision is not the sweep's).
  fit.theta = best_theta;
  fit.score = best;
  RectangleAlong(points, mx, my, fit.theta, &fit.pose, &fit.length, &fit.width);
  return fit;
}

PointsXY OutlinePoints(const PointsXY& points, const Eigen::Vector2d& sensor, double bin_deg) {
  PointsXY out;
  const std::size_t n = points.size();
  if (n == 0 || !(bin_deg > 0)) return points;
  // Bearings relative to the centroid's, so that no cluster straddles the +-pi seam.
  const Eigen::Vector2d centre = Centroid(points) - sensor;
  const double ref = std::atan2(centre.y(), centre.x());
  const double cr = std::cos(ref), sr = std::sin(ref);
  const double bin = bin_deg * M_PI / 180.0;
  std::vector<std::int64_t> index(n);
  std::vector<double> range2(n);
  std::int64_t lo = std::numeric_limits<std::int64_t>::max(), hi = std::numeric_limits<std::int64_t>::min();
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = points.x[i] - sensor.x(), dy = points.y[i] - sensor.y();
    const double along = cr * dx + sr * dy, across = cr * dy - sr * dx;
    index[i] = static_cast<std::int64_t>(std::floor(std::atan2(across, along) / bin));
    range2[i] = dx * dx + dy * dy;
    lo = std::min(lo, index[i]);
    hi = std::max(hi, index[i]);
  }
  std::vector<std::size_t> nearest(static_cast<std::size_t>(hi - lo + 1), n);
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t& k = nearest[static_cast<std::size_t>(index[i] - lo)];
    if (k == n || range2[i] < range2[k]) k = i;  // the first of equal ranges: deterministic
  }
  for (const std::size_t k : nearest) {
    if (k == n) continue;
    out.x.push_back(points.x[k]);
    out.y.push_back(points.y[k]);
    out.weight.push_back(1.0f);
  }
  return out;
}

namespace {

// The outline when LShapeParams asks for it and it is long enough (*outline = true), else the
// points themselves (*outline = false).
PointsXY HeadingPoints(const PointsXY& points, const Eigen::Vector2d& sensor, const LShapeParams& params,
                       bool* outline) {
  *outline = false;
  if (!(params.outline_bin_deg > 0)) return points;
  PointsXY out = OutlinePoints(points, sensor, params.outline_bin_deg);
  if (out.size() < static_cast<std::size_t>(params.outline_min_points)) return points;
  *outline = true;
  return out;
}

// FitLShape on `heading` (HeadingPoints of `points`); with the outline, the rectangle at its
// heading then holds every point.
LShapeFit FitHeadingThenRectangle(const PointsXY& points, const PointsXY& heading, bool outline,
                                  const LShapeParams& params) {
  LShapeFit fit = FitLShape(heading, params);
  if (outline) {
    const Eigen::Vector2d mean = Centroid(points);
    RectangleAlong(points, mean.x(), mean.y(), fit.theta, &fit.pose, &fit.length, &fit.width);
  }
  return fit;
}

}  // namespace

PointsXY LShapeHeadingPoints(const PointsXY& points, const Eigen::Vector2d& sensor, const LShapeParams& params) {
  bool outline = false;
  return HeadingPoints(points, sensor, params, &outline);
}

LShapeFit FitLShapeSeenFrom(const PointsXY& points, const Eigen::Vector2d& sensor, const LShapeParams& params) {
  if (points.size() == 0) throw std::invalid_argument("FitLShapeSeenFrom needs at least one point");
  bool outline = false;
  const PointsXY heading = HeadingPoints(points, sensor, params, &outline);
  return FitHeadingThenRectangle(points, heading, outline, params);
}

LShapeEstimator::LShapeEstimator(const EstimatorParams& params) : params_(params) { ValidateOrThrow(params_); }

PoseEstimate LShapeEstimator::EstimateFromPoints(const Cluster& cluster, const ScanContext& /*scan*/,
                                                 const PreparedPoints& prep, Rng& /*rng: the search is exhaustive*/) const {
  PoseEstimate e;
  // Collinear or coincident points are fitted too: the rectangle degenerates to a segment
  // (width 0, yaw along it) or a point (length and width 0, yaw 0), all finite.
  const LShapeFit fit = FitLShapeSeenFrom(prep.points, cluster.sensor_origin, params_.lshape);
  e.status = Status::kOk;
  e.pose = fit.pose;
  e.score = fit.score;
  e.poses_evaluated = fit.angles;
  e.has_size = true;
  e.length = fit.length;
  e.width = fit.width;
  return e;
}

SizeCorrection CorrectSize(const Pose2& pose, double length, double width, const Eigen::Vector2d& sensor,
                           const SizePriorParams& params) {
  SizeCorrection r;
  r.pose = pose;
  r.length = length;
  r.width = width;
  // The axes: u along the fitted yaw (extent `length`), v across it (extent `width`).
  const Eigen::Vector2d u(std::cos(pose.yaw), std::sin(pose.yaw)), v(-u.y(), u.x());
  const Eigen::Vector2d sight = Eigen::Vector2d(pose.x, pose.y) - sensor;
  // The axis more along the line of sight: the depth a box seen from the sensor hides behind the
  // face it shows.
  const bool u_deeper = std::abs(sight.dot(u)) >= std::abs(sight.dot(v));
  const double longer = std::max(length, width), shorter = std::min(length, width);
  int length_axis = -1;  // 0 = u, 1 = v
  for (std::size_t k = 0; k < params.classes.size() && length_axis < 0; ++k) {
    const SizePriorClass& c = params.classes[k];
    if (longer > c.max_length || shorter > c.max_width) continue;  // too large for the class
    if (r.vehicle_class < 0) r.vehicle_class = static_cast<int>(k);
    auto in_length = [&](double e) { return e >= c.min_length && e <= c.max_length; };
    if (in_length(length) && width <= c.max_width) {
      length_axis = 0;
    } else if (in_length(width) && length <= c.max_width) {
      length_axis = 1;
    } else if (longer > c.max_width && shorter >= c.min_width) {
      // A side longer than any width of the class beside a face at least its narrowest width: two
      // faces seen, the vehicle's corner, and the longer one part of its length (occluded or
      // beyond the cut): an end is never longer than the width limit.
      length_axis = length >= width ? 0 : 1;
    } else if (length <= c.max_width && width <= c.max_width) {
      // No side is as long as the class's length: the vehicle is seen by its end (or from far,
      // by a corner), and its length lies along the line of sight, behind the face seen.
      length_axis = u_deeper ? 0 : 1;
    } else {
      continue;  // a side between the class's width and length bands: the next class may tell
    }
    r.vehicle_class = static_cast<int>(k);
  }
  if (length_axis < 0) return r;  // no class tells the axes apart: the fit stands
  const SizePriorClass& c = params.classes[static_cast<std::size_t>(r.vehicle_class)];
  r.corrected = true;
  const Eigen::Vector2d& along = length_axis == 0 ? u : v;
  const Eigen::Vector2d& across = length_axis == 0 ? v : u;
  const double seen_length = length_axis == 0 ? length : width, seen_width = length_axis == 0 ? width : length;
  r.length = std::max(seen_length, c.default_length);
  r.width = std::max(seen_width, c.default_width);
  // Each side grows away from the sensor: the centre moves by half the growth along the axis,
  // on the side away from the sensor (either way when the axis is square to the line of sight).
  const double grow_along = 0.5 * (r.length - seen_length), grow_across = 0.5 * (r.width - seen_width);
  const Eigen::Vector2d centre = Eigen::Vector2d(pose.x, pose.y) +
                                 (sight.dot(along) >= 0 ? 1.0 : -1.0) * grow_along * along +
                                 (sight.dot(across) >= 0 ? 1.0 : -1.0) * grow_across * across;
  r.turned = length_axis == 1;
  r.pose = {centre.x(), centre.y(), WrapHalfPi(std::atan2(along.y(), along.x()))};
  return r;
}

CorrectedLShapeEstimator::CorrectedLShapeEstimator(const EstimatorParams& params) : params_(params) {
  ValidateOrThrow(params_);
}

namespace {

// The face fit's score at one heading (FaceFitParams): px, py the points relative to the
// sensor, (mx, my) their mean; *du, *dv the signs of the axes that point away from the sensor.
double FaceScore(const std::vector<double>& px, const std::vector<double>& py, double mx, double my, double theta,
                 const FaceFitParams& params, std::vector<double>* a, std::vector<double>* b, double* du,
                 double* dv) {
  const std::size_t n = px.size();
  const double c = std::cos(theta), s = std::sin(theta), band = params.face_band;
  // Each axis's face seen is the one nearer the sensor: depths a (along the heading) and b
  // (across) grow away from it, and the nearest point is at min a (min b).
  *du = mx * c + my * s >= 0 ? 1.0 : -1.0;
  *dv = my * c - mx * s >= 0 ? 1.0 : -1.0;
  double fa = std::numeric_limits<double>::infinity(), fb = fa;
  for (std::size_t i = 0; i < n; ++i) {
    (*a)[i] = *du * (c * px[i] + s * py[i]);
    (*b)[i] = *dv * (c * py[i] - s * px[i]);
    fa = std::min(fa, (*a)[i]);
    fb = std::min(fb, (*b)[i]);
  }
  // Each face moves to the mean depth of the points within the band that are nearer it than
  // the other face: for these assignments the mean maximises the score, and reassigning can only
  // raise it, so the score climbs to a local maximum from the nearest points.
  for (int it = 0; it < params.face_iterations; ++it) {
    double sa = 0, na = 0, sb = 0, nb = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double da = std::abs((*a)[i] - fa), db = std::abs((*b)[i] - fb);
      if (std::min(da, db) >= band) continue;
      if (da <= db) {
        sa += (*a)[i];
        na += 1;
      } else {
        sb += (*b)[i];
        nb += 1;
      }
    }
    const double new_fa = na > 0 ? sa / na : fa, new_fb = nb > 0 ? sb / nb : fb;
    const bool still = std::abs(new_fa - fa) < 1e-6 && std::abs(new_fb - fb) < 1e-6;
    fa = new_fa;
    fb = new_fb;
    if (still) break;
  }
  double q = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = std::min(std::abs((*a)[i] - fa), std::abs((*b)[i] - fb)) / band;
    if (t < 1.0) q += 1.0 - t * t;
  }
  return q;
}

}  // namespace

SizeCorrection FitVisibleFaces(const PointsXY& face_points, const PointsXY& points, const Eigen::Vector2d& sensor,
                               const SizeCorrection& corrected, const SizePriorParams& prior,
                               const FaceFitParams& params, std::size_t* headings) {
  SizeCorrection r = corrected;
  if (headings != nullptr) *headings = 0;
  const std::size_t n = face_points.size();
  if (!corrected.corrected || corrected.vehicle_class < 0 || n == 0 || points.size() == 0) return r;
  const SizePriorClass& cls = prior.classes[static_cast<std::size_t>(corrected.vehicle_class)];
  std::vector<double> px(n), py(n), a(n), b(n);
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < n; ++i) {
    px[i] = face_points.x[i] - sensor.x();
    py[i] = face_points.y[i] - sensor.y();
    mx += px[i];
    my += py[i];
  }
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double best = -1.0, best_theta = corrected.pose.yaw, best_du = 1.0, best_dv = 1.0;
  std::size_t count = 0;
  auto score = [&](double theta) {
    double du = 1.0, dv = 1.0;
    const double q = FaceScore(px, py, mx, my, theta, params, &a, &b, &du, &dv);
    ++count;
    if (q > best) {
      best = q;
      best_theta = theta;
      best_du = du;
      best_dv = dv;
    }
    return q;
  };
  // The sweep, in the order 0, -1, +1, -2, ... steps from the corrected yaw: the first of equal
  // scores is the nearest to it.
  const int steps = static_cast<int>(std::floor(params.yaw_span_deg / params.yaw_step_deg + 1e-9));
  const double step = params.yaw_step_deg * M_PI / 180.0;
  for (int j = 0; j <= 2 * steps; ++j) score(corrected.pose.yaw + ((j + 1) / 2) * (j % 2 == 1 ? -1 : 1) * step);
  // A golden-section search between the sweep's neighbours of the best heading, down to
  // refine_tolerance_deg; the best heading scored anywhere is kept.
  const double tol = params.refine_tolerance_deg * M_PI / 180.0;
  constexpr double kInvPhi = 0.6180339887498949;
  double lo = best_theta - step, hi = best_theta + step;
  double c1 = hi - kInvPhi * (hi - lo), c2 = lo + kInvPhi * (hi - lo);
  double q1 = score(c1), q2 = score(c2);
  while (hi - lo > tol) {
    if (q1 >= q2) {
      hi = c2;
      c2 = c1;
      q2 = q1;
      c1 = hi - kInvPhi * (hi - lo);
      q1 = score(c1);
    } else {
      lo = c1;
      c1 = c2;
      q1 = q2;
      c2 = lo + kInvPhi * (hi - lo);
      q2 = score(c2);
    }
  }
  if (headings != nullptr) *headings = count;
  // The box: the rectangle at the new heading that holds every point, grown from its visible
  // faces away from the sensor to the class's default size where it is smaller.
  const double c = std::cos(best_theta), s = std::sin(best_theta);
  double near_a = std::numeric_limits<double>::infinity(), near_b = near_a, far_a = -near_a, far_b = -near_a;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double x = points.x[i] - sensor.x(), y = points.y[i] - sensor.y();
    const double pa = best_du * (c * x + s * y), pb = best_dv * (c * y - s * x);
    near_a = std::min(near_a, pa);
    far_a = std::max(far_a, pa);
    near_b = std::min(near_b, pb);
    far_b = std::max(far_b, pb);
  }
  r.length = std::max(cls.default_length, far_a - near_a);
  r.width = std::max(cls.default_width, far_b - near_b);
  const double ca = best_du * (near_a + 0.5 * r.length), cb = best_dv * (near_b + 0.5 * r.width);
  r.pose = {sensor.x() + c * ca - s * cb, sensor.y() + s * ca + c * cb, WrapHalfPi(best_theta)};
  return r;
}

PoseEstimate CorrectedLShapeEstimator::EstimateFromPoints(const Cluster& cluster, const ScanContext& /*scan*/,
                                                          const PreparedPoints& prep, Rng& /*rng: deterministic*/) const {
  PoseEstimate e;
  bool outline = false;
  const PointsXY heading = HeadingPoints(prep.points, cluster.sensor_origin, params_.lshape, &outline);
  const LShapeFit fit = FitHeadingThenRectangle(prep.points, heading, outline, params_.lshape);
  SizeCorrection c = CorrectSize(fit.pose, fit.length, fit.width, cluster.sensor_origin, params_.size_prior);
  e.poses_evaluated = fit.angles;
  if (params_.face_fit.enabled && prep.points.size() >= static_cast<std::size_t>(params_.face_fit.min_points)) {
    std::size_t headings = 0;
    c = FitVisibleFaces(heading, prep.points, cluster.sensor_origin, c, params_.size_prior, params_.face_fit,
                        &headings);
    e.poses_evaluated += headings;
  }
  e.status = Status::kOk;
  e.pose = c.pose;
  e.score = fit.score;
  e.has_size = true;
  e.length = c.length;
  e.width = c.width;
  return e;
}

MinAreaEstimator::MinAreaEstimator(const EstimatorParams& params) : params_(params) { ValidateOrThrow(params_); }

PoseEstimate MinAreaEstimator::EstimateFromPoints(const Cluster& /*cluster*/, const ScanContext& /*scan*/,
                                                  const PreparedPoints& prep, Rng& /*rng: deterministic*/) const {
  PoseEstimate e;
  // The LFM paper's Algorithm 1, line 1: C_mb, theta_mb = minAreaRect(Z).
  double long_side = 0, short_side = 0;
  MinAreaRectPose(prep.points, &e.pose, &long_side, &short_side);
  e.status = Status::kOk;
  e.score = -long_side * short_side;  // minus the area, as the L-shape area criterion scores it
  e.poses_evaluated = 1;              // one rectangle: the calipers' candidates are not counted
  e.has_size = true;
  e.length = long_side;
  e.width = short_side;
  return e;
}

PcaBoxEstimator::PcaBoxEstimator(const EstimatorParams& params) : params_(params) { ValidateOrThrow(params_); }

PoseEstimate PcaBoxEstimator::EstimateFromPoints(const Cluster& /*cluster*/, const ScanContext& /*scan*/,
                                                 const PreparedPoints& prep, Rng& /*rng: closed form*/) const {
  PoseEstimate e;
  const PointsXY& p = prep.points;
  const std::size_t n = p.size();
  const Eigen::Vector2d mean = Centroid(p);
  const double mx = mean.x(), my = mean.y();
  double sxx = 0, syy = 0, sxy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = p.x[i] - mx, dy = p.y[i] - my;
    sxx += dx * dx;
    syy += dy * dy;
    sxy += dx * dy;
  }
  // The major axis of the 2 x 2 covariance: theta = atan2(2 sxy, sxx - syy) / 2.
  const double theta = 0.5 * std::atan2(2.0 * sxy, sxx - syy);
  e.status = Status::kOk;
  RectangleAlong(p, mx, my, theta, &e.pose, &e.length, &e.width);
  e.score = -e.length * e.width;
  e.poses_evaluated = 1;
  e.has_size = true;
  return e;
}

}  // namespace velopose::estimator
