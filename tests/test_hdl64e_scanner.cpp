// The HDL-64E S2 model ray-cast with Embree: analytic ranges, rings, firings, labels on their
// boxes, motion during the spin, determinism across threads, occlusion truth, noise and the
// detection limit.
#include <cmath>
#include <cstring>
#include <map>
#include <set>

#include <gtest/gtest.h>
#if defined(__SSE2__)
#include <xmmintrin.h>
#endif

#include "support/scan_bytes.h"
#include "velopose/io/calibration_yaml.h"
#include "velopose/sim/hdl64e_scanner.h"

namespace velopose::sim {
namespace {

Hdl64eParams Exact() {
  Hdl64eParams p;
  p.range_noise = false;
  p.dropout = false;
  p.detection_threshold = false;
  return p;
}

Hdl64eModel Nominal(const Hdl64eParams& p = Exact()) { return Hdl64eModel(io::LoadCalibration("64e_s2-nominal"), p); }

// Distance from a world point to the surface of a box (footprint `pose`, l x w, 0..h).
double DistanceToBoxSurface(const Eigen::Vector3d& q, const PlanarPose& pose, double l, double w, double h) {
  const PlanarPose local = Relative(pose, {q.x(), q.y(), 0});
  const double d[3] = {std::abs(local.x) - l / 2, std::abs(local.y) - w / 2, std::abs(q.z() - h / 2) - h / 2};
  const double outside = std::sqrt(std::pow(std::max(d[0], 0.0), 2) + std::pow(std::max(d[1], 0.0), 2) +
                                   std::pow(std::max(d[2], 0.0), 2));
  return outside > 0 ? outside : -std::max({d[0], d[1], d[2]});
}

// The sensor frame to the world at the start of a spin with the ego at the origin.
Eigen::Vector3d ToWorld(const ScanPoint& p, double height = 1.73) { return {p.x, p.y, p.z + height}; }

StaticWorld Wall(double x, double reflectivity = 0.4) {
  StaticWorld w;
  w.boxes.push_back({{x + 0.5, 0.0, 0.0}, 1.0, 40.0, 20.0, reflectivity});  // its face at x
  return w;
}

TEST(Hdl64eScanner, RangesToAWallAndTheGroundAreAnalytic) {
  Hdl64eScanner scanner(Nominal(), Wall(10.0));
  WorldState s;
  WorldState e = s;
  e.time = 0.1;
  const Scan scan = scanner.Spin(s, e, 1);
  int on_wall = 0, on_ground = 0;
  for (const ScanPoint& p : scan.points) {
    EXPECT_EQ(p.label, 0u);
    if (std::abs(p.x - 10.0f) < 0.05f && std::abs(p.y) < 19.0f && p.z > -1.7f) {
      EXPECT_NEAR(p.x, 10.0, 1e-3);
      ++on_wall;
    } else if (p.x < 9.9f) {
      EXPECT_NEAR(p.z, -1.73, 1e-3);
      ++on_ground;
    }
  }
  EXPECT_GT(on_wall, 10000);
  EXPECT_GT(on_ground, 50000);
}

TEST(Hdl64eScanner, RingsMatchTheCalibrationsElevations) {
  const Hdl64eModel model = Nominal();
  Hdl64eScanner scanner(model, Wall(10.0));
  WorldState s;
  const Scan scan = scanner.Spin(s, s, 1);
  std::map<int, double> expected;  // ring -> elevation
  for (const LaserCalibration& l : model.calibration().lasers) {
    expected[model.calibration().RingOfLaser()[l.laser_id]] = l.vert_correction;
  }
  std::set<int> rings;
  for (const ScanPoint& p : scan.points) {
    rings.insert(p.ring);
    EXPECT_NEAR(std::atan2(p.z, std::hypot(p.x, p.y)), expected[p.ring], 2e-5) << "ring " << p.ring;
  }
  EXPECT_EQ(rings.size(), 64u);
  for (int r = 1; r < 64; ++r) EXPECT_GT(expected[r], expected[r - 1]);  // 0 = lowest
}

TEST(Hdl64eScanner, FiresTwoThousandEightyThreeTimesPerLaserAtTenHertz) {
  // A closed yard: every ray hits a wall or the ground.
  StaticWorld w;
  for (const auto& [x, y, l, wd] : {std::tuple{20.5, 0.0, 1.0, 42.0}, {-20.5, 0.0, 1.0, 42.0}, {0.0, 20.5, 42.0, 1.0},
                                    {0.0, -20.5, 42.0, 1.0}}) {
    w.boxes.push_back({{x, y, 0.0}, l, wd, 30.0, 0.4});
  }
  const Hdl64eModel model = Nominal();
  EXPECT_EQ(model.firings_per_spin(), 2083);
  EXPECT_NEAR(model.encoder_angle(1) * 180 / M_PI, 0.1728, 1e-4);
  Hdl64eScanner scanner(model, w);
  WorldState s;
  const Scan scan = scanner.Spin(s, s, 1);
  std::map<int, int> per_ring;
  std::set<float> times;
  for (const ScanPoint& p : scan.points) {
    ++per_ring[p.ring];
    times.insert(p.time);
    EXPECT_GE(p.time, 0.0f);
    EXPECT_LT(p.time, 0.1f);
  }
  ASSERT_EQ(per_ring.size(), 64u);
  for (const auto& [ring, n] : per_ring) EXPECT_EQ(n, 2083) << "ring " << ring;
  EXPECT_EQ(times.size(), 2083u);
  // The head turns clockwise from +x: a quarter spin in, the beams point to -y.
  for (const ScanPoint& p : scan.points) {
    if (std::abs(p.time - 0.025f) < 2e-5f && p.ring == 63) {
      EXPECT_NEAR(p.y, -20.0, 1e-3);
      EXPECT_NEAR(p.x, 0.0, 0.1);
    }
  }
}

TEST(Hdl64eScanner, LabelledPointsLieOnTheirBoxes) {
  Hdl64eScanner scanner(Nominal(), StaticWorld{});
  WorldState s;
  const std::vector<std::tuple<double, double, double>> poses = {{15, 0, 0}, {-8, 6, 0.7}, {3, -12, -1.2}, {30, 20, 2.5}};
  std::uint32_t id = 1;
  for (const auto& [x, y, yaw] : poses) {
    VehicleBox v;
    v.id = id++;
    v.pose = {x, y, yaw};
    v.length = 4.0 + id * 0.2;
    s.vehicles.push_back(v);
  }
  const Scan scan = scanner.Spin(s, s, 1);
  std::map<std::uint32_t, int> count;
  for (const ScanPoint& p : scan.points) {
    if (p.label == 0) continue;
    const VehicleBox& v = s.vehicles[p.label - 1];
    EXPECT_LT(std::abs(DistanceToBoxSurface(ToWorld(p), v.pose, v.length, v.width, v.height)), 1e-3);
    ++count[p.label];
  }
  ASSERT_EQ(scan.truth.objects.size(), 4u);
  for (const ObjectTruth& o : scan.truth.objects) {
    EXPECT_GT(o.num_points, 50u) << o.id;
    EXPECT_EQ(static_cast<int>(o.num_points), count[o.id]);
    EXPECT_NEAR(o.pose.x, s.vehicles[o.id - 1].pose.x, 1e-9);  // ego at the origin, static
    EXPECT_FALSE(o.xy_occluded);
  }
  // The near face of the first box (4.4 m long, at 15 m, yaw 0) is at x = 12.8.
  for (const ScanPoint& p : scan.points) {
    if (p.label == 1 && std::abs(p.y) < 0.8f && p.z < -0.4f) {
      EXPECT_NEAR(p.x, 15.0 - 2.2, 1e-3);
    }
  }
}

TEST(Hdl64eScanner, AMovingVehicleIsWhereItWasWhenEachPointFired) {
  // A car crossing at 20 m/s, 15 m ahead: it moves 2 m during the spin. The head reaches it
  // in the first ~2 degrees of the spin and again near its end, 0.1 s later.
  Hdl64eScanner scanner(Nominal(), StaticWorld{});
  WorldState s, e;
  e.time = 0.1;
  VehicleBox v;
  v.id = 7;
  v.pose = {15.0, -1.0, M_PI_2};
  s.vehicles = {v};
  v.pose.y += 2.0;
  e.vehicles = {v};
  const Scan scan = scanner.Spin(s, e, 1);
  int n = 0, far_from_start = 0;
  double t_min = 1, t_max = 0;
  for (const ScanPoint& p : scan.points) {
    if (p.label != 7) continue;
    ++n;
    const PlanarPose at_t = Interpolate(s.vehicles[0].pose, e.vehicles[0].pose, p.time / 0.1);
    EXPECT_LT(std::abs(DistanceToBoxSurface(ToWorld(p), at_t, v.length, v.width, v.height)), 1e-3);
    far_from_start += std::abs(DistanceToBoxSurface(ToWorld(p), s.vehicles[0].pose, v.length, v.width, v.height)) > 0.5;
    t_min = std::min<double>(t_min, p.time);
    t_max = std::max<double>(t_max, p.time);
  }
  EXPECT_GT(n, 500);
  EXPECT_GT(far_from_start, 100);  // the points fired late are ~2 m from where the car started
  EXPECT_GT(t_max - t_min, 0.09);
  const ObjectTruth& o = scan.truth.objects.at(0);
  EXPECT_NEAR(o.pose_world.y, -1.0 + 20.0 * o.reference_time, 1e-9);
  EXPECT_NEAR(o.pose_end_world.y, 1.0, 1e-9);
  EXPECT_NEAR(o.vx_world, 0.0, 1e-9);  // the label's velocity: 2 m north in 0.1 s
  EXPECT_NEAR(o.vy_world, 20.0, 1e-9);
  EXPECT_EQ(o.yaw_rate, 0.0);
  // Frozen: the same spin with motion switched off puts every point on the box at its start.
  Hdl64eParams frozen = Exact();
  frozen.motion = false;
  Hdl64eScanner still(Nominal(frozen), StaticWorld{});
  for (const ScanPoint& p : still.Spin(s, e, 1).points) {
    if (p.label == 7) {
      EXPECT_LT(std::abs(DistanceToBoxSurface(ToWorld(p), s.vehicles[0].pose, v.length, v.width, v.height)), 1e-3);
    }
  }
}

TEST(Hdl64eScanner, EgoMotionMovesTheSensor) {
  // Driving at 10 m/s towards a wall 20 m ahead: the beam forward at the start and at the end
  // of the spin sees it 1 m nearer.
  Hdl64eScanner scanner(Nominal(), Wall(20.0));
  WorldState s, e;
  e.time = 0.1;
  e.ego = {1.0, 0.0, 0.0};
  const Scan scan = scanner.Spin(s, e, 1);
  int early = 0, late = 0;
  for (const ScanPoint& p : scan.points) {
    if (p.ring != 63 || std::abs(p.y) > 0.2f) continue;
    // The sensor is at 10 m/s x t when the point fires: the wall is that much nearer.
    EXPECT_NEAR(p.x, 20.0 - 10.0 * p.time, 1e-3) << p.time;
    early += p.time < 0.001f;
    late += p.time > 0.099f;
  }
  EXPECT_GT(early, 0);
  EXPECT_GT(late, 0);
  EXPECT_NEAR(scan.truth.sensor_pose_end_world.x, 1.0, 1e-12);
}

std::vector<ScanPoint> Busy(std::uint64_t seed, int threads) {
  StaticWorld w = Wall(30.0);
  w.buildings.push_back({{{-20, -20}, {-10, -20}, {-10, -5}, {-15, -10}, {-20, -5}}, 12.0, 0.3});  // concave
  Hdl64eScanner scanner(Nominal(Hdl64eParams{}), w);
  WorldState s, e;
  e.time = 0.1;
  for (std::uint32_t i = 1; i <= 30; ++i) {
    VehicleBox v;
    v.id = i;
    v.pose = {10.0 * std::cos(i), 10.0 * std::sin(i) + 3, 0.3 * i};
    s.vehicles.push_back(v);
    v.pose.x += 1.0;
    e.vehicles.push_back(v);
  }
  return scanner.Spin(s, e, seed, 0, threads).points;
}

// The bytes a scan file holds (support/scan_bytes.h).
std::string Bytes(const std::vector<ScanPoint>& points) { return velopose::testing::ScanBytes(points); }

TEST(Hdl64eScanner, SameSeedSameBytesOnOneThreadAndTwo) {
  const std::string a = Bytes(Busy(5, 1)), b = Bytes(Busy(5, 2)), c = Bytes(Busy(6, 2));
  EXPECT_GT(a.size(), 100000u * 26);
  EXPECT_TRUE(a == b);
  EXPECT_FALSE(a == c);  // the seed drives the noise
}

TEST(Hdl64eScanner, XyOccludedVehiclesSeenOverAnother) {
  // A low car broadside at 10 m hides, in the top view, a tall truck end-on at 20 m behind it;
  // the upper lasers still see the truck over the car.
  Hdl64eScanner scanner(Nominal(), StaticWorld{});
  WorldState s;
  VehicleBox car, truck;
  car.id = 1;
  car.pose = {10.0, 0.0, M_PI_2};
  car.height = 1.2;
  truck.id = 2;
  truck.type = "truck";
  truck.pose = {24.0, 0.0, 0.0};
  truck.length = 8.0;
  truck.width = 2.5;
  truck.height = 3.5;
  s.vehicles = {car, truck};
  const Scan scan = scanner.Spin(s, s, 1);
  ASSERT_EQ(scan.truth.objects.size(), 2u);
  EXPECT_FALSE(scan.truth.objects[0].xy_occluded);
  EXPECT_GT(scan.truth.objects[1].num_points, 20u);
  EXPECT_TRUE(scan.truth.objects[1].xy_occluded);
  // Moved aside, it is no longer hidden.
  s.vehicles[1].pose.y = 5.0;
  EXPECT_FALSE(scanner.Spin(s, s, 1).truth.objects[1].xy_occluded);
}

TEST(Hdl64eScanner, RangeNoiseHasTheConfiguredSpread) {
  Hdl64eParams p = Exact();
  p.range_noise = true;
  Hdl64eScanner scanner(Nominal(p), Wall(10.0));
  WorldState s;
  double sum = 0, sum2 = 0;
  int n = 0;
  for (const ScanPoint& q : scanner.Spin(s, s, 3).points) {
    if (std::abs(q.y) > 5 || q.x < 9.5f || q.z < -1.6f) continue;
    // Noise is along the beam: the range error is (x - 10) / cos(angle to the wall's normal).
    const double err = (q.x - 10.0) * std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z) / q.x;
    sum += err;
    sum2 += err * err;
    ++n;
  }
  ASSERT_GT(n, 5000);
  EXPECT_NEAR(sum / n, 0.0, 0.002);
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.02, 0.001);
}

