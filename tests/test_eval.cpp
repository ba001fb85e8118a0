// velopose::eval: the metrics against hand-computed values, the segmentation on a synthetic scan
// (ground plane, two cars, one split in two), and the evaluator's determinism across threads.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <algorithm>
#include <cstdint>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "support/synthetic_cluster.h"
#include "velopose/estimator/point_preparation.h"
#include "velopose/eval/baseline.h"
#include "velopose/eval/evaluator.h"
#include "velopose/eval/kitti_scan.h"
#include "velopose/eval/exec_estimator.h"
#include "velopose/eval/metrics.h"
#include "velopose/eval/report.h"
#include "velopose/eval/segmentation.h"
#include "velopose/estimator/pose_estimator.h"
#include "velopose/io/point_cloud.h"
#include "velopose/style/method_style.h"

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

std::string PlotsScript(const std::vector<EstimateRecord>& records, const std::vector<std::string>& methods,
                        const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / ("velopose_plots_" + name);
  std::filesystem::remove_all(dir);
  std::string why;
  WritePlots(dir.string(), records, methods, &why);  // the script is written with or without gnuplot
  std::ifstream in(dir / "plots.gp");
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

TEST(Plots, EachMethodInItsOwnColourTitledAsWritten) {
  const std::vector<std::string> methods{"lfm", "lfm-sized", "lfm-given-size", "minarea", "exec:./my_est.py", "it's"};
  std::vector<EstimateRecord> rs;
  for (const std::string& m : methods) rs.push_back(Record(m, 5 + rs.size(), false, "car", 0.1, 1 * kDeg));
  const std::string gp = PlotsScript(rs, methods, "colours");
  EXPECT_NE(gp.find("set terminal pngcairo size 1200,800 font 'DejaVu Sans,11' noenhanced\n"), std::string::npos) << gp;
  for (const std::string& m : methods) {
    const std::string title = m == "it's" ? "'it''s'" : "'" + m + "'";
    EXPECT_NE(gp.find("'" + MethodFileName(m) + ".dat' using 1:2 with points pt 7 ps 0.4 lc rgb '" +
                      style::Hex(style::MethodColour(m)) + "' title " + title),
              std::string::npos)
        << m << "\n" << gp;
  }
  EXPECT_NE(style::MethodColour("lfm-sized"), style::MethodColour("lfm-given-size"));
}

TEST(Plots, TheRangeAxisSpansAtLeastAMetre) {
  // One car at a fixed distance: the axis is whole metres around it, not its 0.4 mm of spread.
  const std::string one = PlotsScript({Record("lfm", 4.9968, false, "car", 0.1, 0), Record("lfm", 4.9972, false, "car", 0.1, 0)},
                                      {"lfm"}, "one_range");
  EXPECT_NE(one.find("set xrange [4:6]\nset xlabel 'range (m)'"), std::string::npos) << one;
  // Cars over 25 m: gnuplot's own axis.
  const std::string many = PlotsScript({Record("lfm", 5, false, "car", 0.1, 0), Record("lfm", 30, false, "car", 0.1, 0)},
                                       {"lfm"}, "many_ranges");
  EXPECT_EQ(many.find("set xrange"), std::string::npos) << many;
  EXPECT_NE(many.find("set autoscale x\nset xlabel 'range (m)'"), std::string::npos) << many;
}

TEST(MethodStyle, EveryBuiltInMethodHasAColourOfItsOwn) {
  std::set<std::string> named, colours;
  for (const style::MethodStyle& s : style::BuiltInMethodStyles()) {
    named.insert(s.method);
    EXPECT_TRUE(colours.insert(style::Hex(s.colour)).second) << s.method << " shares " << style::Hex(s.colour);
  }
  EXPECT_TRUE(colours.insert(style::Hex(style::MethodColour("exec:x"))).second) << "exec: shares a built-in's colour";
  for (const std::string& m : estimator::EstimatorNames()) EXPECT_TRUE(named.count(m)) << m << " has no colour";
  EXPECT_EQ(style::MethodRank("lfm"), 0);
  EXPECT_EQ(style::MethodRank("anything else"), static_cast<int>(style::BuiltInMethodStyles().size()));
  EXPECT_EQ(style::Hex({230, 30, 6}), "#e61e06");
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

// The size errors: over the ok estimates that have a size, estimate minus truth, mean absolute
// and mean; null for a method without sizes.
TEST(Metrics, SizeErrorsMatchHandComputedValues) {
  auto sized = [](double length, double width, estimator::Status status = estimator::Status::kOk) {
    EstimateRecord r = Record("lfm-sized", 10, false, "car", 0.1, 0, status);
    r.true_length = 4.5;
    r.true_width = 1.8;
    r.estimate.has_size = true;
    r.estimate.length = length;
    r.estimate.width = width;
    return r;
  };
  std::vector<EstimateRecord> rs = {sized(4.8, 1.8), sized(4.0, 1.7), sized(5.5, 2.0),
                                    sized(9.0, 9.0, estimator::Status::kTooFewPoints),
                                    Record("lfm", 10, false, "car", 0.1, 0)};
  const auto s = Summarize(rs);
  const MetricSet& m = s.at("lfm-sized").overall;
  EXPECT_EQ(m.with_size, 3u);  // the failure's size is not counted
  EXPECT_NEAR(m.length_error_mean, (0.3 + 0.5 + 1.0) / 3, 1e-12);
  EXPECT_NEAR(m.length_bias, (0.3 - 0.5 + 1.0) / 3, 1e-12);
  EXPECT_NEAR(m.width_error_mean, (0.0 + 0.1 + 0.2) / 3, 1e-12);
  EXPECT_NEAR(m.width_bias, (0.0 - 0.1 + 0.2) / 3, 1e-12);
  EXPECT_EQ(s.at("lfm").overall.with_size, 0u);
  EXPECT_TRUE(std::isnan(s.at("lfm").overall.length_error_mean));
  const nlohmann::json j = SummaryJson(s, {});
  EXPECT_NEAR(j["methods"]["lfm-sized"]["size"]["length_bias"].get<double>(), 0.8 / 3, 1e-12);
  EXPECT_TRUE(j["methods"]["lfm"]["size"]["width_error_mean"].is_null());
  const std::string table = SizeTable(s, {"lfm", "lfm-sized"});
  EXPECT_NE(table.find("| lfm-sized | all | 3 | 0.600 | 0.267 | 0.100 | 0.033 |"), std::string::npos) << table;
  EXPECT_EQ(table.find("| lfm |"), std::string::npos) << table;
}

// A KITTI scan's rings from its order: each laser's points in increasing azimuth, top laser first.
TEST(KittiRings, RecoverTheLasersFromTheFilesOrder) {
  std::vector<Eigen::Vector3f> xyz;
  std::vector<std::uint16_t> expected;
  for (int laser = 0; laser < 64; ++laser) {
    const double elevation = (2.0 - 26.8 * laser / 63.0) * kDeg;
    for (int k = 0; k < 50; ++k) {
      const double a = -M_PI + (k + 0.5) * 2 * M_PI / 50;
      xyz.emplace_back(20 * std::cos(a), 20 * std::sin(a), 20 * std::tan(elevation));
      expected.push_back(static_cast<std::uint16_t>(63 - laser));  // the lowest laser is ring 0
    }
    if (laser == 10) {
      xyz.emplace_back(0.0f, 0.0f, 0.0f);  // a dropped return (KITTI writes none, others write zeros)
      expected.push_back(63 - laser);
    }
  }
  EXPECT_EQ(KittiRings(xyz), expected);
  // Points in no laser order, or too few lasers: no rings.
  std::vector<Eigen::Vector3f> by_azimuth = xyz;  // every laser's points interleaved: one sweep
  std::stable_sort(by_azimuth.begin(), by_azimuth.end(), [](const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
    return std::atan2(a.y(), a.x()) < std::atan2(b.y(), b.x());
  });
  EXPECT_TRUE(KittiRings(by_azimuth).empty());
  EXPECT_TRUE(KittiRings({xyz.begin(), xyz.begin() + 500}).empty());
  // A real scan (65 sweeps: it starts and ends ahead of the car): elevations rise with the ring.
  const std::filesystem::path scan = std::filesystem::path(VELOPOSE_SOURCE_DIR) /
                                     "../shared/data/kitti-tracking/training/velodyne/0000/000120.bin";
  if (!std::filesystem::exists(scan)) GTEST_SKIP() << scan << " is absent";
  const io::PointCloud cloud = io::ReadKittiBin(scan.string());
  const std::vector<std::uint16_t> rings = KittiRings(cloud.xyz);
  ASSERT_EQ(rings.size(), cloud.xyz.size());
  std::map<int, std::vector<double>> ground;  // tan(elevation) of the returns 5-30 m away, per ring
  for (std::size_t i = 0; i < rings.size(); ++i) {
    const Eigen::Vector3f& p = cloud.xyz[i];
    const double r = std::hypot(p.x(), p.y());
    if (r > 5 && r < 30) ground[rings[i]].push_back(p.z() / r);
  }
  double last = -1e9;
  int rising = 0;
  for (auto& [ring, t] : ground) {
    std::nth_element(t.begin(), t.begin() + t.size() / 2, t.end());
    rising += t[t.size() / 2] > last;
    last = t[t.size() / 2];
  }
  EXPECT_GE(ground.size(), 60u);
  EXPECT_GE(rising, static_cast<int>(ground.size()) - 3);
}

// The orientation errors told apart: near 0 (< 10 degrees), near 90 (> 80: an axis swap), the
// rest; and, for estimates with a heading, near 0, 90, 180 of the heading error modulo 2 pi.
// CLEAR MOT, frames to a good estimate and re-acquisition, counted by hand on three vehicles'
// histories (frame: track id, "-" missed, "x" a poor estimate; gaps are frames not asked for):
//   vehicle 1: 0:5 1:5 2:5 3:- 4:- 5:5 6:5            2 misses, 1 fragmentation, good at once
//   vehicle 2: 0:x6 1:6 (hidden 2-8) 9:6               good after 1 frame, picked up by its track
//   vehicle 3: 0:x7 (hidden 1-6) 7:x8 8:x8             never good, picked up by another track
TEST(Metrics, TrackingFiguresMatchHandCountedHistories) {
  std::vector<EstimateRecord> rs;
  auto add = [&](std::uint32_t id, int frame, std::uint64_t track, bool ok, double dx) {
    EstimateRecord r = Record("track:lfm", 10, false, "car", dx, 0, ok ? estimator::Status::kOk : estimator::Status::kError);
    r.object_id = id;
    r.frame = frame;
    r.track_id = ok ? track : 0;
    rs.push_back(r);
  };
  for (int f : {0, 1, 2, 5, 6}) add(1, f, 5, true, 0.1);
  for (int f : {3, 4}) add(1, f, 5, false, 0);
  add(2, 0, 6, true, 0.9);
  add(2, 1, 6, true, 0.1);
  add(2, 9, 6, true, 0.1);
  add(3, 0, 7, true, 0.9);
  add(3, 7, 8, true, 0.9);
  add(3, 8, 8, true, 0.9);
  const MethodSummary s = Summarize(rs).at("track:lfm");
  EXPECT_EQ(s.overall.count, 13u);
  EXPECT_EQ(s.misses, 2u);
  EXPECT_EQ(s.id_switches, 1u);  // vehicle 3: track 7, then 8
  EXPECT_DOUBLE_EQ(s.mota, 1.0 - 3.0 / 13.0);
  EXPECT_DOUBLE_EQ(s.motp, s.overall.position_error_mean);
  EXPECT_EQ(s.fragmentations, 1u);
  EXPECT_EQ(s.vehicles, 3u);
  EXPECT_EQ(s.never_good, 1u);
  EXPECT_DOUBLE_EQ(s.frames_to_good_mean, 0.5);  // 0 and 1
  EXPECT_EQ(s.hidden_gaps, 2u);
  EXPECT_EQ(s.reacquired_same_track, 1u);
  EXPECT_DOUBLE_EQ(s.reacquired_share, 0.5);
  // A per-frame method has no track to pick a vehicle up again.
  for (EstimateRecord& r : rs) r.track_id = 0;
  EXPECT_EQ(Summarize(rs).at("track:lfm").reacquired_same_track, 0u);
}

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
  // ... and a tracker's velocity, its track and the checks that ran.
  EstimateRecord v = hs[0];
  v.estimate.has_velocity = true;
  v.estimate.vx = 3.5;
  v.estimate.vy = -1.0;
  v.true_vx = 4.0;
  v.track_id = 17;
  v.estimate.checks = estimator::kFlipCheck | estimator::kRayAboveHeight;
  ScoreRecord(&v);
  const EstimateRecord v2 = RecordFromJson(RecordToJson(v));
  EXPECT_EQ(v2.estimate.checks, v.estimate.checks);
  EXPECT_EQ(v2.track_id, 17u);
  EXPECT_EQ(v2.estimate.vy, -1.0);
  EXPECT_NEAR(v2.velocity_error, std::hypot(0.5, 1.0), 1e-12);
  nlohmann::json bad = RecordToJson(v);
  bad["checks"] = {"flip", "no_such_check"};
  EXPECT_THROW(RecordFromJson(bad), std::runtime_error);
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

namespace velopose::eval {
namespace {

// Every estimate of a method failed: its errors are the metrics of an empty set, null in JSON
// and "-" in the table, never a perfect 0.
TEST(Metrics, AMethodWhoseEveryEstimateFailedHasNullErrors) {
  std::vector<EstimateRecord> rs = {Record("exec:x", 5, false, "car", 0, 0, estimator::Status::kError),
                                    Record("exec:x", 15, false, "car", 0, 0, estimator::Status::kError),
                                    Record("lfm", 5, false, "car", 0.1, 1 * kDeg)};
  const auto s = Summarize(rs);
  const MetricSet& m = s.at("exec:x").overall;
  EXPECT_EQ(m.count, 2u);
  EXPECT_EQ(m.ok, 0u);
  for (double v : {m.position_error_mean, m.position_error_var, m.position_error_median, m.position_error_p95,
                   m.orientation_error_mean, m.orientation_error_var, m.orientation_error_median,
                   m.orientation_error_p95, m.orientation_under_5deg}) {
    EXPECT_TRUE(std::isnan(v)) << v;
  }
  EXPECT_EQ(m.within_0p5m_10deg, 0.0);  // a share of the estimates asked for: none was within
  const nlohmann::json j = SummaryJson(s, {{"seed", 1}});
  EXPECT_TRUE(j["methods"]["exec:x"]["position_error_mean"].is_null()) << j["methods"]["exec:x"].dump();
  EXPECT_TRUE(j["methods"]["exec:x"]["orientation_under_5deg"].is_null());
  EXPECT_NEAR(j["methods"]["lfm"]["position_error_mean"].get<double>(), 0.1, 1e-9);
  const std::string table = TableMarkdown(s, {"lfm", "exec:x"});
  const std::string row = table.substr(table.find("| exec:x"));
  EXPECT_EQ(row.find("0.0000"), std::string::npos) << table;
  EXPECT_NE(row.find(" - "), std::string::npos) << table;
}

nlohmann::json Bucket(double count, double failures, double pos_mean, double under5) {
  nlohmann::json b = {{"count", count},
                      {"failures", failures},
                      {"position_error_mean", pos_mean},
                      {"position_error_p95", pos_mean * 2},
                      {"orientation_error_mean", 0.01},
                      {"orientation_error_p95", 0.02},
                      {"orientation_under_5deg", under5},
                      {"within_0p5m_10deg", 0.9},
                      {"time_median_ms", 2.0},
                      {"time_p95_ms", 4.0}};
  if (!std::isfinite(pos_mean)) b["position_error_mean"] = b["position_error_p95"] = nullptr;
  if (!std::isfinite(under5)) b["orientation_under_5deg"] = nullptr;
  return b;
}

nlohmann::json Summary(const std::map<std::string, nlohmann::json>& methods) {
  nlohmann::json s = {{"methods", nlohmann::json::object()}};
  for (const auto& [name, b] : methods) {
    nlohmann::json m = b;
    m["by_range"] = {{"0-10", b}};
    s["methods"][name] = m;
  }
  return s;
}

const ComparisonRow* Row(const Comparison& c, const std::string& method, const std::string& bucket,
                         const std::string& metric) {
  for (const ComparisonRow& r : c.rows) {
    if (r.method == method && r.bucket == bucket && r.metric == metric) return &r;
  }
  return nullptr;
}

TEST(CompareSummaries, SameBetterWorseWithinToleranceAndBeyond) {
  const nlohmann::json base = Summary({{"lfm", Bucket(100, 5, 0.10, 0.95)}});
  Comparison c = CompareSummaries(base, base, DefaultTolerances());
  EXPECT_EQ(c.regressions, 0);
  ASSERT_NE(Row(c, "lfm", "overall", "position_error_mean"), nullptr);
  EXPECT_EQ(Row(c, "lfm", "overall", "position_error_mean")->verdict, "same");
  EXPECT_NE(Row(c, "lfm", "by_range/0-10", "position_error_mean"), nullptr);
  // 0.005 m worse: within the default 0.01 m; 0.05 m worse: beyond it, in both buckets.
  c = CompareSummaries(base, Summary({{"lfm", Bucket(100, 5, 0.105, 0.95)}}), DefaultTolerances());
  EXPECT_EQ(c.regressions, 0);
  EXPECT_EQ(Row(c, "lfm", "overall", "position_error_mean")->verdict, "worse (within tolerance)");
  c = CompareSummaries(base, Summary({{"lfm", Bucket(100, 5, 0.15, 0.97)}}), DefaultTolerances());
  EXPECT_EQ(Row(c, "lfm", "overall", "position_error_mean")->verdict, "WORSE");
  EXPECT_NEAR(Row(c, "lfm", "overall", "position_error_mean")->delta, 0.05, 1e-12);
  EXPECT_EQ(Row(c, "lfm", "overall", "orientation_under_5deg")->verdict, "better");  // higher is better
  EXPECT_EQ(c.regressions, 4);  // mean and p95, overall and by range
  // A different count is another run; more failures is a worse failure rate.
  c = CompareSummaries(base, Summary({{"lfm", Bucket(101, 5, 0.10, 0.95)}}), DefaultTolerances());
  EXPECT_TRUE(Row(c, "lfm", "overall", "count")->fails);
  c = CompareSummaries(base, Summary({{"lfm", Bucket(100, 10, 0.10, 0.95)}}), DefaultTolerances());
  EXPECT_EQ(Row(c, "lfm", "overall", "failure_rate")->verdict, "WORSE");
  // Times are reported, not gated.
  nlohmann::json slow = Summary({{"lfm", Bucket(100, 5, 0.10, 0.95)}});
  slow["methods"]["lfm"]["time_median_ms"] = 200.0;
  c = CompareSummaries(base, slow, DefaultTolerances());
  EXPECT_EQ(c.regressions, 0);
  EXPECT_EQ(Row(c, "lfm", "overall", "time_median_ms")->verdict, "worse (within tolerance)");
}

TEST(CompareSummaries, AMetricThatBecameNullIsARegression) {
  const nlohmann::json base = Summary({{"exec:x", Bucket(100, 5, 0.10, 0.95)}});
  const nlohmann::json now = Summary({{"exec:x", Bucket(100, 100, std::nan(""), std::nan(""))}});
  const Comparison c = CompareSummaries(base, now, DefaultTolerances());
  const ComparisonRow* r = Row(c, "exec:x", "overall", "position_error_mean");
  ASSERT_NE(r, nullptr);
  EXPECT_TRUE(r->fails);
  EXPECT_EQ(r->verdict, "null (no ok estimate)");
  EXPECT_TRUE(Row(c, "exec:x", "overall", "orientation_under_5deg")->fails);
  EXPECT_TRUE(Row(c, "exec:x", "overall", "failure_rate")->fails);
  EXPECT_TRUE(ToJson(c)["rows"][0].contains("current"));
  EXPECT_FALSE(ToJson(c)["passed"].get<bool>());
  // A metric null in the baseline and a number now is no regression.
  EXPECT_EQ(Row(CompareSummaries(now, now, DefaultTolerances()), "exec:x", "overall", "position_error_mean"), nullptr);
}

TEST(CompareSummaries, AMethodGoneIsARegressionANewOneIsNot) {
  const nlohmann::json base = Summary({{"lfm", Bucket(100, 5, 0.10, 0.95)}, {"lshape", Bucket(100, 5, 0.2, 0.9)}});
  const Comparison c = CompareSummaries(base, Summary({{"lfm", Bucket(100, 5, 0.10, 0.95)}, {"pca", Bucket(1, 0, 1, 1)}}),
                                        DefaultTolerances());
  EXPECT_EQ(c.regressions, 1);
  EXPECT_EQ(Row(c, "lshape", "overall", "(method)")->verdict, "missing");
  EXPECT_EQ(Row(c, "pca", "overall", "(method)")->verdict, "new");
  EXPECT_THROW(CompareSummaries(nlohmann::json::object(), base, DefaultTolerances()), std::runtime_error);
}

TEST(ExecAnswer, ParsesTheProtocolsAnswersAndRefusesTheRest) {
  estimator::PoseEstimate e;
  ASSERT_TRUE(ParseExecAnswer(R"({"status": "ok", "x": 10.9, "y": 3.6, "yaw": 3.4, "length": 4.4, "width": 1.8, "score": 2})", &e));
  EXPECT_TRUE(e.ok());
  EXPECT_NEAR(e.pose.yaw, 3.4 - M_PI, 1e-12);  // modulo pi, into (-pi/2, pi/2]
  EXPECT_TRUE(e.has_size);
  EXPECT_EQ(e.score, 2);
  e = {};
  ASSERT_TRUE(ParseExecAnswer(R"({"status": "not_visible", "reason": "no ray on it"})", &e));
  EXPECT_EQ(e.status, estimator::Status::kNotVisible);
  EXPECT_EQ(e.reason, "no ray on it");
  for (const std::string bad : {"", "[1]", R"({"status": "ok", "x": 1, "y": 2})", R"({"status": "fine"})",
                                R"({"status": "ok", "x": 1, "y": 2, "yaw": 0, "length": 4})",
                                R"({"status": "ok", "x": 1, "y": 2, "yaw": 0, "length": 0, "width": 1.8})",
                                R"({"status": "ok", "x": 1, "y": 2, "yaw": 0, "length": -4, "width": 1.8})"}) {
    e = {};
    EXPECT_FALSE(ParseExecAnswer(bad, &e)) << bad;
    EXPECT_FALSE(e.ok()) << bad;
    EXPECT_EQ(e.reason.rfind("exec: malformed answer (", 0), 0u) << e.reason;
  }
}

// The malformed line is quoted in the reason, cut at 80 bytes: whatever its bytes, and wherever
// the cut falls, the reason is valid UTF-8 (it goes into the records' JSON).
TEST(ExecAnswer, AMalformedLineIsQuotedAsValidUtf8) {
  std::string line = "\xE9t\xE9 ";
  for (int i = 0; i < 60; ++i) line += "\xE2\x82\xAC";  // euro signs: 3 bytes each, the cut falls inside one
  estimator::PoseEstimate e;
  EXPECT_FALSE(ParseExecAnswer(line, &e));
  EXPECT_NO_THROW((void)nlohmann::json(e.reason).dump()) << e.reason;
  EXPECT_EQ(e.reason.rfind("exec: malformed answer (not a JSON object): \\xE9t\\xE9 \xE2\x82\xAC", 0), 0u) << e.reason;
  EXPECT_EQ(e.reason.substr(e.reason.size() - 3), "...");
}

TEST(PreparePoints, DropsMergesWeighsAndThins) {
  estimator::Cluster c;
  c.sensor_origin = {100, 0};
  const float nan = std::nanf("");
  c.points = {{100.15f, 0.01f, 0}, {100.01f, 0.01f, 5}, {nan, 0, 0}, {100.05f, 0.02f, 0}, {100 + 2e4f, 0, 0},
              {99.95f, -0.05f, 0}};
  // Dropped: the NaN and the point 2e4 m from the sensor (max_abs_coordinate is about the sensor).
  estimator::PreparedPoints p = estimator::PreparePoints(c, 0.1, 1e4, 1.0);
  EXPECT_EQ(p.num_dropped, 2u);
  EXPECT_EQ(p.num_valid, 4u);
  EXPECT_EQ(p.num_thinned, 0u);
  // Cells sorted by (cx, cy): (-1, -1) holds one point, (0, 0) two (their centroid), (1, 0) one;
  // weights count^1 scaled to a mean of 1.
  ASSERT_EQ(p.points.size(), 3u);
  EXPECT_NEAR(p.points.x[0], 99.95, 1e-4);
  EXPECT_NEAR(p.points.y[0], -0.05, 1e-6);
  EXPECT_NEAR(p.points.x[1], 100.03, 1e-4);
  EXPECT_NEAR(p.points.y[1], 0.015, 1e-6);
  EXPECT_NEAR(p.points.x[2], 100.15, 1e-4);
  EXPECT_NEAR(p.points.weight[0], 0.75, 1e-6);
  EXPECT_NEAR(p.points.weight[1], 1.5, 1e-6);
  EXPECT_NEAR(p.points.weight[2], 0.75, 1e-6);
  // Exponent 0: every cell weighs the same.
  p = estimator::PreparePoints(c, 0.1, 1e4, 0.0);
  for (float w : p.points.weight) EXPECT_NEAR(w, 1.0, 1e-6);
  // No grid: the valid points in input order, each weighing 1.
  p = estimator::PreparePoints(c, 0.0, 1e4);
  ASSERT_EQ(p.points.size(), 4u);
  EXPECT_NEAR(p.points.x[1], 100.01, 1e-4);
  EXPECT_NEAR(p.points.x[3], 99.95, 1e-4);
  // A tighter bound drops more.
  EXPECT_EQ(estimator::PreparePoints(c, 0.0, 0.1).num_dropped, 3u);
  // Ten valid points, at most three: every ceil(10 / 3) = 4th, the 0th, 4th and 8th.
  estimator::Cluster many;
  for (int i = 0; i < 10; ++i) many.points.push_back({static_cast<float>(i), 0, 0});
  p = estimator::PreparePoints(many, 0.0, 1e4, 1.0, 3);
  ASSERT_EQ(p.points.size(), 3u);
  EXPECT_EQ(p.num_thinned, 7u);
  EXPECT_EQ(p.points.x[0], 0.f);
  EXPECT_EQ(p.points.x[1], 4.f);
  EXPECT_EQ(p.points.x[2], 8.f);
}

}  // namespace
}  // namespace velopose::eval
