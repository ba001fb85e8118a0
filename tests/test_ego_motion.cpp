// The sensor's motion from its scans (eval/ego_motion.h): a synthetic street with a known drive,
// and the real tracking sequence, whose parked cars must stand still in the world it gives.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "velopose/eval/ego_motion.h"
#include "velopose/eval/kitti_scan.h"
#include "velopose/io/kitti_object.h"
#include "velopose/io/point_cloud.h"

namespace {

namespace fs = std::filesystem;
using velopose::estimator::Compose;
using velopose::estimator::Pose2;
using velopose::estimator::Relative;
using velopose::eval::EgoMotion;
using velopose::eval::EgoMotionParams;

// A street 12 m wide: two building fronts with doorways, poles every 8 m, parked boxes; each scan
// samples them afresh (another 0.1-0.2 m spacing and 2 cm of noise), as the sensor's rays would.
std::vector<Eigen::Vector3f> StreetScan(const Pose2& sensor, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> jitter(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.02);
  std::vector<Pose2> world;  // (x, y) of the surface points, yaw unused
  const double step = 0.1 + 0.1 * jitter(rng);
  for (double x = -40.0 + step * jitter(rng); x < 80.0; x += step) {
    const bool door = std::fmod(x + 100.0, 9.0) < 1.2;
    world.push_back({x, door ? 6.8 : 6.0, 0.0});
    world.push_back({x, door ? -6.8 : -6.0, 0.0});
  }
  for (double x = -36.0; x < 80.0; x += 8.0) {
    for (double a = 0.0; a < 2 * M_PI; a += 0.4) world.push_back({x + 0.1 * std::cos(a), 4.5 + 0.1 * std::sin(a), 0.0});
  }
  for (double x0 : {-20.0, 3.0, 17.0, 41.0}) {
    for (double t = 0.0; t <= 4.5; t += step) world.push_back({x0 + t, -4.2, 0.0});
    for (double t = 0.0; t <= 1.8; t += step) world.push_back({x0, -4.2 - t, 0.0});
  }
  std::vector<Eigen::Vector3f> out;
  for (const Pose2& w : world) {
    const Pose2 p = Relative(sensor, {w.x + noise(rng), w.y + noise(rng), 0.0});
    if (std::hypot(p.x, p.y) > 45.0) continue;
    for (const double z : {-1.0, 0.0, 1.0}) {
      out.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(z + noise(rng)));
    }
  }
  return out;
}

TEST(EgoMotion, RecoversADriveAlongASyntheticStreet) {
  // 0.6 m per scan (6 m/s), turning at 0.05 rad/s, 40 scans.
  std::mt19937_64 rng(7);
  EgoMotion ego{EgoMotionParams{}};
  Pose2 truth{0.0, 0.0, 0.0};
  double worst_step = 0.0, worst_yaw = 0.0;
  Pose2 last_estimate{0.0, 0.0, 0.0}, last_truth = truth;
  for (int k = 0; k < 40; ++k) {
    if (k > 0) truth = Compose(truth, {0.6, 0.0, 0.005});
    const Pose2 e = ego.Add(StreetScan(truth, rng));
    if (k > 0) {
      // Each step against the true step: the drift of the chain is the sum of these.
      const Pose2 de = Relative(last_estimate, e), dt = Relative(last_truth, truth);
      worst_step = std::max(worst_step, std::hypot(de.x - dt.x, de.y - dt.y));
      worst_yaw = std::max(worst_yaw, std::abs(de.yaw - dt.yaw));
    }
    last_estimate = e;
    last_truth = truth;
  }
  const Pose2 end = ego.poses().back();
  std::printf("synthetic street, 40 scans: end %.3f m and %.3f deg off, worst step %.3f m, %.3f deg\n",
              std::hypot(end.x - truth.x, end.y - truth.y), (end.yaw - truth.yaw) * 180 / M_PI, worst_step,
              worst_yaw * 180 / M_PI);
  ASSERT_EQ(ego.registrations().size(), 39u);
  for (const auto& r : ego.registrations()) EXPECT_TRUE(r.converged);
  // Measured: 0.044 m and 0.008 degrees at worst, 0.56 m off after 23 m (the street's walls fix
  // nothing along it; the poles and the parked boxes' ends do). Point to point alone: 3.4 m.
  EXPECT_LT(worst_step, 0.06);
  EXPECT_LT(worst_yaw, 0.05 * M_PI / 180);
  EXPECT_LT(std::hypot(end.x - truth.x, end.y - truth.y), 0.8);
}

