// The front check (params.h, FrontCheckParams): a shaped delivery van 35 m away behind a car,
// traced under the calibrated return model. Seen from the front, the car hides its bonnet and
// its raked windscreen is glass: the likelihood field puts the box's end at the roof's leading
// edge, a metre short; the rays that pass through the windscreen move it forward. Seen from the
// rear, the doors stop the rays and the box stays where the search put it.
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "velopose/estimator/pose_estimator.h"
#include "velopose/estimator/range_image.h"
#include "velopose/io/calibration_yaml.h"
#include "velopose/sim/hdl64e_scanner.h"

namespace velopose {
namespace {

constexpr double kMount = 1.73;  // the nominal calibration's sensor height [m]
// The van's centre, 36 m away, and how far its axis is turned from the line of sight [rad].
constexpr double kVanX = 35.0, kVanY = 10.0, kTurn = 0.5;
constexpr double kCarAhead = 8.0;  // [m] nearer, on the line of sight

struct View {
  estimator::Cluster van;
  estimator::ScanContext scan;
};

// The van (5.4 x 2.0 x 2.3 m) at (kVanX, kVanY), its heading `yaw` + kTurn (yaw pi: its front
// towards the sensor, 0: its rear), a sedan kCarAhead nearer on the line of sight.
View Cast(double yaw) {
  sim::Hdl64eParams p;
  p.returns.kind = sim::ReturnModelKind::kCalibrated;
  p.motion = false;
  sim::Hdl64eScanner scanner(sim::Hdl64eModel(io::LoadCalibration("64e_s2-nominal"), p), sim::StaticWorld{});
  sim::WorldState s;
  sim::VehicleBox van;
  van.id = 1;
  van.length = 5.4;
  van.width = 2.0;
  van.height = 2.3;
  van.pose = {kVanX, kVanY, yaw + kTurn};
  van.body = sim::BodyShape::kVan;
  sim::VehicleBox car = van;
  car.id = 2;
  car.length = 4.5;
  car.width = 1.8;
  car.height = 1.48;
  car.pose = {kVanX - kCarAhead, kVanY * (kVanX - kCarAhead) / kVanX, M_PI};
  car.body = sim::BodyShape::kSedan;
  s.vehicles = {van, car};
  const sim::Scan scan = scanner.Spin(s, s, 3);
  View v;
  std::vector<Eigen::Vector3f> points;
  std::vector<std::uint16_t> rings;
  for (const sim::ScanPoint& q : scan.points) {
    points.emplace_back(q.x, q.y, q.z);
    rings.push_back(q.ring);
    if (q.label == 1) v.van.points.emplace_back(q.x, q.y, q.z);
  }
  v.van.ground_z = -kMount;
  v.van.length = van.length;
  v.van.width = van.width;
  v.scan.range_image = std::make_shared<estimator::RangeImage>(
      estimator::BuildRangeImage(points, rings, Eigen::Vector2d::Zero(), estimator::RangeImageParams{}));
  return v;
}

// The estimate's offset from the van's centre along its length towards the end the sensor sees
// (the van's heading `yaw` + kTurn: the front when yaw is pi), and across it.
double AlongError(const estimator::PoseEstimate& e, double yaw) {
  const double a = yaw + kTurn, towards = std::cos(yaw) < 0 ? 1.0 : -1.0;
  return towards * (std::cos(a) * (e.pose.x - kVanX) + std::sin(a) * (e.pose.y - kVanY));
}
double AcrossError(const estimator::PoseEstimate& e, double yaw) {
  const double a = yaw + kTurn;
  return -std::sin(a) * (e.pose.x - kVanX) + std::cos(a) * (e.pose.y - kVanY);
}

struct Offsets {
  double without, with;  // AlongError without and with the check
  bool ran;
};

Offsets Estimate(const std::string& method, const View& v, double yaw, std::uint64_t seed) {
  estimator::EstimatorParams off;
  off.front_check.enabled = false;
  std::string error;
  const auto plain = estimator::CreateEstimator(method, off, &error);
  const auto checked = estimator::CreateEstimator(method, estimator::EstimatorParams{}, &error);
  EXPECT_TRUE(plain && checked) << error;
  estimator::Rng a(seed), b(seed);
  const estimator::PoseEstimate p = plain->Estimate(v.van, v.scan, a);
  const estimator::PoseEstimate e = checked->Estimate(v.van, v.scan, b);
  EXPECT_TRUE(p.ok() && e.ok()) << p.reason << e.reason;
  EXPECT_EQ(p.checks & estimator::kFrontCheck, 0u);
  EXPECT_LT(std::abs(AcrossError(e, yaw)), 0.2) << method;
  EXPECT_LT(estimator::OrientationError(e.pose.yaw, yaw + kTurn), 3 * M_PI / 180) << method;
  return {AlongError(p, yaw), AlongError(e, yaw), (e.checks & estimator::kFrontCheck) != 0};
}

TEST(FrontCheck, AVanSeenFromTheFrontOverACarIsMovedOntoItsFront) {
  const View v = Cast(M_PI);
  ASSERT_GT(v.van.points.size(), 30u);
  float lowest = 1e9f;
  for (const Eigen::Vector3f& q : v.van.points) lowest = std::min(lowest, q.z());
  EXPECT_GT(lowest + kMount, 1.02);  // the car hides the bonnet (0.44 of the height: 1.01 m)
  for (const char* method : {"lfm-given-size", "lfm-sized"}) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      const Offsets o = Estimate(method, v, M_PI, seed);
      std::printf("%s seed %llu: front seen, %.2f m behind the front without the check, %.2f m with it\n", method,
                  static_cast<unsigned long long>(seed), -o.without, -o.with);
      EXPECT_TRUE(o.ran);
      EXPECT_LT(o.without, -0.6) << method;  // the box's end on the roof's leading edge
      EXPECT_LT(std::abs(o.with), 0.3) << method;
    }
  }
}

