// Every method behind the one interface: the same synthetic clusters (unoccluded cars
// at 5-40 m, every heading) through each, each within its own documented tolerance; the
// occlusion case that separates the paper's method from Petrovskaya's; the bad inputs.
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "support/stats.h"
#include "support/synthetic_cluster.h"
#include "velopose/estimator/petrovskaya_estimator.h"
#include "velopose/estimator/point_preparation.h"
#include "velopose/estimator/pose_estimator.h"
#include "velopose/estimator/virtual_scan.h"

namespace velopose::estimator {
namespace {

using synthetic::BoxTarget;
using synthetic::Quantile;
using synthetic::SyntheticCluster;
using synthetic::SyntheticScanParams;
using synthetic::TargetGrid;

constexpr double kDeg = M_PI / 180.0;

// A single-vehicle scan: the virtual scan of a scene that holds only the cluster's vehicle.
ScanContext LoneScan(const Cluster& c) {
  ScanContext scan;
  scan.virtual_scan = std::make_shared<VirtualScan>(BuildVirtualScan(c.points, c.sensor_origin, VirtualScanParams{}));
  return scan;
}

// The built-in methods (a test below registers one of its own).
std::vector<std::string> BuiltIns() {
  return {"lfm", "lfm-sized", "petrovskaya", "lshape", "lshape-corrected", "minarea", "pca"};
}

std::unique_ptr<PoseEstimator> Make(const std::string& method) {
  std::string error;
  std::unique_ptr<PoseEstimator> est = CreateEstimator(method, EstimatorParams{}, &error);
  EXPECT_TRUE(est) << error;
  return est;
}

// Each method's tolerance on the grid, 95th percentiles (docs/estimator.md, "The rivals").
struct Tolerance {
  std::string method;
  double p95_position;     // [m]
  double p95_orientation;  // [deg]
  double median_position;  // [m]
};

class EveryMethod : public ::testing::TestWithParam<Tolerance> {};

TEST_P(EveryMethod, RecoversUnoccludedCarsAt5To40m) {
  const Tolerance& tol = GetParam();
  const std::unique_ptr<PoseEstimator> est = Make(tol.method);
  ASSERT_TRUE(est);
  EXPECT_EQ(est->name(), tol.method);
  const std::vector<BoxTarget> targets = TargetGrid(6);
  Rng cluster_rng(11);
  std::vector<double> position, orientation;
  for (std::size_t i = 0; i < targets.size(); ++i) {
    const Cluster c = SyntheticCluster(targets[i], SyntheticScanParams{}, cluster_rng);
    const ScanContext scan = LoneScan(c);
    Rng rng(100 + i);
    const PoseEstimate e = est->Estimate(c, scan, rng);
    ASSERT_TRUE(e.ok()) << tol.method << " at target " << i << ": " << e.reason;
    EXPECT_EQ(e.num_points, c.points.size());
    EXPECT_GE(e.seconds, 0.0);
    position.push_back(std::hypot(e.pose.x - targets[i].pose.x, e.pose.y - targets[i].pose.y));
    orientation.push_back(OrientationError(e.pose.yaw, targets[i].pose.yaw) / kDeg);
  }
  const double p95_pos = Quantile(position, 0.95), p95_deg = Quantile(orientation, 0.95);
  const double med_pos = Quantile(position, 0.5);
  std::printf("%-12s %zu views: position median %.3f m, p95 %.3f m; orientation median %.2f deg, p95 %.2f deg\n",
              tol.method.c_str(), position.size(), med_pos, p95_pos, Quantile(orientation, 0.5), p95_deg);
  EXPECT_LT(p95_pos, tol.p95_position);
  EXPECT_LT(p95_deg, tol.p95_orientation);
  EXPECT_LT(med_pos, tol.median_position);
}

INSTANTIATE_TEST_SUITE_P(Grid, EveryMethod,
                         ::testing::Values(Tolerance{"lfm", 0.10, 2.0, 0.02},
                                           Tolerance{"lfm-sized", 0.35, 2.0, 0.05},
                                           Tolerance{"petrovskaya", 0.40, 8.0, 0.15},
                                           Tolerance{"lshape", 1.2, 3.0, 0.5},
                                           Tolerance{"lshape-corrected", 0.4, 2.0, 0.1},
                                           Tolerance{"minarea", 1.6, 45.0, 1.0},
                                           Tolerance{"pca", 2.0, 45.0, 1.0}),
                         [](const ::testing::TestParamInfo<Tolerance>& p) {
                           std::string name = p.param.method;
                           for (char& c : name) c = c == '-' ? '_' : c;
                           return name;
                         });

TEST(Estimators, NamesAreTheBuiltInMethodsInOrder) {
  const std::vector<std::string> names = EstimatorNames();
  ASSERT_GE(names.size(), 8u);
  EXPECT_EQ(std::vector<std::string>(names.begin(), names.begin() + 8),
            (std::vector<std::string>{"lfm", "lfm-sized", "lfm-given-size", "petrovskaya", "lshape", "lshape-corrected",
                                      "minarea", "pca"}));
  std::string error;
  EXPECT_EQ(CreateEstimator("nope", EstimatorParams{}, &error), nullptr);
  EXPECT_NE(error.find("petrovskaya"), std::string::npos) << error;
}

// A user's method: the centroid of the points, heading along x.
class CentroidEstimator final : public PoseEstimator {
 public:
  std::string name() const override { return "centroid"; }