TEST(EgoMotion, ValidateNamesTheField) {
  EgoMotionParams p;
  p.final_distance = 2 * p.max_distance;
  std::string error;
  EXPECT_FALSE(p.Validate(&error));
  EXPECT_NE(error.find("EgoMotionParams::final_distance"), std::string::npos) << error;
  EXPECT_THROW(EgoMotion{p}, std::invalid_argument);
}

// The shared tracking sequence (54 scans, the ego at about 6 m/s, every labelled vehicle but the
// van ahead parked): in the sensor frame the parked cars move at 3.6-7.4 m/s; in the world the
// registration gives, their labels' centres must stand within a few centimetres to a decimetre
// (KITTI's labels jitter by 1-3 cm, tools/analysis/kitti_label_noise.py; the chain drifts).
TEST(EgoMotion, KittiParkedCarsStandStillInTheWorld) {
  const std::string root = std::string(VELOPOSE_SOURCE_DIR) + "/../shared/data/kitti-tracking/training";
  if (!fs::exists(root)) GTEST_SKIP() << "no KITTI tracking sequence at " << root;
  const velopose::io::KittiRoot r(root);
  EgoMotion ego{EgoMotionParams{}};
  std::map<int, std::vector<Pose2>> world, sensor;  // per track: label centres
  for (const velopose::io::KittiFrame& f : r.frames()) {
    const velopose::io::PointCloud cloud = velopose::io::ReadKittiBin(r.VelodynePath(f));
    const velopose::eval::ScanGround ground = velopose::eval::FitScanGround(cloud.xyz, 1);
    const Pose2 pose = ego.Add(ground.obstacles);
    for (const velopose::io::KittiCarCluster& c : velopose::io::KittiFrameCars(r, f, cloud.xyz, {"Car", "Van"}, 0.3, 0.2)) {
      world[c.label.track_id].push_back(Compose(pose, {c.box.x, c.box.y, 0.0}));
      sensor[c.label.track_id].push_back({c.box.x, c.box.y, 0.0});
    }
  }
  const auto spread = [](const std::vector<Pose2>& v) {
    double mx = 0, my = 0;
    for (const Pose2& p : v) mx += p.x, my += p.y;
    mx /= v.size();
    my /= v.size();
    double s = 0;
    for (const Pose2& p : v) s += (p.x - mx) * (p.x - mx) + (p.y - my) * (p.y - my);
    return std::sqrt(s / v.size());
  };
  std::vector<double> still, standing_in_sensor;
  for (const auto& [track, v] : world) {
    if (v.size() < 12) continue;
    const double s = spread(v);
    std::printf("track %d: %zu frames, label centres spread %.3f m in the world, %.2f m in the sensor frame\n", track,
                v.size(), s, spread(sensor[track]));
    if (s < 1.0) {
      still.push_back(s);
      standing_in_sensor.push_back(spread(sensor[track]));
    }
  }
  // 11 tracks of 12+ frames; the van ahead (track 0) drives, the other 10 stand (measured: their
  // spreads 0.04-0.16 m, median 0.075 m).
  ASSERT_EQ(still.size(), 10u);
  std::sort(still.begin(), still.end());
  EXPECT_LT(still.back(), 0.2);
  EXPECT_LT(still[still.size() / 2], 0.1);
  for (const double s : standing_in_sensor) EXPECT_GT(s, 2.0);  // without the motion: metres
}

}  // namespace