TEST(FrontCheck, AVanSeenFromTheRearStays) {
  const View v = Cast(0.0);
  ASSERT_GT(v.van.points.size(), 30u);
  for (const char* method : {"lfm-given-size", "lfm-sized"}) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      const Offsets o = Estimate(method, v, 0.0, seed);
      std::printf("%s seed %llu: rear seen, %.2f m off without the check, %.2f m with it\n", method,
                  static_cast<unsigned long long>(seed), o.without, o.with);
      EXPECT_TRUE(o.ran);
      EXPECT_EQ(o.without, o.with) << method;
      EXPECT_LT(std::abs(o.with), 0.3) << method;
    }
  }
}

TEST(FrontCheck, OnlyForARakedFront) {
  // lfm's fixed box is the paper's car: no front check.
  const View v = Cast(M_PI);
  estimator::Cluster c = v.van;
  std::string error;
  const auto lfm = estimator::CreateEstimator("lfm", estimator::EstimatorParams{}, &error);
  estimator::Rng rng(1);
  EXPECT_EQ(lfm->Estimate(c, v.scan, rng).checks & estimator::kFrontCheck, 0u);
  // The profile's set-back: 0 on the front face, the stations', the roof's above.
  const estimator::FrontCheckParams f;
  EXPECT_EQ(f.SetBack(0.2), 0.0);
  EXPECT_DOUBLE_EQ(f.SetBack(f.windscreen_height), f.windscreen_from);
  EXPECT_DOUBLE_EQ(f.SetBack(0.5 * (f.windscreen_height + f.roof_height)), 0.5 * (f.windscreen_from + f.roof_from));
  EXPECT_DOUBLE_EQ(f.SetBack(1.0), f.roof_from);
  estimator::EstimatorParams bad;
  bad.front_check.roof_from = 0.1;  // before the windscreen
  EXPECT_FALSE(bad.Validate(&error));
  EXPECT_NE(error.find("FrontCheckParams::roof_from"), std::string::npos) << error;
}

}  // namespace
}  // namespace velopose