 protected:
  PoseEstimate DoEstimate(const Cluster& c, const ScanContext&, Rng&) const override {
    PoseEstimate e;
    if (c.points.empty()) {
      e.status = Status::kTooFewPoints;
      e.reason = "no points";
      return e;
    }
    Eigen::Vector3f m = Eigen::Vector3f::Zero();
    for (const Eigen::Vector3f& p : c.points) m += p;
    m /= static_cast<float>(c.points.size());
    e.status = Status::kOk;
    e.pose = {m.x(), m.y(), 0.0};
    return e;
  }
};

TEST(Estimators, AUserMethodRegistersUnderItsName) {
  const auto factory = [](const EstimatorParams&) { return std::make_unique<CentroidEstimator>(); };
  ASSERT_TRUE(RegisterEstimator("centroid", factory));
  EXPECT_FALSE(RegisterEstimator("centroid", factory));  // taken
  EXPECT_FALSE(RegisterEstimator("lfm", factory));       // built in
  EXPECT_FALSE(RegisterEstimator("exec:x", factory));    // the exec: protocol's
  EXPECT_FALSE(RegisterEstimator("", factory));
  const std::vector<std::string> names = EstimatorNames();
  EXPECT_EQ(names.back(), "centroid");
  std::string error;
  const std::unique_ptr<PoseEstimator> e = CreateEstimator("centroid", EstimatorParams{}, &error);
  ASSERT_TRUE(e) << error;
  Cluster c;
  c.points = {{10, 2, 0}, {12, 4, 0}};
  Rng rng(1);
  const PoseEstimate r = e->Estimate(c, rng);
  ASSERT_TRUE(r.ok());
  EXPECT_DOUBLE_EQ(r.pose.x, 11.0);
  EXPECT_DOUBLE_EQ(r.pose.y, 3.0);
  EXPECT_EQ(r.num_points, 2u);  // filled by Estimate, not the method
}

// A user's method with a point rule: the mean of the prepared points.
class PreparedMeanEstimator final : public PoseEstimator {
 public:
  std::string name() const override { return "prepared-mean"; }

