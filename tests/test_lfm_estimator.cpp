// The paper's estimator end to end on synthetic clusters: accuracy over a grid of views, the
// precomputed field against the exact erf model, determinism, the end-on ambiguity, bad input.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include <gtest/gtest.h>

#include "support/stats.h"
#include "support/synthetic_cluster.h"
#include "velopose/estimator/lfm_estimator.h"

namespace velopose::estimator {
namespace {

using synthetic::BoxTarget;
using synthetic::SyntheticCluster;
using synthetic::SyntheticScanParams;
using synthetic::TargetGrid;
using synthetic::Mean;
using synthetic::Quantile;

constexpr double kDeg = M_PI / 180.0;

std::vector<Cluster> Clusters(const std::vector<BoxTarget>& targets, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<Cluster> clusters;
  for (const BoxTarget& t : targets) clusters.push_back(SyntheticCluster(t, SyntheticScanParams{}, rng));
  return clusters;
}

struct Errors {
  std::vector<PoseEstimate> estimates;
  std::vector<double> position, orientation_deg;
};

Errors Evaluate(const PoseEstimator& est, const std::vector<BoxTarget>& targets, const std::vector<Cluster>& clusters) {
  Errors e;
  for (std::size_t i = 0; i < targets.size(); ++i) {
    Rng rng(100 + i);
    const PoseEstimate r = est.Estimate(clusters[i], rng);
    EXPECT_TRUE(r.ok()) << r.reason;
    e.estimates.push_back(r);
    e.position.push_back(std::hypot(r.pose.x - targets[i].pose.x, r.pose.y - targets[i].pose.y));
    e.orientation_deg.push_back(OrientationError(r.pose.yaw, targets[i].pose.yaw) / kDeg);
  }
  return e;
}

TEST(LfmEstimator, RecoversKnownPosesOnSyntheticClusters) {
  // The contract: 95th percentile under 0.10 m and 2 degrees over 5-40 m, all headings.
  const LikelihoodFieldEstimator est(EstimatorParams{});
  const std::vector<BoxTarget> targets = TargetGrid();
  const Errors e = Evaluate(est, targets, Clusters(targets, 7));
  const double p95_pos = Quantile(e.position, 0.95), p95_deg = Quantile(e.orientation_deg, 0.95);
  std::printf("%zu estimates: position mean %.3f m, p95 %.3f m; orientation mean %.2f deg, p95 %.2f deg\n",
              e.position.size(), Mean(e.position), p95_pos, Mean(e.orientation_deg), p95_deg);
  EXPECT_LT(p95_pos, 0.10);
  EXPECT_LT(p95_deg, 2.0);
  // The median says whether the model is unbiased: the flips below cannot move it.
  EXPECT_LT(Quantile(e.position, 0.5), 0.02);
  EXPECT_LT(Quantile(e.orientation_deg, 0.5), 0.5);
}

TEST(LfmEstimator, PrecomputedFieldMatchesExactModel) {
  // Same clusters, same seeds, bilinear field against the exact erf sums of Eq. 4: the accuracy
  // (mean and 95th percentile error against the truth) must match within 1 cm and 0.2 degrees.
  // Estimate by estimate they agree as closely, except where a view has two modes of nearly
  // equal score: there the scorers' last-digit differences steer the search to either.
  EstimatorParams fast_params, exact_params;
  exact_params.use_precomputed_field = false;
  const LikelihoodFieldEstimator fast(fast_params), exact(exact_params);
  const std::vector<BoxTarget> targets = TargetGrid(3);
  const std::vector<Cluster> clusters = Clusters(targets, 11);
  const Errors a = Evaluate(fast, targets, clusters), b = Evaluate(exact, targets, clusters);
  for (double q : {0.5, 0.95}) {
    EXPECT_NEAR(Quantile(a.position, q), Quantile(b.position, q), 0.01) << "quantile " << q;
    EXPECT_NEAR(Quantile(a.orientation_deg, q), Quantile(b.orientation_deg, q), 0.2) << "quantile " << q;
  }
  EXPECT_NEAR(Mean(a.position), Mean(b.position), 0.01);
  EXPECT_NEAR(Mean(a.orientation_deg), Mean(b.orientation_deg), 0.2);
  int same = 0;
  for (std::size_t i = 0; i < targets.size(); ++i) {
    const Pose2& ea = a.estimates[i].pose;
    const Pose2& eb = b.estimates[i].pose;
    same += std::hypot(ea.x - eb.x, ea.y - eb.y) < 0.01 && OrientationError(ea.yaw, eb.yaw) < 0.2 * kDeg;
  }
  std::printf("%d of %zu estimates within 1 cm and 0.2 deg of the exact model's\n", same, targets.size());
  EXPECT_GE(same, 0.95 * targets.size());
}

TEST(LfmEstimator, SameSeedSameBits) {
  const LikelihoodFieldEstimator est(EstimatorParams{});
  BoxTarget t;
  t.pose = {12.0, -7.0, 0.6};
  Rng scan(3);
  const Cluster cluster = SyntheticCluster(t, SyntheticScanParams{}, scan);
  Rng a(42), b(42);
  const PoseEstimate ea = est.Estimate(cluster, a), eb = est.Estimate(cluster, b);
  EXPECT_EQ(0, std::memcmp(&ea.pose, &eb.pose, sizeof(Pose2)));
  EXPECT_EQ(ea.score, eb.score);
  EXPECT_EQ(ea.poses_evaluated, eb.poses_evaluated);
  // The generator is the only source of randomness: its state moved identically.
  EXPECT_EQ(a(), b());
}

// A car seen exactly end-on shows one 1.8 m face: in the xy plane, the true pose and its
// 90-degree flip explain those points equally well, and only evidence from outside the
// cluster (free space, a heading prior, tracking) tells them apart. docs/estimator.md.
// The flip check's second search starts from the box turned by 90 degrees and moved behind the
// faces the sensor (at the origin) sees: end-on, broadside and at a corner, the turned 4.8 x
// 1.8 m box's near sides lie where the first box's visible faces are.
TEST(FlipCheck, TheTurnedSearchStartsBehindTheFacesSeen) {
  const Eigen::Vector2d sensor(0, 0);
  struct Case {
    Pose2 box, turned;
  };
  const Case cases[] = {{{10, 0, 0}, {8.5, 0, M_PI_2}},      // end-on: the face at x = 7.6
                        {{0, 10, 0}, {0, 11.5, M_PI_2}},     // broadside: the side at y = 9.1
                        {{10, 5, 0}, {8.5, 6.5, M_PI_2}},    // the corner (7.6, 4.1)
                        {{-10, -5, 0}, {-8.5, -6.5, M_PI_2}}};
  for (const Case& c : cases) {
    const Pose2 t = TurnedKeepingTheSidesSeen(c.box, sensor, 4.8, 1.8);
    EXPECT_NEAR(t.x, c.turned.x, 1e-9) << c.box.x << ", " << c.box.y;
    EXPECT_NEAR(t.y, c.turned.y, 1e-9) << c.box.x << ", " << c.box.y;
    EXPECT_NEAR(OrientationError(t.yaw, c.turned.yaw), 0.0, 1e-9) << c.box.x << ", " << c.box.y;
  }
  // Lengthwise along y, the box at (10, 5) spans x 9.1-10.9, y 2.6-7.4: turned, it lies along x
  // from the same near corner (9.1, 2.6).
  const Pose2 a = TurnedKeepingTheSidesSeen({10, 5, M_PI_2}, sensor, 4.8, 1.8);
  EXPECT_NEAR(a.x, 11.5, 1e-9);
  EXPECT_NEAR(a.y, 3.5, 1e-9);
  EXPECT_NEAR(OrientationError(a.yaw, 0.0), 0.0, 1e-9);
}

TEST(LfmEstimator, EndOnViewIsAmbiguousWithoutARoof) {
  const LikelihoodFieldEstimator est(EstimatorParams{});
  BoxTarget t;
  t.pose = {25.0, 0.0, 0.0};  // the sensor looks at the rear face
  Rng scan(5);
  const Cluster cluster = SyntheticCluster(t, SyntheticScanParams{}, scan);
  const PreparedPoints prep = PreparePoints(cluster, 0.1, 1e4, 0.5);
  const int real = est.num_levels() - 1;
  const double truth = est.LogLikelihood(prep.points, cluster.sensor_origin, t.pose, real, true);
  // The flip: the long side facing the sensor, its band on the rear face's points.
  const Pose2 flip{t.pose.x - 2.4 + 0.9, t.pose.y, M_PI_2};
  const double flipped = est.LogLikelihood(prep.points, cluster.sensor_origin, flip, real, true);
  EXPECT_GT(truth, 0.0);
  EXPECT_NEAR(flipped, truth, 0.1 * truth);
  // Nearer, the sensor sees over the roof: roof points lie inside the true box and outside the
  // flipped one, and the flip loses clearly.
  t.pose = {7.5, 0.0, 0.0};
  const Cluster near_cluster = SyntheticCluster(t, SyntheticScanParams{}, scan);
  Rng rng(1);
  const PoseEstimate e = est.Estimate(near_cluster, rng);
  ASSERT_TRUE(e.ok());
  EXPECT_LT(OrientationError(e.pose.yaw, 0.0), 2 * kDeg);
  EXPECT_LT(std::hypot(e.pose.x - 7.5, e.pose.y), 0.1);
}

Cluster FromPoints(std::initializer_list<Eigen::Vector3f> points) {
  Cluster c;
  c.points = points;
  return c;
}

TEST(LfmEstimator, EmptyAndTinyClustersHaveAStatusAndAReason) {
  const LikelihoodFieldEstimator est(EstimatorParams{});
  Rng rng(1);
  for (const Cluster& c : {Cluster{}, FromPoints({{10, 0, 0}}), FromPoints({{10, 0, 0}, {10, 1, 0}})}) {
    const PoseEstimate e = est.Estimate(c, rng);
    EXPECT_EQ(e.status, Status::kTooFewPoints);
    EXPECT_NE(e.reason.find("at least 3 valid points, got " + std::to_string(c.points.size())), std::string::npos)
        << e.reason;
    EXPECT_EQ(e.num_points, c.points.size());
  }
}

TEST(LfmEstimator, NonFinitePointsAreDroppedAndCounted) {
  const LikelihoodFieldEstimator est(EstimatorParams{});
  BoxTarget t;
  t.pose = {15.0, 5.0, 1.0};
  Rng rng(2);
  Cluster c = SyntheticCluster(t, SyntheticScanParams{}, rng);
  const std::size_t clean = c.points.size();
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  c.points.push_back({nan, 1, 0});
  c.points.push_back({1, inf, 0});
  c.points.push_back({1, 1, -inf});
  c.points.push_back({1e30f, 0, 0});
  const PoseEstimate e = est.Estimate(c, rng);
  ASSERT_TRUE(e.ok()) << e.reason;
  EXPECT_EQ(e.num_points, clean + 4);
  EXPECT_EQ(e.num_dropped, 4u);
  EXPECT_LT(std::hypot(e.pose.x - 15.0, e.pose.y - 5.0), 0.1);

  const PoseEstimate all_bad = est.Estimate(FromPoints({{nan, 0, 0}, {inf, 0, 0}, {0, nan, 0}, {0, 0, nan}}), rng);
  EXPECT_EQ(all_bad.status, Status::kTooFewPoints);
  EXPECT_EQ(all_bad.num_dropped, 4u);
  EXPECT_NE(all_bad.reason.find("4 dropped"), std::string::npos) << all_bad.reason;
}

TEST(LfmEstimator, CollinearAndCoincidentPointsGiveAFinitePose) {
  const LikelihoodFieldEstimator est(EstimatorParams{});
  Rng rng(3);
  Cluster line, same;
  for (int i = 0; i < 40; ++i) line.points.emplace_back(10.0f + 0.1f * i, 5.0f, 0.0f);  // a 4 m wall, y = 5
  for (int i = 0; i < 40; ++i) same.points.emplace_back(8.0f, -3.0f, 0.5f);
  const PoseEstimate a = est.Estimate(line, rng);
  ASSERT_TRUE(a.ok()) << a.reason;
  EXPECT_TRUE(std::isfinite(a.pose.x) && std::isfinite(a.pose.y) && std::isfinite(a.pose.yaw));
  // The only face seen is the wall: the box's long side lies on it, the box behind it.
  EXPECT_LT(OrientationError(a.pose.yaw, 0.0), 2 * kDeg);
  EXPECT_NEAR(a.pose.y, 5.0 + 0.9, 0.1);
  const PoseEstimate b = est.Estimate(same, rng);
  ASSERT_TRUE(b.ok()) << b.reason;
  EXPECT_TRUE(std::isfinite(b.pose.x) && std::isfinite(b.pose.y) && std::isfinite(b.pose.yaw));
  EXPECT_LT(std::hypot(b.pose.x - 8.0, b.pose.y + 3.0), 2.6);  // the box holds the point
}

TEST(LfmEstimator, AMillionPointsAreBoundedByTheVoxelGrid) {
  const LikelihoodFieldEstimator est(EstimatorParams{});
  BoxTarget t;
  t.pose = {9.0, 2.0, -0.4};
  Rng rng(4);
  const Cluster base = SyntheticCluster(t, SyntheticScanParams{}, rng);
  Cluster big;
  while (big.points.size() < 1000000) {
    for (const Eigen::Vector3f& p : base.points) big.points.push_back(p + Eigen::Vector3f::Constant(0.001f * (big.points.size() % 7)));
  }
  const PoseEstimate e = est.Estimate(big, rng);
  ASSERT_TRUE(e.ok()) << e.reason;
  EXPECT_GE(e.num_points, 1000000u);
  EXPECT_LT(e.num_used, 2000u);  // what the search scores is the voxel grid, not the raw points
  EXPECT_LT(std::hypot(e.pose.x - 9.0, e.pose.y - 2.0), 0.1);
}

TEST(LfmEstimator, InvalidParametersNameTheField) {
  EstimatorParams p;
  p.search.iterations = 0;
  try {
    LikelihoodFieldEstimator est(p);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "ScalingSeriesParams::iterations must be in [1, 64] (got 0)");
  }
  p = {};
  p.model.c_outside = 0.5;
  std::string error;
  EXPECT_EQ(CreateEstimator("lfm", p, &error), nullptr);
  EXPECT_EQ(error, "LikelihoodFieldParams::c_outside must be < 0 (got 0.5)");
  EXPECT_EQ(CreateEstimator("nope", EstimatorParams{}, &error), nullptr);
  EXPECT_EQ(error, "unknown method 'nope' (known: lfm lfm-sized lfm-given-size petrovskaya lshape lshape-corrected minarea pca)");
}

TEST(LfmEstimator, MinAreaRectYawFollowsTheLongerSide) {
  PointsXY pts;
  const double yaw = 30 * kDeg;
  for (double u : {-2.0, 2.0}) {
    for (double v : {-0.5, 0.5}) {
      pts.x.push_back(static_cast<float>(3 + u * std::cos(yaw) - v * std::sin(yaw)));
      pts.y.push_back(static_cast<float>(1 + u * std::sin(yaw) + v * std::cos(yaw)));
    }
  }
  Pose2 pose;
  double long_side = 0, short_side = 0;
  ASSERT_TRUE(MinAreaRectPose(pts, &pose, &long_side, &short_side));
  EXPECT_NEAR(pose.x, 3.0, 1e-4);
  EXPECT_NEAR(pose.y, 1.0, 1e-4);
  EXPECT_NEAR(OrientationError(pose.yaw, yaw), 0.0, 1e-4);
  EXPECT_NEAR(long_side, 4.0, 1e-4);
  EXPECT_NEAR(short_side, 1.0, 1e-4);
  EXPECT_FALSE(MinAreaRectPose(PointsXY{}, &pose, nullptr, nullptr));
}

}  // namespace
}  // namespace velopose::estimator