TEST(Hdl64eScanner, DarkTargetsFadeBeforeBrightOnes) {
  Hdl64eParams p = Exact();
  p.detection_threshold = true;
  WorldState s;
  auto wall_points = [&](double reflectivity) {
    Hdl64eScanner scanner(Nominal(p), Wall(60.0, reflectivity));
    int n = 0;
    for (const ScanPoint& q : scanner.Spin(s, s, 1).points) n += q.x > 59.0f;
    return n;
  };
  EXPECT_GT(wall_points(0.8), 500);  // 0.8 / 60^2 is above 0.1 / 50^2
  EXPECT_EQ(wall_points(0.1), 0);    // 10 % reflectivity reaches 50 m, not 60
}

TEST(Hdl64eScanner, TheRealUnitsCalibrationLoadsAndScans) {
  const Hdl64eCalibration cal = io::LoadCalibration("64e_s2.1-sztaki");
  ASSERT_EQ(cal.lasers.size(), 64u);
  Hdl64eScanner scanner(Hdl64eModel(cal, Exact()), Wall(10.0));
  WorldState s;
  const Scan scan = scanner.Spin(s, s, 1);
  std::set<int> rings;
  int on_wall = 0;
  for (const ScanPoint& q : scan.points) {
    rings.insert(q.ring);
    if (std::abs(q.y) < 5 && q.x > 9.0f && q.z > -1.6f) {
      EXPECT_NEAR(q.x, 10.0, 1e-3);  // the lasers' offsets are part of the geometry
      ++on_wall;
    }
  }
  EXPECT_EQ(rings.size(), 64u);
  EXPECT_GT(on_wall, 1000);
}

TEST(Hdl64eScanner, LeavesTheCallersFloatingPointModeAlone) {
#if defined(__SSE2__)
  Hdl64eScanner scanner(Nominal(Hdl64eParams{}), Wall(10.0));
  WorldState s;
  const unsigned before = _mm_getcsr();
  scanner.Spin(s, s, 1, 0, 1);  // one thread: the caller's own traces the rays
  scanner.TraceBare(1);
  EXPECT_EQ(_mm_getcsr(), before);
#else
  GTEST_SKIP() << "the check reads x86's MXCSR";
#endif
}

TEST(Hdl64eScanner, BadVehiclesAreRefusedByName) {
  Hdl64eScanner scanner(Nominal(), StaticWorld{});
  WorldState s;
  VehicleBox v;
  v.id = 0;
  s.vehicles = {v};
  EXPECT_THROW(scanner.Spin(s, s, 1), std::invalid_argument);
  v.id = 4;
  s.vehicles = {v, v};
  try {
    scanner.Spin(s, s, 1);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "VehicleBox::id 4 appears twice");
  }
  v.width = 0;
  s.vehicles = {v};
  EXPECT_THROW(scanner.Spin(s, s, 1), std::invalid_argument);
}

}  // namespace
}  // namespace velopose::sim