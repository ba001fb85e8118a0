// The L-shape fitting of Zhang et al. (IV 2017) and the bare min-area rectangle: exact L-shapes
// at headings on and off the sweep's grid, every criterion on noisy L-shapes, the I-shape, the
// synthetic cars of the LFM's tests, bad input, determinism.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <ostream>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "support/stats.h"
#include "support/synthetic_cluster.h"
#include "velopose/estimator/lshape_estimator.h"

namespace velopose::estimator {
namespace {

using synthetic::BoxTarget;
using synthetic::Quantile;
using synthetic::SyntheticCluster;
using synthetic::SyntheticScanParams;
using synthetic::TargetGrid;
using Criterion = LShapeParams::Criterion;

constexpr double kDeg = M_PI / 180.0;
constexpr double kLength = 4.5, kWidth = 1.8;

const char* Name(Criterion c) {
  return c == Criterion::kVariance ? "variance" : c == Criterion::kArea ? "area" : "closeness";
}

// The L-shapes below are 2D outlines with no sensor to see them from: every point is fitted
// (outline_bin_deg = 0). `refine` false: the paper's sweep alone.
EstimatorParams WithCriterion(Criterion c, double step_deg = 1.0, bool refine = true) {
  EstimatorParams p;
  p.lshape.criterion = c;
  p.lshape.angle_step_deg = step_deg;
  p.lshape.refine = refine;
  p.lshape.outline_bin_deg = 0.0;
  return p;
}

// The two sides of a kLength x kWidth box that meet at its corner (-L/2, -W/2) in the box frame,
// a point every `spacing` metres from corner to corner (both ends included: the full L), each
// moved by `noise` x N(0, 1) in x and y when rng is given.
Cluster LShape(const Pose2& box, double spacing = 0.05, double noise = 0.0, Rng* rng = nullptr,
               bool width_side = true) {
  std::vector<Eigen::Vector2d> local;
  const int nl = static_cast<int>(std::lround(kLength / spacing)), nw = static_cast<int>(std::lround(kWidth / spacing));
  for (int i = 0; i <= nl; ++i) local.emplace_back(-0.5 * kLength + kLength * i / nl, -0.5 * kWidth);
  if (width_side) {
    for (int i = 1; i <= nw; ++i) local.emplace_back(-0.5 * kLength, -0.5 * kWidth + kWidth * i / nw);
  }
  const double c = std::cos(box.yaw), s = std::sin(box.yaw);
  Cluster cluster;
  for (const Eigen::Vector2d& q : local) {
    double x = box.x + c * q.x() - s * q.y(), y = box.y + s * q.x() + c * q.y();
    if (rng != nullptr) {
      x += noise * synthetic::Gaussian(*rng);
      y += noise * synthetic::Gaussian(*rng);
    }
    cluster.points.emplace_back(static_cast<float>(x), static_cast<float>(y), 0.5f);
  }
  return cluster;
}

double CentreError(const PoseEstimate& e, const Pose2& truth) {
  return std::hypot(e.pose.x - truth.x, e.pose.y - truth.y);
}

// Headings on the 1-degree grid, including both ends of the sweep and a wrap past pi/2.
TEST(LShapeEstimator, ExactLOnTheGridIsRecoveredExactly) {
  for (Criterion crit : {Criterion::kVariance, Criterion::kCloseness, Criterion::kArea}) {
    const LShapeEstimator est(WithCriterion(crit, 1.0, false));
    for (double deg : {0.0, 1.0, 30.0, 45.0, 89.0, 90.0, 120.0, -1.0, -60.0}) {
      const Pose2 truth{12.0, -4.0, WrapHalfPi(deg * kDeg)};
      Rng rng(1);
      const PoseEstimate e = est.Estimate(LShape(truth), rng);
      ASSERT_TRUE(e.ok()) << e.reason;
      SCOPED_TRACE(std::string(Name(crit)) + " heading " + std::to_string(deg));
      EXPECT_LT(CentreError(e, truth), 1e-3);
      EXPECT_LT(OrientationError(e.pose.yaw, truth.yaw), 1e-4);
      EXPECT_GT(e.pose.yaw, -M_PI_2);
      EXPECT_LE(e.pose.yaw, M_PI_2);
      EXPECT_TRUE(e.has_size);
      EXPECT_NEAR(e.length, kLength, 1e-3);
      EXPECT_NEAR(e.width, kWidth, 1e-3);
      EXPECT_EQ(e.poses_evaluated, 90u);
      EXPECT_EQ(e.num_used, e.num_points);
    }
  }
}

// Off the grid the best heading is a grid angle delta away, and the rectangle fitted there
// (the L's bounding box at the wrong angle) moves its centre by (L/2) sin(delta) along the
// width axis and widens by L sin(delta): 2 cm and 4 cm at delta = 0.5 degrees. The variance
// criterion picks the nearest grid angle; closeness may pick the next one (measured: one full
// step at 0.1 degrees). A finer sweep closes the gap.
TEST(LShapeEstimator, ExactLOffTheGridIsWithinTheStep) {
  for (Criterion crit : {Criterion::kVariance, Criterion::kCloseness}) {
    for (double step : {1.0, 0.1}) {
      const LShapeEstimator est(WithCriterion(crit, step, false));
      double worst_yaw = 0, worst_centre = 0;
      for (double deg : {0.3, 0.5, 0.77, 44.6, 45.5, 89.6, 89.95, -0.4, 67.25}) {
        const Pose2 truth{-8.0, 20.0, WrapHalfPi(deg * kDeg)};
        Rng rng(1);
        const PoseEstimate e = est.Estimate(LShape(truth), rng);
        ASSERT_TRUE(e.ok()) << e.reason;
        SCOPED_TRACE(std::string(Name(crit)) + " step " + std::to_string(step) + " heading " + std::to_string(deg));
        const double delta = OrientationError(e.pose.yaw, truth.yaw);
        EXPECT_LE(delta, (crit == Criterion::kVariance ? 0.5 : 1.0) * step * kDeg + 1e-9);
        EXPECT_LT(CentreError(e, truth), 0.5 * kLength * std::sin(delta) + 1e-3);
        EXPECT_NEAR(e.length, kLength, kWidth * std::sin(delta) + 1e-3);
        EXPECT_NEAR(e.width, kWidth, kLength * std::sin(delta) + 1e-3);
        worst_yaw = std::max(worst_yaw, delta / kDeg);
        worst_centre = std::max(worst_centre, CentreError(e, truth));
      }
      std::printf("%s, step %.1f deg: worst yaw error %.3f deg, centre %.4f m\n", Name(crit), step, worst_yaw,
                  worst_centre);
      if (step < 1) {
        EXPECT_LT(worst_centre, 0.005) << Name(crit);
      }
    }
  }
}

// A full L with 2 cm isotropic noise at 200 random poses within 30 m.
struct NoisyErrors {
  std::vector<double> yaw_deg, centre, length, width, area;
};

NoisyErrors FitNoisyLs(Criterion criterion) {
  const LShapeEstimator est(WithCriterion(criterion));
  Rng gen(2024);
  NoisyErrors r;
  for (int trial = 0; trial < 200; ++trial) {
    const Pose2 truth{-30 + 60 * UniformUnit(gen), -30 + 60 * UniformUnit(gen), WrapHalfPi(M_PI * UniformUnit(gen))};
    const PoseEstimate e = est.Estimate(LShape(truth, 0.05, 0.02, &gen), gen);
    EXPECT_TRUE(e.ok()) << e.reason;
    r.yaw_deg.push_back(OrientationError(e.pose.yaw, truth.yaw) / kDeg);
    r.centre.push_back(CentreError(e, truth));
    r.length.push_back(std::abs(e.length - kLength));
    r.width.push_back(std::abs(e.width - kWidth));
    r.area.push_back(e.length * e.width);
  }
  std::printf("%s: yaw median %.2f p95 %.2f max %.2f deg; centre median %.3f p95 %.3f m; |dL| median %.3f, "
              "|dW| median %.3f m\n",
              Name(criterion), Quantile(r.yaw_deg, 0.5), Quantile(r.yaw_deg, 0.95), Quantile(r.yaw_deg, 1.0),
              Quantile(r.centre, 0.5), Quantile(r.centre, 0.95), Quantile(r.length, 0.5), Quantile(r.width, 0.5));
  return r;
}

struct NoisyTolerance {
  Criterion criterion;
  double median_deg, p95_deg, median_centre, p95_centre;
};

void PrintTo(const NoisyTolerance& t, std::ostream* os) { *os << Name(t.criterion); }

class NoisyL : public ::testing::TestWithParam<NoisyTolerance> {};

// The measured figures (printed) with about 1.5x margin. The noise widens the bounding box by
// ~2 sigma on each side, so the centre sits ~3-4 cm out from the truth whatever the heading.
TEST_P(NoisyL, WithinTheMeasuredTolerance) {
  const NoisyTolerance tol = GetParam();
  const NoisyErrors r = FitNoisyLs(tol.criterion);
  EXPECT_LT(Quantile(r.yaw_deg, 0.5), tol.median_deg);
  EXPECT_LT(Quantile(r.yaw_deg, 0.95), tol.p95_deg);
  EXPECT_LT(Quantile(r.centre, 0.5), tol.median_centre);
  EXPECT_LT(Quantile(r.centre, 0.95), tol.p95_centre);
  EXPECT_LT(Quantile(r.length, 0.5), 0.07);
  EXPECT_LT(Quantile(r.width, 0.5), 0.08);
}

// Measured (seed 2024): variance yaw median 0.24, p95 0.53 deg, centre 0.036 / 0.053 m;
// closeness 0.34 / 1.08 deg, 0.036 / 0.055 m.
INSTANTIATE_TEST_SUITE_P(Criteria, NoisyL,
                         ::testing::Values(NoisyTolerance{Criterion::kVariance, 0.4, 0.8, 0.05, 0.075},
                                           NoisyTolerance{Criterion::kCloseness, 0.5, 1.6, 0.05, 0.075}),
                         [](const ::testing::TestParamInfo<NoisyTolerance>& p) {
                           return std::string(Name(p.param.criterion));
                         });

// The area criterion cannot tell an L's two sides from its diagonal: the bounding box of a right
// triangle has the area L W both along its legs and along its hypotenuse. Noise breaks the tie
// the wrong way: along the legs every point of the far side pushes the box out by its noise,
// along the hypotenuse only the few points at the three corners do. So on a noisy L the area
// criterion finds the smaller box, tilted by atan(W / L) = 21.8 degrees: it minimises what it
// is asked to, and is no heading estimator for an L (Zhang et al. rank it last).
TEST(LShapeEstimator, AreaCriterionOnANoisyLFindsTheDiagonalBox) {
  const NoisyErrors r = FitNoisyLs(Criterion::kArea);
  const double diagonal_deg = std::atan2(kWidth, kLength) / kDeg;
  EXPECT_NEAR(Quantile(r.yaw_deg, 0.05), diagonal_deg, 1.5);
  EXPECT_NEAR(Quantile(r.yaw_deg, 0.95), diagonal_deg, 1.5);
  // Smaller than the true box grown by the noise (~(L + 4 sigma)(W + 4 sigma) = 8.6 m^2).
  EXPECT_LT(Quantile(r.area, 0.5), kLength * kWidth * 1.02);
}

// One visible side (an end-on or broadside view): the rectangle degenerates to that segment,
// yaw along it (the nearest grid angle), centre at its middle, width the segment's extent across
// the grid angle, L sin(delta), or the noise's. Both edge choices: with the nearer edge taken
// point by point, the noisy line's points split between the segment's two long edges, which
// closeness rewards slightly turned (measured: 1.98 degrees at heading 17; per axis 0.06).
TEST(LShapeEstimator, IShapeGivesYawAlongTheLine) {
  for (const auto edges : {LShapeParams::Edges::kPerAxis, LShapeParams::Edges::kPerPoint})
  for (Criterion crit : {Criterion::kVariance, Criterion::kCloseness, Criterion::kArea}) {
    EstimatorParams p = WithCriterion(crit);
    p.lshape.edges = edges;
    const LShapeEstimator est(p);
    const bool loose = edges == LShapeParams::Edges::kPerPoint && crit == Criterion::kCloseness;
    for (double deg : {0.0, 17.0, 45.0, 90.0, -33.3, 89.8}) {
      SCOPED_TRACE(std::string(Name(crit)) + (loose ? " per point" : "") + " heading " + std::to_string(deg));
      const Pose2 box{5.0, 9.0, WrapHalfPi(deg * kDeg)};
      // The box's -W/2 side, from x = -L/2 to L/2 in the box frame: its middle is (0, -W/2).
      const Pose2 middle{box.x + 0.5 * kWidth * std::sin(box.yaw), box.y - 0.5 * kWidth * std::cos(box.yaw), box.yaw};
      Rng rng(static_cast<std::uint64_t>(deg + 100));
      const PoseEstimate exact = est.Estimate(LShape(box, 0.05, 0.0, nullptr, false), rng);
      ASSERT_TRUE(exact.ok()) << exact.reason;
      const double delta = OrientationError(exact.pose.yaw, box.yaw);
      EXPECT_LE(delta, 0.5 * kDeg + 1e-6);
      EXPECT_LT(CentreError(exact, middle), 1e-3);
      EXPECT_NEAR(exact.length, kLength, 1e-3);
      EXPECT_LT(exact.width, kLength * std::sin(delta) + 1e-3);
      const Cluster noisy_cluster = LShape(box, 0.05, 0.02, &rng, false);
      const PoseEstimate noisy = est.Estimate(noisy_cluster, rng);
      ASSERT_TRUE(noisy.ok()) << noisy.reason;
      const double noisy_delta = OrientationError(noisy.pose.yaw, box.yaw);
      EXPECT_LT(noisy_delta, (loose ? 2.5 : 1.5) * kDeg);
      EXPECT_LT(CentreError(noisy, middle), 0.05);
      EXPECT_LT(noisy.width, (loose ? kLength * std::sin(noisy_delta) : 0.0) + 0.16);  // +-2.5 sigma of 91 points
    }
  }
}

// The sweep covers [0, pi/2) whatever the step: K = ceil(90 / step) headings, none repeated.
TEST(LShapeEstimator, SweepCountsItsHeadings) {
  for (auto [step, angles] : {std::pair{1.0, 90u}, std::pair{0.1, 900u}, std::pair{0.7, 129u}, std::pair{10.0, 9u},
                              std::pair{7.0, 13u}}) {
    const LShapeEstimator est(WithCriterion(Criterion::kVariance, step, false));
    Rng rng(1);
    const PoseEstimate e = est.Estimate(LShape({0.0, 10.0, 0.3}), rng);
    ASSERT_TRUE(e.ok()) << e.reason;
    EXPECT_EQ(e.poses_evaluated, angles) << "step " << step;
    // The step is the yaw's resolution: 0.3 rad = 17.19 deg, the nearest multiple of `step`.
    EXPECT_LE(OrientationError(e.pose.yaw, 0.3), 0.5 * step * kDeg + 1e-9) << "step " << step;
  }
}

Cluster FromPoints(std::initializer_list<Eigen::Vector3f> points) {
  Cluster c;
  c.points = points;
  return c;
}

bool Finite(const PoseEstimate& e) {
  return std::isfinite(e.pose.x) && std::isfinite(e.pose.y) && std::isfinite(e.pose.yaw) && std::isfinite(e.score) &&
         std::isfinite(e.length) && std::isfinite(e.width);
}

// Both methods, every bad input: a defined status, a reason, finite numbers.
class BadInput : public ::testing::TestWithParam<std::string> {
 protected:
  std::unique_ptr<PoseEstimator> Make(const EstimatorParams& p = {}) {
    std::string error;
    std::unique_ptr<PoseEstimator> est = CreateEstimator(GetParam(), p, &error);
    EXPECT_NE(est, nullptr) << error;
    return est;
  }
};

TEST_P(BadInput, TooFewPointsSaysHowMany) {
  const std::unique_ptr<PoseEstimator> est = Make();
  Rng rng(1);
  for (const Cluster& c : {Cluster{}, FromPoints({{10, 0, 0}}), FromPoints({{10, 0, 0}, {10, 1, 0}})}) {
    const PoseEstimate e = est->Estimate(c, rng);
    EXPECT_EQ(e.status, Status::kTooFewPoints);
    EXPECT_NE(e.reason.find("needs at least 3 valid points, got " + std::to_string(c.points.size())),
              std::string::npos)
        << e.reason;
    EXPECT_EQ(e.num_points, c.points.size());
    EXPECT_TRUE(Finite(e));
  }
  // min_points above 3 is honoured; below 3 it is not: two points fix no heading.
  EstimatorParams p;
  p.min_points = 50;
  const PoseEstimate e = Make(p)->Estimate(LShape({0, 10, 0}, 0.5), rng);  // 10 + 4 points
  EXPECT_EQ(e.status, Status::kTooFewPoints);
  EXPECT_NE(e.reason.find("needs at least 50 valid points, got 14"), std::string::npos) << e.reason;
  p.min_points = 1;
  EXPECT_EQ(Make(p)->Estimate(FromPoints({{10, 0, 0}, {10, 1, 0}}), rng).status, Status::kTooFewPoints);
  EXPECT_TRUE(Make(p)->Estimate(FromPoints({{10, 0, 0}, {10, 1, 0}, {11, 0, 0}}), rng).ok());
}

TEST_P(BadInput, NonFinitePointsAreDroppedAndCounted) {
  const std::unique_ptr<PoseEstimator> est = Make();
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  Rng rng(2);
  const Cluster clean = LShape({15.0, 5.0, 1.0}, 0.05, 0.02, &rng);
  Cluster dirty;
  // Bad points interleaved: dropping them must leave exactly the clean cluster's answer.
  for (std::size_t i = 0; i < clean.points.size(); ++i) {
    dirty.points.push_back(clean.points[i]);
    if (i % 20 == 0) dirty.points.push_back({i % 40 == 0 ? nan : 1e30f, 1, 0});
  }
  dirty.points.push_back({1, inf, 0});
  dirty.points.push_back({1, 1, -inf});
  const std::size_t bad = dirty.points.size() - clean.points.size();
  const PoseEstimate a = est->Estimate(clean, rng), b = est->Estimate(dirty, rng);
  ASSERT_TRUE(b.ok()) << b.reason;
  EXPECT_EQ(b.num_points, clean.points.size() + bad);
  EXPECT_EQ(b.num_dropped, bad);
  EXPECT_EQ(b.num_used, clean.points.size());
  EXPECT_EQ(0, std::memcmp(&a.pose, &b.pose, sizeof(Pose2)));
  EXPECT_EQ(a.length, b.length);
  EXPECT_EQ(a.width, b.width);

  const PoseEstimate all_bad = est->Estimate(FromPoints({{nan, 0, 0}, {inf, 0, 0}, {0, nan, 0}, {0, 0, nan}}), rng);
  EXPECT_EQ(all_bad.status, Status::kTooFewPoints);
  EXPECT_EQ(all_bad.num_dropped, 4u);
  EXPECT_NE(all_bad.reason.find("got 0 (4 dropped"), std::string::npos) << all_bad.reason;
  EXPECT_TRUE(Finite(all_bad));
}

// Defined as: collinear points give status ok, the segment (width 0, yaw along it); coincident
// points give status ok, the point itself with length = width = 0.
TEST_P(BadInput, CollinearAndCoincidentPointsGiveADegenerateRectangle) {
  const std::unique_ptr<PoseEstimator> est = Make();
  Rng rng(3);
  Cluster line, diagonal, same, two_spots;
  for (int i = 0; i < 40; ++i) line.points.emplace_back(10.0f + 0.1f * i, 5.0f, 0.0f);  // y = 5, x in [10, 13.9]
  for (int i = 0; i < 40; ++i) diagonal.points.emplace_back(-3.0f - 0.1f * i, 2.0f + 0.1f * i, 0.0f);  // 135 deg
  for (int i = 0; i < 40; ++i) same.points.emplace_back(8.0f, -3.0f, 0.5f);
  for (int i = 0; i < 40; ++i) two_spots.points.emplace_back(i % 2 ? 8.0f : 9.0f, i % 2 ? 1.0f : 2.0f, 0.5f);
  const PoseEstimate a = est->Estimate(line, rng);
  ASSERT_TRUE(a.ok()) << a.reason;
  EXPECT_TRUE(Finite(a));
  EXPECT_LT(OrientationError(a.pose.yaw, 0.0), 1e-4);
  EXPECT_NEAR(a.pose.x, 11.95, 1e-4);
  EXPECT_NEAR(a.pose.y, 5.0, 1e-4);
  EXPECT_NEAR(a.length, 3.9, 1e-4);
  EXPECT_LT(a.width, 1e-4);
  const PoseEstimate d = est->Estimate(diagonal, rng);
  ASSERT_TRUE(d.ok()) << d.reason;
  EXPECT_TRUE(Finite(d));
  EXPECT_LT(OrientationError(d.pose.yaw, -M_PI_4), 1e-4);
  EXPECT_NEAR(d.length, 3.9 * std::sqrt(2.0), 1e-4);
  EXPECT_LT(d.width, 1e-4);
  const PoseEstimate b = est->Estimate(same, rng);
  ASSERT_TRUE(b.ok()) << b.reason;
  EXPECT_TRUE(Finite(b));
  EXPECT_NEAR(b.pose.x, 8.0, 1e-5);
  EXPECT_NEAR(b.pose.y, -3.0, 1e-5);
  EXPECT_LT(b.length, 1e-5);
  EXPECT_LT(b.width, 1e-5);
  // Two distinct spots lie on the two sides of an L at any heading (every criterion is
  // perfect everywhere): the heading is arbitrary, the centre their midpoint at every heading.
  const PoseEstimate c = est->Estimate(two_spots, rng);
  ASSERT_TRUE(c.ok()) << c.reason;
  EXPECT_TRUE(Finite(c));
  EXPECT_NEAR(c.pose.x, 8.5, 1e-5);
  EXPECT_NEAR(c.pose.y, 1.5, 1e-5);
}

// No seed is used: any generator state, the same bits, and the generator left untouched.
TEST_P(BadInput, DeterministicAndSeedFree) {
  const std::unique_ptr<PoseEstimator> est = Make();
  BoxTarget t;
  t.pose = {12.0, -7.0, 0.6};
  Rng scan(3);
  const Cluster cluster = SyntheticCluster(t, SyntheticScanParams{}, scan);
  Rng a(42), b(7);
  const PoseEstimate ea = est->Estimate(cluster, a), eb = est->Estimate(cluster, b);
  ASSERT_TRUE(ea.ok()) << ea.reason;
  EXPECT_EQ(0, std::memcmp(&ea.pose, &eb.pose, sizeof(Pose2)));
  EXPECT_EQ(ea.score, eb.score);
  EXPECT_EQ(ea.length, eb.length);
  EXPECT_EQ(ea.width, eb.width);
  EXPECT_EQ(ea.poses_evaluated, eb.poses_evaluated);
  EXPECT_EQ(a(), Rng(42)());
}

INSTANTIATE_TEST_SUITE_P(Methods, BadInput, ::testing::Values("lshape", "minarea"));

// The min-area rectangle of a full outline is the box itself, at any heading.
TEST(MinAreaEstimator, FullRectangleGivesExactPoseAndSize) {
  const MinAreaEstimator est{EstimatorParams{}};
  for (double deg : {0.0, 0.4, 30.0, 45.0, 89.6, 90.0, -70.0}) {
    SCOPED_TRACE("heading " + std::to_string(deg));
    const Pose2 truth{-20.0, 6.0, WrapHalfPi(deg * kDeg)};
    const double c = std::cos(truth.yaw), s = std::sin(truth.yaw);
    Cluster corners;
    for (double u : {-0.5 * kLength, 0.5 * kLength}) {
      for (double v : {-0.5 * kWidth, 0.5 * kWidth}) {
        corners.points.emplace_back(static_cast<float>(truth.x + c * u - s * v),
                                    static_cast<float>(truth.y + s * u + c * v), 0.0f);
      }
    }
    corners.points.emplace_back(static_cast<float>(truth.x), static_cast<float>(truth.y), 0.0f);  // an inside point
    Rng rng(1);
    const PoseEstimate e = est.Estimate(corners, rng);
    ASSERT_TRUE(e.ok()) << e.reason;
    EXPECT_LT(CentreError(e, truth), 1e-4);
    EXPECT_LT(OrientationError(e.pose.yaw, truth.yaw), 1e-4);
    EXPECT_TRUE(e.has_size);
    EXPECT_NEAR(e.length, kLength, 1e-4);
    EXPECT_NEAR(e.width, kWidth, 1e-4);
    EXPECT_NEAR(e.score, -kLength * kWidth, 1e-3);
    EXPECT_EQ(e.num_used, 5u);
  }
}

struct GridErrors {
  std::vector<double> yaw_deg, centre;
};

// The LFM tests' grid of views (seed 7), generated once for every method.
const std::vector<std::pair<BoxTarget, Cluster>>& SyntheticGrid() {
  static const std::vector<std::pair<BoxTarget, Cluster>> grid = [] {
    Rng scan(7);
    std::vector<std::pair<BoxTarget, Cluster>> g;
    for (const BoxTarget& t : TargetGrid()) g.emplace_back(t, SyntheticCluster(t, SyntheticScanParams{}, scan));
    return g;
  }();
  return grid;
}

GridErrors OnTheGrid(const PoseEstimator& est, const std::string& label) {
  GridErrors g;
  for (const auto& [t, c] : SyntheticGrid()) {
    Rng rng(1);
    const PoseEstimate e = est.Estimate(c, rng);
    EXPECT_TRUE(e.ok()) << e.reason;
    g.yaw_deg.push_back(OrientationError(e.pose.yaw, t.pose.yaw) / kDeg);
    g.centre.push_back(CentreError(e, t.pose));
  }
  std::printf("%s on %zu synthetic cars at 5-40 m: yaw median %.2f p95 %.2f deg; centre median %.3f p95 %.3f m\n",
              label.c_str(), g.yaw_deg.size(), Quantile(g.yaw_deg, 0.5), Quantile(g.yaw_deg, 0.95),
              Quantile(g.centre, 0.5), Quantile(g.centre, 0.95));
  return g;
}

// The tests' synthetic cars (unoccluded 4.8 x 1.8 m boxes, roofs, 2 cm range noise, every
// heading): the L-shape's heading is good, its centre is not, since it sees only the near sides
// and sizes the box from them (a far side, unseen, shrinks it). Bounds: the measured figures
// (printed) with margin.
TEST(LShapeEstimator, SyntheticCarsAt5To40m) {
  for (Criterion crit : {Criterion::kVariance, Criterion::kCloseness, Criterion::kArea}) {
    const GridErrors g = OnTheGrid(LShapeEstimator(WithCriterion(crit)), std::string("lshape ") + Name(crit));
    SCOPED_TRACE(Name(crit));
    // Measured: variance 0.46 / 5.27 deg, 0.079 m median; closeness 0.27 / 0.73 deg, 0.070 m;
    // area 0.68 / 20.9 deg (the diagonal box of the noisy L), 0.53 m.
    switch (crit) {
      case Criterion::kVariance:
        EXPECT_LT(Quantile(g.yaw_deg, 0.5), 0.8);
        EXPECT_LT(Quantile(g.yaw_deg, 0.95), 8.0);
        EXPECT_LT(Quantile(g.centre, 0.5), 0.12);
        break;
      case Criterion::kCloseness:
        EXPECT_LT(Quantile(g.yaw_deg, 0.5), 0.5);
        EXPECT_LT(Quantile(g.yaw_deg, 0.95), 1.2);
        EXPECT_LT(Quantile(g.centre, 0.5), 0.12);
        break;
      case Criterion::kArea:
        EXPECT_LT(Quantile(g.yaw_deg, 0.5), 1.2);
        break;
    }
  }
  // Measured: 0.55 / 21.2 deg, 0.62 m: the min-area rectangle has the area criterion's weakness.
  const GridErrors m = OnTheGrid(MinAreaEstimator(EstimatorParams{}), "minarea");
  EXPECT_LT(Quantile(m.yaw_deg, 0.5), 1.0);
}

// The golden-section refinement finds headings between the sweep's: an exact L off the grid
// comes out within 0.01 degrees (the sweep alone: up to half its 1-degree step), in about 12
// more headings, and never with a worse criterion than the sweep's best.
TEST(LShapeEstimator, RefinementFindsHeadingsBetweenTheSweepsSteps) {
  for (Criterion crit : {Criterion::kVariance, Criterion::kCloseness}) {
    const LShapeEstimator sweep(WithCriterion(crit, 1.0, false)), refined(WithCriterion(crit, 1.0, true));
    double worst = 0, worst_sweep = 0;
    for (double deg : {0.3, 0.5, 0.77, 44.6, 45.5, 89.6, 89.95, -0.4, 67.25}) {
      SCOPED_TRACE(std::string(Name(crit)) + " heading " + std::to_string(deg));
      const Pose2 truth{-8.0, 20.0, WrapHalfPi(deg * kDeg)};
      Rng rng(1);
      const PoseEstimate a = sweep.Estimate(LShape(truth), rng), b = refined.Estimate(LShape(truth), rng);
      ASSERT_TRUE(a.ok() && b.ok());
      EXPECT_GE(b.score, a.score);
      EXPECT_GT(b.poses_evaluated, 90u);
      EXPECT_LT(b.poses_evaluated, 90u + 20u);
      worst = std::max(worst, OrientationError(b.pose.yaw, truth.yaw) / kDeg);
      worst_sweep = std::max(worst_sweep, OrientationError(a.pose.yaw, truth.yaw) / kDeg);
    }
    std::printf("%s: worst yaw error, sweep alone %.3f deg, refined %.4f deg\n", Name(crit), worst_sweep, worst);
    EXPECT_LT(worst, crit == Criterion::kVariance ? 0.01 : 0.15);  // closeness: its d0 floor makes plateaus
    EXPECT_GT(worst_sweep, 0.3);
  }
}

// The outline keeps the nearest point per bearing: of a box's two faces seen from the sensor
// and points over its top, only the faces' points remain, one per bin.
TEST(LShapeEstimator, OutlineKeepsTheNearFacesOnly) {
  PointsXY pts;
  auto add = [&](double x, double y) {
    pts.x.push_back(static_cast<float>(x));
    pts.y.push_back(static_cast<float>(y));
    pts.weight.push_back(1.0f);
  };
  // A 4 x 2 m box with corners (20, -1) .. (24, 1) seen from the origin: only its face x = 20
  // faces the sensor (y from -1 to 1); the points over its top lie behind that face.
  for (int i = 0; i <= 100; ++i) add(20.0, -1.0 + 0.02 * i);  // 0.057 degrees apart: every bin holds one
  for (int i = 0; i < 200; ++i) add(20.5 + 0.0175 * i, -0.9 + 0.009 * i);  // over the top, behind the face
  const PointsXY outline = OutlinePoints(pts, Eigen::Vector2d(0, 0), 0.1);
  ASSERT_GT(outline.size(), 20u);
  for (std::size_t i = 0; i < outline.size(); ++i) EXPECT_FLOAT_EQ(outline.x[i], 20.0f) << i;
  // 2 m at 20 m span 5.7 degrees: at most one point per 0.1-degree bin, one per bin that holds any.
  EXPECT_LE(outline.size(), 58u);
  EXPECT_EQ(OutlinePoints(pts, Eigen::Vector2d(0, 0), 0.0).size(), pts.size());
}

// CorrectSize, case by case (SizePriorParams states the rule; the default classes car, truck,
// bus).
TEST(LShapeCorrected, SizePriorCases) {
  const SizePriorParams prior;
  const Eigen::Vector2d sensor(0, 0);
  // A car seen end-on at 30 m: its 1.8 m rear, a few centimetres deep, fitted along the face.
  SizeCorrection c = CorrectSize({30.0, 0.0, M_PI_2}, 1.8, 0.1, sensor, prior);
  EXPECT_EQ(c.vehicle_class, 0);
  EXPECT_TRUE(c.corrected);
  EXPECT_TRUE(c.turned);
  EXPECT_LT(OrientationError(c.pose.yaw, 0.0), 1e-9);
  EXPECT_DOUBLE_EQ(c.length, 4.4);
  EXPECT_DOUBLE_EQ(c.width, 1.85);
  EXPECT_NEAR(c.pose.x, 30.0 + 0.5 * (4.4 - 0.1), 1e-9);  // grown away from the sensor
  EXPECT_NEAR(std::abs(c.pose.y), 0.5 * (1.85 - 1.8), 1e-9);
  // Broadside at 20 m: the 4.5 m side is the length; the width grows away from the sensor.
  c = CorrectSize({0.0, 20.0, 0.0}, 4.5, 0.2, sensor, prior);
  EXPECT_TRUE(c.corrected);
  EXPECT_FALSE(c.turned);
  EXPECT_DOUBLE_EQ(c.length, 4.5);
  EXPECT_DOUBLE_EQ(c.width, 1.85);
  EXPECT_NEAR(c.pose.y, 20.0 + 0.5 * (1.85 - 0.2), 1e-9);
  EXPECT_NEAR(c.pose.x, 0.0, 1e-9);
  // A sparse end-on view whose roof points give it depth: 2.07 m along the line of sight, 0.94 m
  // across. No side is a length: the length lies along the line of sight.
  c = CorrectSize({25.0, 3.0, std::atan2(3.0, 25.0)}, 2.07, 0.94, sensor, prior);
  EXPECT_TRUE(c.corrected);
  EXPECT_FALSE(c.turned);
  EXPECT_DOUBLE_EQ(c.length, 4.4);
  // The same box turned square to the line of sight (a far car's rear face, with depth).
  c = CorrectSize({25.0, 3.0, std::atan2(3.0, 25.0) + M_PI_2}, 2.07, 0.94, sensor, prior);
  EXPECT_TRUE(c.turned);
  EXPECT_LT(OrientationError(c.pose.yaw, std::atan2(3.0, 25.0)), 1e-9);
  // A side between the car's bands (2.5-3.0 m): with only the car class, the fit stands.
  SizePriorParams cars_only;
  cars_only.classes.resize(1);
  c = CorrectSize({10.0, 10.0, 0.7}, 2.8, 0.3, sensor, cars_only);
  EXPECT_EQ(c.vehicle_class, 0);
  EXPECT_FALSE(c.corrected);
  EXPECT_DOUBLE_EQ(c.pose.yaw, 0.7);
  EXPECT_DOUBLE_EQ(c.length, 2.8);
  // A car's corner with a partial side: 2.71 m (between the car's bands) beside its 1.79 m end,
  // the side 52 degrees off the line of sight. Two faces each at least a car's minimum width: the
  // longer is part of the car's length (the truck class would take it for an end and turn the box).
  const double along = std::atan2(10.0, 10.0) + 52.0 * kDeg;
  c = CorrectSize({10.0, 10.0, along}, 2.71, 1.79, sensor, prior);
  EXPECT_EQ(c.vehicle_class, 0);
  EXPECT_TRUE(c.corrected);
  EXPECT_FALSE(c.turned);
  EXPECT_LT(OrientationError(c.pose.yaw, along), 1e-9);
  EXPECT_DOUBLE_EQ(c.length, 4.4);
  // With every class, the next class that tells decides: a bus's 2.55 m rear, square to the line
  // of sight at 50 m, is no car's width but a truck's, whose length lies along the line of sight.
  c = CorrectSize({50.0, 0.0, M_PI_2}, 2.55, 0.2, sensor, prior);
  EXPECT_EQ(c.vehicle_class, 1);
  EXPECT_TRUE(c.turned);
  EXPECT_LT(OrientationError(c.pose.yaw, 0.0), 1e-9);
  EXPECT_DOUBLE_EQ(c.length, 5.95);
  // A bus's 12 m side: no car nor truck admits it.
  c = CorrectSize({0.0, -40.0, 0.1}, 12.0, 0.3, sensor, prior);
  EXPECT_EQ(c.vehicle_class, 2);
  EXPECT_FALSE(c.turned);
  EXPECT_DOUBLE_EQ(c.width, 2.6);
  EXPECT_LT(c.pose.y, -40.0);
  // Larger than every class: unchanged.
  c = CorrectSize({0.0, -40.0, 0.1}, 20.0, 3.0, sensor, prior);
  EXPECT_EQ(c.vehicle_class, -1);
  EXPECT_FALSE(c.corrected);
}

// The synthetic cars seen end-on at 40-60 m, where `lshape` often puts the long side along the
// rear it sees; lshape-corrected turns them the right way.
TEST(LShapeCorrected, FarEndOnCarsComeOutAlongTheLineOfSight) {
  std::string error;
  const std::unique_ptr<PoseEstimator> plain = CreateEstimator("lshape", EstimatorParams{}, &error);
  const std::unique_ptr<PoseEstimator> corrected = CreateEstimator("lshape-corrected", EstimatorParams{}, &error);
  ASSERT_TRUE(plain && corrected) << error;
  Rng scan(5);
  int views = 0, plain_under5 = 0, corrected_under5 = 0;
  for (double range : {40.0, 50.0, 60.0}) {
    for (double bearing_deg : {-60.0, -20.0, 10.0, 45.0, 100.0, 170.0}) {
      for (double off_deg : {-3.0, 0.0, 4.0}) {
        BoxTarget t;
        t.length = 4.5;
        t.width = 1.8;
        const double b = bearing_deg * kDeg;
        t.pose = {range * std::cos(b), range * std::sin(b), WrapHalfPi(b + off_deg * kDeg)};
        const Cluster c = SyntheticCluster(t, SyntheticScanParams{}, scan);
        if (c.points.size() < 10) continue;
        ++views;
        Rng rng(1);
        const PoseEstimate a = plain->Estimate(c, rng), e = corrected->Estimate(c, rng);
        ASSERT_TRUE(a.ok() && e.ok());
        plain_under5 += OrientationError(a.pose.yaw, t.pose.yaw) < 5 * kDeg;
        corrected_under5 += OrientationError(e.pose.yaw, t.pose.yaw) < 5 * kDeg;
      }
    }
  }
  std::printf("%d end-on views at 40-60 m: under 5 deg lshape %d, lshape-corrected %d\n", views, plain_under5,
              corrected_under5);
  // Measured: 54 views, lshape 33, lshape-corrected 53. The sparse views' roofs give lshape
  // some depth to fit; the rest it turns across.
  ASSERT_GT(views, 40);
  EXPECT_GE(corrected_under5, views * 95 / 100);
  EXPECT_GE(corrected_under5, plain_under5 + views / 4);
}

// A car's two near faces seen from the origin: a 4.4 x 1.85 m box (the car class's default
// size) at (20, 3), yaw 0: its rear at x = 17.8 and its right side at y = 2.075, a point every
// 5 cm on the rear and 10 cm on the side.
PointsXY NearFacesOfACar() {
  PointsXY p;
  auto add = [&](double x, double y) {
    p.x.push_back(static_cast<float>(x));
    p.y.push_back(static_cast<float>(y));
    p.weight.push_back(1.0f);
  };
  for (int i = 0; i <= 37; ++i) add(17.8, 2.075 + 0.05 * i);
  for (int i = 1; i <= 44; ++i) add(17.8 + 0.1 * i, 2.075);
  return p;
}

// The size prior's box with its yaw `off_deg` off the car's.
SizeCorrection CorrectedBox(double off_deg) {
  SizeCorrection c;
  c.corrected = true;
  c.vehicle_class = 0;
  c.pose = {20.0, 3.0, off_deg * kDeg};
  c.length = 4.4;
  c.width = 1.85;
  return c;
}

// The face fit turns a heading the L-shape got 8 or 14 degrees wrong onto the faces, and the box
// grows from them to the class's size: the car's own pose.
TEST(LShapeCorrected, FaceFitTurnsTheHeadingOntoTheVisibleFaces) {
  const PointsXY p = NearFacesOfACar();
  for (double off : {-14.0, 8.0}) {
    std::size_t headings = 0;
    const SizeCorrection r = FitVisibleFaces(p, p, Eigen::Vector2d::Zero(), CorrectedBox(off), SizePriorParams{},
                                             FaceFitParams{}, &headings);
    EXPECT_NEAR(r.pose.yaw, 0.0, 0.01 * kDeg) << off;
    EXPECT_NEAR(r.pose.x, 20.0, 1e-3) << off;
    EXPECT_NEAR(r.pose.y, 3.0, 1e-3) << off;
    EXPECT_NEAR(r.length, 4.4, 1e-3);
    EXPECT_NEAR(r.width, 1.85, 1e-3);
    EXPECT_GT(headings, 121u);  // the 121 of the sweep, then the golden section's
  }
  // Beyond yaw_span_deg the sweep does not reach it.
  FaceFitParams narrow;
  narrow.yaw_span_deg = 5;
  const SizeCorrection r =
      FitVisibleFaces(p, p, Eigen::Vector2d::Zero(), CorrectedBox(8.0), SizePriorParams{}, narrow);
  EXPECT_GT(std::abs(r.pose.yaw), 2.5 * kDeg);
}

// A mirror's few returns 15 cm in front of the side: the face moves back into the side's points,
// and the heading stays within a few tenths of a degree (measured 0.28; the mirror's points, within
// face_band of the face, still pull it); a face kept at the nearest point, at the mirror, tilts
// by 2.4 degrees.
TEST(LShapeCorrected, FaceFitLeavesStrayReturnsInFrontOfAFace) {
  PointsXY p = NearFacesOfACar();
  for (double x : {19.0, 19.05, 19.1}) {
    p.x.push_back(static_cast<float>(x));
    p.y.push_back(1.925f);
    p.weight.push_back(1.0f);
  }
  const SizeCorrection r = FitVisibleFaces(p, p, Eigen::Vector2d::Zero(), CorrectedBox(6.0), SizePriorParams{},
                                           FaceFitParams{});
  EXPECT_LT(std::abs(r.pose.yaw), 0.4 * kDeg);
  // The faces kept at the nearest points (face_iterations 0).
  FaceFitParams fixed;
  fixed.face_iterations = 0;
  const SizeCorrection t = FitVisibleFaces(p, p, Eigen::Vector2d::Zero(), CorrectedBox(6.0), SizePriorParams{}, fixed);
  EXPECT_GT(std::abs(t.pose.yaw), 1.5 * kDeg);
}

// Nothing to refit: a box the prior did not correct, no points.
TEST(LShapeCorrected, FaceFitKeepsAnUncorrectedBox) {
  const PointsXY p = NearFacesOfACar();
  SizeCorrection c = CorrectedBox(8.0);
  c.corrected = false;
  SizeCorrection r = FitVisibleFaces(p, p, Eigen::Vector2d::Zero(), c, SizePriorParams{}, FaceFitParams{});
  EXPECT_EQ(r.pose.yaw, c.pose.yaw);
  r = FitVisibleFaces(PointsXY{}, p, Eigen::Vector2d::Zero(), CorrectedBox(8.0), SizePriorParams{}, FaceFitParams{});
  EXPECT_EQ(r.pose.yaw, 8.0 * kDeg);
}

TEST(LShapeEstimator, FactoryAndParameters) {
  std::string error;
  const std::unique_ptr<PoseEstimator> l = CreateEstimator("lshape", EstimatorParams{}, &error);
  ASSERT_NE(l, nullptr) << error;
  EXPECT_EQ(l->name(), "lshape");
  const std::unique_ptr<PoseEstimator> m = CreateEstimator("minarea", EstimatorParams{}, &error);
  ASSERT_NE(m, nullptr) << error;
  EXPECT_EQ(m->name(), "minarea");
  EstimatorParams p;
  p.lshape.angle_step_deg = 0;
  EXPECT_EQ(CreateEstimator("lshape", p, &error), nullptr);
  EXPECT_EQ(error, "LShapeParams::angle_step_deg must be in [0.01, 10] (got 0)");
  try {
    LShapeEstimator est(p);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "LShapeParams::angle_step_deg must be in [0.01, 10] (got 0)");
  }
  p = {};
  p.lshape.outline_min_points = 2;
  EXPECT_EQ(CreateEstimator("lshape", p, &error), nullptr);
  EXPECT_EQ(error, "LShapeParams::outline_min_points must be in [3, 1e6] (got 2)");
  p = {};
  p.size_prior.classes[0].max_width = 3.5;  // reaches into the car's length band
  EXPECT_EQ(CreateEstimator("lshape-corrected", p, &error), nullptr);
  EXPECT_EQ(error, "SizePriorParams::classes[0].min_length must be above max_width (got 3)");
  p.size_prior.classes.clear();
  EXPECT_THROW(CorrectedLShapeEstimator{p}, std::invalid_argument);
  p = {};
  p.face_fit.yaw_step_deg = 20;
  EXPECT_EQ(CreateEstimator("lshape-corrected", p, &error), nullptr);
  EXPECT_EQ(error, "FaceFitParams::yaw_step_deg must be in [0.01, yaw_span_deg] (got 20)");
  p = {};
  p.face_fit.face_band = 0;
  EXPECT_EQ(CreateEstimator("lshape-corrected", p, &error), nullptr);
  EXPECT_EQ(error, "FaceFitParams::face_band must be in [0.01, 2] (got 0)");
  p = {};
  p.face_fit.min_points = 2;
  EXPECT_EQ(CreateEstimator("lshape-corrected", p, &error), nullptr);
  EXPECT_EQ(error, "FaceFitParams::min_points must be in [3, 1e6] (got 2)");
  p = {};
  p.min_points = 0;
  EXPECT_THROW(MinAreaEstimator{p}, std::invalid_argument);
  EXPECT_THROW(FitLShape(PointsXY{}, LShapeParams{}), std::invalid_argument);
}

}  // namespace
}  // namespace velopose::estimator