 protected:
  std::optional<PointRule> point_rule() const override {
    PointRule rule;
    rule.max_abs_coordinate = 100.0;
    rule.min_points = 3;
    return rule;
  }
  PoseEstimate EstimateFromPoints(const Cluster&, const ScanContext&, const PreparedPoints& prep, Rng&) const override {
    if (prep.points.size() > 3) throw std::runtime_error("four points");
    PoseEstimate e;
    for (std::size_t i = 0; i < prep.points.size(); ++i) {
      e.pose.x += prep.points.x[i] / static_cast<double>(prep.points.size());
      e.pose.y += prep.points.y[i] / static_cast<double>(prep.points.size());
    }
    e.status = Status::kOk;
    return e;
  }
};

TEST(Estimators, EstimatePreparesCountsAndRefusesByThePointRule) {
  const PreparedMeanEstimator method;
  Rng rng(1);
  Cluster c;
  c.sensor_origin = {500.0, 0.0};  // the rule's bound is from the sensor
  c.points = {{510, 2, 0}, {512, 4, 0}, {700, 0, 0}, {NAN, 0, 0}};
  PoseEstimate e = method.Estimate(c, rng);
  EXPECT_EQ(e.status, Status::kTooFewPoints);
  EXPECT_EQ(e.reason, "needs at least 3 valid points, got 2 (2 dropped as non-finite or too far)");
  EXPECT_EQ(e.num_points, 4u);
  EXPECT_EQ(e.num_dropped, 2u);
  EXPECT_EQ(e.num_used, 2u);
  c.points.push_back({511, 6, 0});
  e = method.Estimate(c, rng);
  ASSERT_TRUE(e.ok()) << e.reason;
  EXPECT_NEAR(e.pose.x, 511.0, 1e-4);
  EXPECT_NEAR(e.pose.y, 4.0, 1e-4);
  EXPECT_EQ(e.num_dropped, 2u);
  EXPECT_EQ(e.num_used, 3u);
  c.points.push_back({511, 8, 0});
  e = method.Estimate(c, rng);  // the method throws: an error, the counts kept
  EXPECT_EQ(e.status, Status::kError);
  EXPECT_EQ(e.reason, "estimation failed: four points");
  EXPECT_EQ(e.num_used, 4u);
}

TEST(Estimators, TheHighestValidPointIsValidByPreparePointsRule) {
  Cluster c;
  c.sensor_origin = {9000.0, 0.0};
  c.points = {{9010, 1, 1.5}, {9012, 1, 1.0}, {-2000, 0, 9.0}, {9011, 1, NAN}};
  // |x| > 1e4 for none, but |x - origin.x| > 1e4 for the third: not valid, though highest.
  EXPECT_EQ(HighestValidPoint(c, 1e4), 0);
  EXPECT_EQ(PreparePoints(c, 0.0, 1e4).num_valid, 2u);
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    EXPECT_EQ(IsValidPoint(c.points[i], c.sensor_origin, 1e4), i < 2) << i;
  }
}

TEST(Estimators, OnlyTheBoxFittersReportASize) {
  BoxTarget t;
  t.pose = {12.0, 4.0, 0.3};
  Rng cluster_rng(3);
  const Cluster c = SyntheticCluster(t, SyntheticScanParams{}, cluster_rng);
  const ScanContext scan = LoneScan(c);
  for (const std::string& m : BuiltIns()) {
    Rng rng(1);
    const PoseEstimate e = Make(m)->Estimate(c, scan, rng);
    ASSERT_TRUE(e.ok()) << m << ": " << e.reason;
    const bool sized = m == "lshape" || m == "lshape-corrected" || m == "minarea" || m == "lfm-sized" || m == "pca";
    EXPECT_EQ(e.has_size, sized) << m;
    if (sized) {
      // Seen from one side at 12.6 m: about the true extent (a heading off by a few degrees widens
      // the fitted rectangle by length x sin(error)), at least most of it.
      EXPECT_GT(e.length, 3.0) << m;
      EXPECT_LT(e.length, 5.0) << m;
      EXPECT_GT(e.width, 0.8) << m;
      EXPECT_LT(e.width, 2.3) << m;
    }
  }
}

// A van behind a low car, so that the car hides it at every bearing in the top view while the
// sensor, 1.73 m up, still sees the van's upper part over the car's roof.
struct OcclusionScene {
  BoxTarget occluder, target;
  Cluster occluder_points, target_points;  // target: only the points not behind the occluder
  ScanContext scan;                         // both's
};

// True when the segment from the sensor (0, 0, h) to `p` (sensor frame) crosses `box` first.
bool Blocked(const Eigen::Vector3f& p, const BoxTarget& box, double sensor_height) {
  const double c = std::cos(box.pose.yaw), s = std::sin(box.pose.yaw);
  // Sensor and point in the box frame (z from the ground).
  const double ox = -box.pose.x, oy = -box.pose.y;
  const double o[3] = {c * ox + s * oy, -s * ox + c * oy, sensor_height};
  const double px = p.x() - box.pose.x, py = p.y() - box.pose.y;
  const double q[3] = {c * px + s * py, -s * px + c * py, p.z() + sensor_height};
  const double h[3][2] = {{-box.length / 2, box.length / 2}, {-box.width / 2, box.width / 2}, {0.0, box.height}};
  double t0 = 0.0, t1 = 1.0;
  for (int a = 0; a < 3; ++a) {
    const double d = q[a] - o[a];
    if (std::abs(d) < 1e-12) {
      if (o[a] < h[a][0] || o[a] > h[a][1]) return false;
      continue;
    }
    double ta = (h[a][0] - o[a]) / d, tb = (h[a][1] - o[a]) / d;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 <= t1 && t1 < 0.999;
}

OcclusionScene MakeOcclusionScene() {
  OcclusionScene s;
  s.occluder.pose = {10.0, 0.0, M_PI_2};  // broadside, 4.8 m across the line of sight at 10 m
  s.occluder.height = 1.4;
  s.target.pose = {16.0, 0.3, M_PI_2 + 0.1};
  s.target.height = 2.6;  // a van: the sensor sees its upper part over the car's roof
  Rng rng(21);
  const SyntheticScanParams params;
  s.occluder_points = SyntheticCluster(s.occluder, params, rng);
  const Cluster all = SyntheticCluster(s.target, params, rng);
  for (const Eigen::Vector3f& p : all.points) {
    if (!Blocked(p, s.occluder, params.sensor_height)) s.target_points.points.push_back(p);
  }
  std::vector<Eigen::Vector3f> scene = s.occluder_points.points;
  scene.insert(scene.end(), s.target_points.points.begin(), s.target_points.points.end());
  s.scan.virtual_scan = std::make_shared<VirtualScan>(BuildVirtualScan(scene, {0, 0}, VirtualScanParams{}));
  return s;
}

TEST(Estimators, PetrovskayaCannotSeeAVanHiddenInTheTopViewTheLfmCan) {
  const OcclusionScene s = MakeOcclusionScene();
  ASSERT_GT(s.target_points.points.size(), 100u) << "the van must show points over the car";
  Rng rng(5);
  const PoseEstimate p = Make("petrovskaya")->Estimate(s.target_points, s.scan, rng);
  EXPECT_EQ(p.status, Status::kNotVisible) << p.reason;
  EXPECT_NE(p.reason.find("virtual scan"), std::string::npos) << p.reason;
  // The occluder itself is in plain view for both.
  Rng rng2(5);
  const PoseEstimate occ = Make("petrovskaya")->Estimate(s.occluder_points, s.scan, rng2);
  ASSERT_TRUE(occ.ok()) << occ.reason;
  EXPECT_LT(std::hypot(occ.pose.x - s.occluder.pose.x, occ.pose.y - s.occluder.pose.y), 0.3);
  // The paper's claim: the LFM estimates the hidden van from the points over the occluder.
  Rng rng3(5);
  const PoseEstimate l = Make("lfm")->Estimate(s.target_points, s.scan, rng3);
  ASSERT_TRUE(l.ok()) << l.reason;
  EXPECT_LT(std::hypot(l.pose.x - s.target.pose.x, l.pose.y - s.target.pose.y), 0.5);
  EXPECT_LT(OrientationError(l.pose.yaw, s.target.pose.yaw), 10 * kDeg);
}

TEST(Estimators, TheFlipCheckTurnsEndOnCarsTheRightWay) {
  // Seen end-on from 20-35 m the rear face alone is a line of points, which the likelihood field
  // fits as well turned 90 degrees (test_lfm_estimator: EndOnViewIsAmbiguousWithoutARoof). The
  // flip check's virtual scan tells them apart: the turned box sticks out where rays pass.
  EstimatorParams no_check;
  no_check.flip_check.enabled = false;
  std::string error;
  const std::unique_ptr<PoseEstimator> plain = CreateEstimator("lfm", no_check, &error);
  const std::unique_ptr<PoseEstimator> checked = Make("lfm");
  int flips_plain = 0, flips_checked = 0, n = 0;
  Rng cluster_rng(31);
  for (double range : {20.0, 25.0, 30.0, 35.0}) {
    for (double bearing : {-0.6, -0.2, 0.2, 0.6}) {
      for (double off : {-0.05, 0.0, 0.05}) {
        BoxTarget t;
        t.pose = {range * std::cos(bearing), range * std::sin(bearing), WrapHalfPi(bearing + off)};
        const Cluster c = SyntheticCluster(t, SyntheticScanParams{}, cluster_rng);
        const ScanContext scan = LoneScan(c);
        Rng a(3), b(3);
        flips_plain += OrientationError(plain->Estimate(c, scan, a).pose.yaw, t.pose.yaw) > 45 * kDeg;
        const PoseEstimate e = checked->Estimate(c, scan, b);
        flips_checked += OrientationError(e.pose.yaw, t.pose.yaw) > 45 * kDeg;
        EXPECT_LT(OrientationError(e.pose.yaw, t.pose.yaw), 5 * kDeg) << range << " " << bearing;
        ++n;
      }
    }
  }
  std::printf("end-on views: %d of %d turned 90 degrees without the flip check, %d with it\n", flips_plain, n,
              flips_checked);
  EXPECT_GE(flips_plain, 3);  // the ambiguity is real
  EXPECT_EQ(flips_checked, 0);
}

TEST(Estimators, PetrovskayaWithoutAVirtualScanIsAnErrorNotAGuess) {
  BoxTarget t;
  t.pose = {10, 2, 0.2};
  Rng cluster_rng(3);
  const Cluster c = SyntheticCluster(t, SyntheticScanParams{}, cluster_rng);
  Rng rng(1);
  const PoseEstimate e = Make("petrovskaya")->Estimate(c, rng);
  EXPECT_EQ(e.status, Status::kError);
  EXPECT_NE(e.reason.find("virtual scan"), std::string::npos) << e.reason;
}

TEST(Estimators, PetrovskayaScoresTheTruePoseAboveShiftedOnes) {
  // The ray model itself: the true box ends every ray on its surface; one pushed 0.5 m away
  // leaves rays in free space, one pulled 0.5 m closer is seen through.
  BoxTarget t;
  t.pose = {15, -3, 0.4};
  SyntheticScanParams exact;
  exact.range_noise = 0;
  Rng cluster_rng(3);
  const Cluster c = SyntheticCluster(t, exact, cluster_rng);
  const ScanContext scan = LoneScan(c);
  const PetrovskayaEstimator est{EstimatorParams{}};
  const double dx = t.pose.x / std::hypot(t.pose.x, t.pose.y), dy = t.pose.y / std::hypot(t.pose.x, t.pose.y);
  int rays = 0;
  const double truth = est.LogLikelihood(*scan.virtual_scan, t.pose, 0.0, &rays);
  EXPECT_GT(rays, 10);
  EXPECT_GT(truth, -0.1 * rays * 1.6);  // nearly every ray on the surface (edge bins may miss)
  const double far = est.LogLikelihood(*scan.virtual_scan, {t.pose.x + 0.5 * dx, t.pose.y + 0.5 * dy, t.pose.yaw}, 0.0);
  const double near = est.LogLikelihood(*scan.virtual_scan, {t.pose.x - 0.5 * dx, t.pose.y - 0.5 * dy, t.pose.yaw}, 0.0);
  EXPECT_LT(far, truth - 10);
  EXPECT_LT(near, truth - 10);
  // Annealing flattens: the same shift costs less at the most relaxed level.
  const double relaxed_truth = est.LogLikelihood(*scan.virtual_scan, t.pose, 1.0);
  const double relaxed_far =
      est.LogLikelihood(*scan.virtual_scan, {t.pose.x + 0.5 * dx, t.pose.y + 0.5 * dy, t.pose.yaw}, 1.0);
  EXPECT_LT(relaxed_truth - relaxed_far, 0.2 * (truth - far));
}

TEST(Estimators, EveryMethodGivesDefinedResultsOnBadInput) {
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  std::vector<Cluster> bad(5);
  bad[1].points = {{5, 5, 0}};
  bad[2].points = {{5, 5, 0}, {5.1f, 5, 0}};
  for (int i = 0; i < 30; ++i) bad[3].points.push_back({5.0f + 0.1f * i, 2.0f + 0.05f * i, 0.0f});  // collinear
  bad[4].points = {{nan, 0, 0}, {inf, 1, 0}, {0, nan, 0}, {3, 3, nan}, {6, 6, 0}};
  std::vector<ScanContext> scans;
  for (const Cluster& c : bad) scans.push_back(LoneScan(c));
  for (const std::string& m : BuiltIns()) {
    const std::unique_ptr<PoseEstimator> est = Make(m);
    for (std::size_t i = 0; i < bad.size(); ++i) {
      Rng rng(9);
      const PoseEstimate e = est->Estimate(bad[i], scans[i], rng);
      EXPECT_EQ(e.num_points, bad[i].points.size());
      if (i != 3) {
        EXPECT_EQ(e.status, Status::kTooFewPoints) << m << " input " << i << ": " << e.reason;
        EXPECT_FALSE(e.reason.empty()) << m;
      } else {
        // A line of points is a car seen end-on or a wall: any status, but a finite answer.
        EXPECT_TRUE(e.status == Status::kOk || e.status == Status::kNotVisible) << m << ": " << e.reason;
        if (e.ok()) {
          EXPECT_TRUE(std::isfinite(e.pose.x) && std::isfinite(e.pose.y) && std::isfinite(e.pose.yaw)) << m;
          EXPECT_LT(std::hypot(e.pose.x - 6.5, e.pose.y - 2.75), 4.0) << m;
        }
      }
    }
  }
}

TEST(Estimators, EveryMethodIsDeterministicForAGivenSeed) {
  BoxTarget t;
  t.pose = {-14, 6, -0.7};
  Rng cluster_rng(8);
  const Cluster c = SyntheticCluster(t, SyntheticScanParams{}, cluster_rng);
  const ScanContext scan = LoneScan(c);
  for (const std::string& m : BuiltIns()) {
    const std::unique_ptr<PoseEstimator> est = Make(m);
    Rng a(77), b(77);
    const PoseEstimate ea = est->Estimate(c, scan, a), eb = est->Estimate(c, scan, b);
    EXPECT_EQ(ea.pose.x, eb.pose.x) << m;
    EXPECT_EQ(ea.pose.y, eb.pose.y) << m;
    EXPECT_EQ(ea.pose.yaw, eb.pose.yaw) << m;
  }
}

// Resource limits: a cluster of 10 million points. Each method scores at most
// EstimatorParams::max_points of them (every k-th valid point), so memory and time stay bounded,
// and the pose is the one the method finds on the car's own points: the thinned points are the
// same points.
TEST(Estimators, TenMillionPointsAreThinnedToMaxPoints) {
  const BoxTarget car{{12.0, 4.0, 0.3}, 4.8, 1.8, 1.5};
  Rng rng(5);
  Cluster seen = SyntheticCluster(car, SyntheticScanParams{}, rng);
  ASSERT_GT(seen.points.size(), 500u);
  seen.ground_z = -1.73;
  ScanContext scan;
  scan.virtual_scan = std::make_shared<VirtualScan>(BuildVirtualScan(seen.points, {0, 0}, VirtualScanParams{}));
  // 10 million points: each of the synthetic scan's repeated, with sub-millimetre jitter.
  Cluster big = seen;
  big.points.clear();
  big.points.reserve(10000000);
  const std::size_t repeats = (10000000 + seen.points.size() - 1) / seen.points.size();
  while (big.points.size() < 10000000) {
    const std::size_t i = big.points.size();
    const float jx = 1e-6f * static_cast<float>(i * 7919 % 1000) - 5e-4f;  // a cheap deterministic jitter
    const float jy = 1e-6f * static_cast<float>(i * 104729 % 1000) - 5e-4f;
    big.points.push_back(seen.points[i / repeats] + Eigen::Vector3f(jx, jy, 0.0f));
  }
  EstimatorParams params;
  for (const std::string& m : BuiltIns()) {
    const std::unique_ptr<PoseEstimator> est = Make(m);
    Rng r(1), r_seen(1);
    const PoseEstimate e = est->Estimate(big, scan, r);
    const PoseEstimate own = est->Estimate(seen, scan, r_seen);
    ASSERT_TRUE(e.ok() && own.ok()) << m << ": " << e.reason << own.reason;
    EXPECT_EQ(e.num_points, 10000000u) << m;
    EXPECT_LE(e.num_used, static_cast<std::size_t>(params.max_points)) << m;
    // Within lshape's grid tolerance of the estimate on the car's own points (the thinned points
    // are those points, each about as often as the others).
    EXPECT_LT(std::hypot(e.pose.x - own.pose.x, e.pose.y - own.pose.y), 0.2) << m;
    EXPECT_LT(OrientationError(e.pose.yaw, own.pose.yaw), 6 * kDeg) << m;
    std::printf("%-12s 10M points: %zu used, %.2f s\n", m.c_str(), e.num_used, e.seconds);
  }
  // Fewer points than the limit are all kept; more are cut to it, evenly.
  const PreparedPoints all = PreparePoints(seen, 0.0, 1e4, 1.0, 200000);
  EXPECT_EQ(all.points.size(), seen.points.size());
  EXPECT_EQ(all.num_thinned, 0u);
  const PreparedPoints cut = PreparePoints(big, 0.0, 1e4, 1.0, 200000);
  EXPECT_EQ(cut.points.size(), 200000u);
  EXPECT_EQ(cut.num_valid, 10000000u);
  EXPECT_EQ(cut.num_thinned, 9800000u);
  params.max_points = 2;
  std::string error;
  EXPECT_FALSE(params.Validate(&error));
  EXPECT_NE(error.find("max_points"), std::string::npos) << error;
}

}  // namespace
}  // namespace velopose::estimator
