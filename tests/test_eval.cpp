// velopose::eval: the metrics against hand-computed values, the segmentation on a synthetic scan
// (ground plane, two cars, one split in two), and the evaluator's determinism across threads.
#include <cmath>
#include <map>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "support/synthetic_cluster.h"
#include "velopose/eval/evaluator.h"
#include "velopose/eval/exec_estimator.h"
#include "velopose/eval/metrics.h"
#include "velopose/eval/report.h"
#include "velopose/eval/segmentation.h"

namespace velopose::eval {
namespace {

constexpr double kDeg = M_PI / 180.0;

EstimateRecord Record(const std::string& method, double range, bool occluded, const std::string& type, double dx,
                      double dyaw, estimator::Status status = estimator::Status::kOk) {
  EstimateRecord r;
  r.method = method;
  r.range = range;
  r.xy_occluded = occluded;
  r.type = type;
  r.truth = {10, 0, 0.2};
  r.estimate.status = status;
  r.estimate.pose = {10 + dx, 0, 0.2 + dyaw};
  r.estimate.seconds = 0.001;
  ScoreRecord(&r);
  return r;
}

TEST(Metrics, MatchHandComputedValues) {
  std::vector<EstimateRecord> rs = {
      Record("lfm", 5, false, "car", 0.1, 1 * kDeg),  Record("lfm", 15, false, "car", 0.3, 3 * kDeg),
      Record("lfm", 25, true, "van", 0.2, 8 * kDeg),  Record("lfm", 50, true, "van", 0, 0, estimator::Status::kNotVisible),
      Record("lfm", 12, false, "car", 0.6, -179 * kDeg),  // orientation error modulo pi: 1 degree
  };
  const auto s = Summarize(rs);
  const MetricSet& m = s.at("lfm").overall;
  EXPECT_EQ(m.count, 5u);
  EXPECT_EQ(m.ok, 4u);
  EXPECT_EQ(m.failures, 1u);
  EXPECT_EQ(m.not_visible, 1u);
  EXPECT_NEAR(m.position_error_mean, (0.1 + 0.3 + 0.2 + 0.6) / 4, 1e-9);
  const double mean = 0.3;
  EXPECT_NEAR(m.position_error_var,
              ((0.1 - mean) * (0.1 - mean) + 0 + (0.2 - mean) * (0.2 - mean) + (0.6 - mean) * (0.6 - mean)) / 4, 1e-9);
  EXPECT_NEAR(m.orientation_error_mean, (1 + 3 + 8 + 1) * kDeg / 4, 1e-9);
  EXPECT_NEAR(m.orientation_under_5deg, 3.0 / 4, 1e-12);
  EXPECT_NEAR(m.within_0p5m_10deg, 3.0 / 5, 1e-12);  // failures count against it
  EXPECT_NEAR(m.time_median_ms, 1.0, 1e-9);
  // Buckets.
  EXPECT_EQ(s.at("lfm").by_range.at("0-10").count, 1u);
  EXPECT_EQ(s.at("lfm").by_range.at("10-20").count, 2u);
  EXPECT_EQ(s.at("lfm").by_range.at("20-40").count, 1u);
  EXPECT_EQ(s.at("lfm").by_range.at("40+").failures, 1u);
  EXPECT_EQ(s.at("lfm").by_occlusion.at("xy_occluded").count, 2u);
  EXPECT_EQ(s.at("lfm").by_type.at("van").ok, 1u);
  EXPECT_NEAR(s.at("lfm").by_type.at("car").position_error_mean, (0.1 + 0.3 + 0.6) / 3, 1e-9);
  // The JSON carries the issue's keys.
  const nlohmann::json j = SummaryJson(s, {{"seed", 1}});
  for (const char* k : {"position_error_mean", "position_error_var", "orientation_error_mean", "orientation_error_var",
                        "orientation_under_5deg", "failures", "count", "by_range", "by_occlusion", "by_type"}) {
    EXPECT_TRUE(j["methods"]["lfm"].contains(k)) << k;
  }
  EXPECT_TRUE(j["methods"]["lfm"]["by_occlusion"].contains("visible"));
}

// The orientation errors told apart: near 0 (< 10 degrees), near 90 (> 80: an axis swap), the
// rest; and, for estimates with a heading, near 0, 90, 180 of the heading error modulo 2 pi.
TEST(Metrics, OrientationErrorsAreToldApart) {
  std::vector<EstimateRecord> rs = {
      Record("box", 5, false, "car", 0, 2 * kDeg),     Record("box", 5, false, "car", 0, 9.9 * kDeg),
      Record("box", 5, false, "car", 0, 88 * kDeg),    Record("box", 5, false, "car", 0, -85 * kDeg),
      Record("box", 5, false, "car", 0, 30 * kDeg),    Record("box", 5, false, "car", 0, 178 * kDeg),  // 2 deg mod pi
      Record("box", 5, false, "car", 0, 0, estimator::Status::kError),
  };
  MetricSet m = Summarize(rs).at("box").overall;
  EXPECT_NEAR(m.orientation_near_0, 3.0 / 6, 1e-12);
  EXPECT_NEAR(m.orientation_near_90, 2.0 / 6, 1e-12);
  EXPECT_NEAR(m.orientation_other, 1.0 / 6, 1e-12);
  EXPECT_EQ(m.with_heading, 0u);
  EXPECT_TRUE(std::isnan(m.heading_near_180));
  nlohmann::json j = ToJson(m);
  EXPECT_NEAR(j["orientation_split"]["near_90"].get<double>(), 2.0 / 6, 1e-12);
  EXPECT_TRUE(j["heading_split"]["near_180"].is_null());
  // With headings: 178 degrees is a box turned end for end, 92 an axis swap, 2 and -3 near 0.
  std::vector<EstimateRecord> hs;
  for (double dyaw : {2.0, -3.0, 92.0, 178.0, -175.0, 45.0}) {
    EstimateRecord r = Record("tracker", 5, false, "car", 0, 0);
    r.estimate.has_heading = true;
    r.estimate.pose.yaw = estimator::WrapPi(r.truth.yaw + dyaw * kDeg);
    ScoreRecord(&r);
    hs.push_back(r);
  }
  m = Summarize(hs).at("tracker").overall;
  EXPECT_EQ(m.with_heading, 6u);
  EXPECT_NEAR(m.heading_near_0, 2.0 / 6, 1e-12);
  EXPECT_NEAR(m.heading_near_90, 1.0 / 6, 1e-12);
  EXPECT_NEAR(m.heading_near_180, 2.0 / 6, 1e-12);
  EXPECT_NEAR(m.heading_other, 1.0 / 6, 1e-12);
  EXPECT_NEAR(m.orientation_near_0, 4.0 / 6, 1e-12);  // modulo pi the 178 and -175 are near 0
  // The record round-trips its heading flag (evaluate --resume).
  const EstimateRecord back = RecordFromJson(RecordToJson(hs[3]));
  EXPECT_TRUE(back.estimate.has_heading);
  EXPECT_NEAR(back.heading_error, 178 * kDeg, 1e-9);
}

// An exec: answer may say its yaw is a heading: kept in (-pi, pi] rather than wrapped modulo pi.
TEST(ExecAnswer, AHeadingIsKeptWhole) {
  estimator::PoseEstimate e;
  ASSERT_TRUE(ParseExecAnswer(R"({"status": "ok", "x": 1, "y": 2, "yaw": 3.0, "heading": true})", &e));
  EXPECT_TRUE(e.has_heading);
  EXPECT_DOUBLE_EQ(e.pose.yaw, 3.0);
  ASSERT_TRUE(ParseExecAnswer(R"({"status": "ok", "x": 1, "y": 2, "yaw": 3.0})", &e));
  EXPECT_FALSE(e.has_heading);
  EXPECT_NEAR(e.pose.yaw, 3.0 - M_PI, 1e-12);
  EXPECT_FALSE(ParseExecAnswer(R"({"status": "ok", "x": 1, "y": 2, "yaw": 3.0, "heading": 1})", &e));
  EXPECT_NE(e.reason.find("\"heading\" must be true or false"), std::string::npos) << e.reason;
}

// A flat ground 1.73 m below the sensor, sampled on rings, and two boxes' points.
sim::Scan SyntheticScan(bool split_second) {
  sim::Scan scan;
  scan.truth.sensor_pose_world.z = 1.73;
  for (int ring = 0; ring < 20; ++ring) {
    const double r = 4.0 + ring * 1.5;
    for (int a = 0; a < 720; ++a) {
      const double t = a * M_PI / 360;
      scan.points.push_back({static_cast<float>(r * std::cos(t)), static_cast<float>(r * std::sin(t)), -1.73f, 0, 0, 0, 0});
    }
  }
  estimator::Rng rng(4);
  auto add = [&](std::uint32_t id, const estimator::Pose2& pose, double gap) {
    synthetic::BoxTarget t;
    t.pose = pose;
    synthetic::SyntheticScanParams sp;
    sp.min_z = 0.3;
    const estimator::Cluster c = synthetic::SyntheticCluster(t, sp, rng);
    for (const Eigen::Vector3f& p : c.points) {
      // A gap across the middle of the box splits it (a mirror or a pillar in the way).
      const double u = std::cos(pose.yaw) * (p.x() - pose.x) + std::sin(pose.yaw) * (p.y() - pose.y);
      if (std::abs(u) < gap) continue;
      scan.points.push_back({p.x(), p.y(), p.z(), 0, 0, 0, id});
    }
    sim::ObjectTruth o;
    o.id = id;
    o.type = "car";
    o.pose = {pose.x, pose.y, pose.yaw};
    o.length = 4.8;
    o.width = 1.8;
    o.range = std::hypot(pose.x, pose.y);
    scan.truth.objects.push_back(o);
  };
  add(1, {10, 3, 0.0}, 0.0);
  add(2, {14, -6, 0.5}, split_second ? 0.4 : 0.0);
  return scan;
}

TEST(Segmentation, GroundPlaneAndClustersFromASyntheticScan) {
  const sim::Scan scan = SyntheticScan(true);
  estimator::Rng rng(1);
  const GroundPlane plane = FitGround(scan.points, GroundFilterParams{}, rng);
  ASSERT_TRUE(plane.found);
  EXPECT_NEAR(plane.c, -1.73, 0.01);
  EXPECT_NEAR(plane.a, 0, 1e-3);
  EXPECT_NEAR(plane.b, 0, 1e-3);
  SegmentationParams p;
  p.mode = Segmentation::kClusters;
  estimator::Rng rng2(1);
  const SegmentationResult r = Segment(scan, p, rng2);
  EXPECT_EQ(r.num_clusters, 3);  // car 1, and car 2 in two halves
  ASSERT_EQ(r.vehicles.size(), 2u);
  EXPECT_EQ(r.vehicles.at(1).num_segments, 1);
  EXPECT_EQ(r.vehicles.at(2).num_segments, 2);  // over-segmented, merged: one estimate
  std::size_t labelled2 = 0;
  for (const sim::ScanPoint& q : scan.points) labelled2 += q.label == 2;
  EXPECT_EQ(r.vehicles.at(2).points.size(), labelled2);
  // The oracle gives the same points per vehicle here, and no ground in the obstacles.
  p.mode = Segmentation::kOracle;
  const SegmentationResult o = Segment(scan, p, rng2);
  EXPECT_EQ(o.vehicles.at(2).points.size(), labelled2);
  for (const Eigen::Vector3f& q : o.obstacles) EXPECT_GT(q.z(), -1.6f);
}

TEST(Segmentation, ClustersFurtherApartThanTheToleranceStayApart) {
  std::vector<sim::ScanPoint> pts;
  for (int i = 0; i < 10; ++i) pts.push_back({10.0f + 0.1f * i, 0, 0, 0, 0, 0, 1});
  for (int i = 0; i < 10; ++i) pts.push_back({11.5f + 0.1f * i, 0, 0, 0, 0, 0, 2});  // 0.6 m gap
  const std::vector<bool> ground(pts.size(), false);
  int n = 0;
  ClusteringParams cp;
  cp.tolerance = 0.5;
  const std::vector<int> c = EuclideanClusters(pts, ground, GroundPlane{}, cp, &n);
  EXPECT_EQ(n, 2);
  EXPECT_EQ(c[0], c[9]);
  EXPECT_NE(c[9], c[10]);
  cp.tolerance = 0.7;
  EuclideanClusters(pts, ground, GroundPlane{}, cp, &n);
  EXPECT_EQ(n, 1);
}

TEST(Evaluator, SameRecordsOnOneAndTwoThreads) {
  const sim::Scan scan = SyntheticScan(false);
  auto run = [&](int threads) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    Evaluator e{EvaluatorParams{}};
    e.AddScan(scan, SegmentationParams{}, 7, 3);
    return e.records();
  };
  const std::vector<EstimateRecord> a = run(1), b = run(2);
  ASSERT_EQ(a.size(), 2u * EvaluatorParams{}.methods.size());
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].method, b[i].method);
    EXPECT_EQ(a[i].object_id, b[i].object_id);
    EXPECT_EQ(a[i].estimate.pose.x, b[i].estimate.pose.x) << a[i].method;
    EXPECT_EQ(a[i].estimate.pose.yaw, b[i].estimate.pose.yaw) << a[i].method;
  }
  // And the paper's method gets both cars right.
  for (const EstimateRecord& r : a) {
    if (r.method != "lfm") continue;
    EXPECT_LT(r.position_error, 0.1) << r.object_id;
    EXPECT_LT(r.orientation_error, 2 * kDeg) << r.object_id;
  }
}

TEST(Evaluator, TooFewPointsAreNotEstimatedAndBadParamsNameTheField) {
  EvaluatorParams p;
  p.min_points = 100000;
  Evaluator e{p};
  e.AddScan(SyntheticScan(false), SegmentationParams{}, 1, 0);
  EXPECT_TRUE(e.records().empty());
  p.methods = {"lfm", "lfm"};
  EXPECT_THROW(Evaluator{p}, std::invalid_argument);
  p.methods = {"nope"};
  try {
    Evaluator bad{p};
    FAIL();
  } catch (const std::invalid_argument& ex) {
    EXPECT_NE(std::string(ex.what()).find("nope"), std::string::npos) << ex.what();
  }
}

}  // namespace
}  // namespace velopose::eval
