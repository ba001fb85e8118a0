// Free space in 3D (range_image.h) and the LFM's see-through check (params.h, SeeThroughParams):
// a 10 m truck of which a wall hides all but the last 4 m of its side. The likelihood field
// scores every slide along that side alike; the rays past its rear end, which return from far
// behind or not at all, place it.
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "velopose/estimator/pose_estimator.h"
#include "velopose/estimator/range_image.h"
#include "velopose/estimator/virtual_scan.h"
#include "support/box_scan.h"

namespace velopose::estimator {
namespace {

using test::Box;
using test::kSensorHeight;
constexpr double kDeg = M_PI / 180.0;

struct Scene {
  Box truck{{20.0, -20.0, M_PI_2}, 10.0, 2.5, 3.6};
  // Between the sensor and the truck's front 6 m (its side from y = -21 on, and its front):
  // hides them at every height the sensor reaches.
  Box wall{{7.74, -6.75, 0.853}, 2.56, 0.4, 4.0};
  Cluster truck_points;
  ScanContext scan;
};

Scene Cast() {
  Scene s;
  test::BoxScan cast = test::CastBoxes({s.truck, s.wall}, 0);
  s.truck_points = std::move(cast.target);
  s.scan = std::move(cast.scan);
  return s;
}

TEST(SeeThrough, TheWallLeavesOnlyTheTrucksRearInView) {
  const Scene s = Cast();
  ASSERT_GT(s.truck_points.points.size(), 100u);
  float y_min = 1e9f, y_max = -1e9f;
  for (const Eigen::Vector3f& p : s.truck_points.points) {
    y_min = std::min(y_min, p.y());
    y_max = std::max(y_max, p.y());
  }
  // Seen: the side from the rear end (y = -25) to about y = -21, of the 10 m from -25 to -15.
  EXPECT_NEAR(y_min, -25.0, 0.15);  // firings 0.17 deg apart: 9 cm at 31 m
  EXPECT_GT(y_max, -22.0);
  EXPECT_LT(y_max, -20.5);
}

TEST(SeeThrough, RaysPastTheRearEndRuleOutBoxesThatReachThere) {
  const Scene s = Cast();
  const RangeImage& image = *s.scan.range_image;
  EXPECT_EQ(image.num_rings, 64);
  EXPECT_NEAR(std::atan(image.tan_elevation[0]) / kDeg, -24.8, 0.01);
  EXPECT_NEAR(std::atan(image.tan_elevation[63]) / kDeg, 2.0, 0.01);
  const double z_low = -kSensorHeight + 0.3, z_high = 0.9;
  auto rays = [&](double dy) {
    return SeeThroughRays(image, {20.0, -20.0 + dy, M_PI_2}, 10.0, 2.5, z_low, z_high, 0.3);
  };
  EXPECT_EQ(rays(0.0), 0);
  // Slid back past the rear end: the rays there went on to the ground far behind, or got nothing.
  EXPECT_GT(rays(-0.5), 3);
  EXPECT_GT(rays(-2.0), rays(-0.5));
  // A box in the wall's shadow, where nothing is: its rays stopped at the wall and say nothing.
  EXPECT_EQ(SeeThroughRays(image, {13.9, -12.96, 0.8}, 2.0, 2.0, z_low, z_high, 0.3), 0);
  EXPECT_GT(SeeThroughRays(image, {13.9, -12.96 - 6.0, 0.8}, 2.0, 2.0, z_low, z_high, 0.3), 10);  // not shadowed
  // A box around the sensor, or a band no ray crosses, counts nothing.
  EXPECT_EQ(SeeThroughRays(image, {0.0, 0.0, 0.0}, 4.8, 1.8, z_low, z_high, 0.3), 0);
  EXPECT_EQ(SeeThroughRays(image, {20.0, -22.0, M_PI_2}, 10.0, 2.5, z_high, z_low, 0.3), 0);
}

// Every ray of the image traced in full, as range_image.h defines the count: each cell of
// every ring with an elevation, its ray clipped to the footprint's slabs and the band's
// heights with no shortcut (no bearing span, no ring or range culling).
int EveryRayTraced(const RangeImage& image, const Pose2& pose, double length, double width, double z_low,
                   double z_high, double tolerance) {
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  const double ox = image.origin.x() - pose.x, oy = image.origin.y() - pose.y;
  const double lx = c * ox + s * oy, ly = -s * ox + c * oy;
  const double hl = 0.5 * length, hw = 0.5 * width;
  if (!(z_high > z_low) || (std::abs(lx) <= hl && std::abs(ly) <= hw)) return 0;
  const auto through = [&](double dx, double dy, double te, double r) {
    const double ux = c * dx + s * dy, uy = -s * dx + c * dy;
    double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
    for (const auto& [o, u, h] : {std::tuple{lx, ux, hl}, std::tuple{ly, uy, hw}}) {
      if (std::abs(u) < 1e-12) {
        if (std::abs(o) > h) return false;
        continue;
      }
      const double ta = (-h - o) / u, tb = (h - o) / u;
      t0 = std::max(t0, std::min(ta, tb));
      t1 = std::min(t1, std::max(ta, tb));
    }
    if (std::abs(te) < 1e-12) {
      if (z_low > 0.0 || z_high < 0.0) return false;
    } else {
      t0 = std::max(t0, std::min(z_low / te, z_high / te));
      t1 = std::min(t1, std::max(z_low / te, z_high / te));
    }
    return t0 <= t1 && r > t1 + tolerance;
  };
  int n = 0;
  for (int ring = 0; ring < image.num_rings; ++ring) {
    const double te = image.tan_elevation[ring];
    if (!std::isfinite(te)) continue;
    for (int bin = 0; bin < image.num_bins; ++bin) {
      const std::size_t cell = static_cast<std::size_t>(ring) * image.num_bins + bin;
      const double r = image.range[cell];
      if (std::isfinite(r)) {
        n += through(image.cos_bearing[cell], image.sin_bearing[cell], te, r);
      } else {
        n += through(image.cos_bin_low[bin], image.sin_bin_low[bin], te, r) &&
             through(image.cos_bin_high[bin], image.sin_bin_high[bin], te, r);
      }
    }
  }
  return n;
}

TEST(SeeThrough, CountsEveryRayThatATraceOfEveryRayCounts) {
  // Boxes all round the sensor (across the bearing of -pi, near it and far), of cars' to
  // trucks' sizes and at heights from the ground up, against every ray traced in full: the
  // check's shortcuts (the bearings the box spans, the rings that cannot reach its heights,
  // the returns nearer than it) must count the same rays.
  const Scene s = Cast();
  const RangeImage& image = *s.scan.range_image;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int boxes_with_rays = 0;
  for (int i = 0; i < 400; ++i) {
    const double range = 2.0 + 40.0 * unit(rng), bearing = -M_PI + 2 * M_PI * unit(rng);
    const Pose2 pose{range * std::cos(bearing), range * std::sin(bearing), -M_PI + 2 * M_PI * unit(rng)};
    const double length = 3.0 + 9.0 * unit(rng), width = 1.5 + 1.2 * unit(rng);
    const double z_low = -kSensorHeight + 2.0 * unit(rng), z_high = z_low + 0.2 + 3.0 * unit(rng);
    const int expected = EveryRayTraced(image, pose, length, width, z_low, z_high, 0.3);
    boxes_with_rays += expected > 0;
    ASSERT_EQ(SeeThroughRays(image, pose, length, width, z_low, z_high, 0.3), expected)
        << "box " << i << " at (" << pose.x << ", " << pose.y << ", " << pose.yaw << ")";
    // Stopped early, it counts up to one past the bound.
    const int bound = static_cast<int>(expected * unit(rng));
    ASSERT_EQ(SeeThroughRays(image, pose, length, width, z_low, z_high, 0.3, true, bound), std::min(expected, bound + 1));
  }
  EXPECT_GT(boxes_with_rays, 200);  // most boxes stand where rays pass
  // Behind the truck and the wall, and on the truck itself, as the other tests place boxes.
  for (double dy = -3.0; dy <= 3.0; dy += 0.1) {
    const Pose2 pose{20.0, -20.0 + dy, M_PI_2};
    EXPECT_EQ(SeeThroughRays(image, pose, 10.0, 2.5, -kSensorHeight + 0.3, 0.9, 0.3),
              EveryRayTraced(image, pose, 10.0, 2.5, -kSensorHeight + 0.3, 0.9, 0.3));
  }
}

TEST(SeeThrough, BinOfPutsEveryBearingInItsBin) {
  RangeImage image;
  image.num_bins = 1800;
  image.bin_width = 2.0 * M_PI / image.num_bins;
  const auto wrapped = [&](double angle) {  // the bin of the angle taken into [-pi, pi)
    const double a = angle - 2.0 * M_PI * std::floor((angle + M_PI) / (2.0 * M_PI));
    return std::clamp(static_cast<int>((a + M_PI) / image.bin_width), 0, image.num_bins - 1);
  };
  EXPECT_EQ(image.BinOf(-M_PI), 0);
  EXPECT_EQ(image.BinOf(M_PI), 0);  // the same bearing as -pi
  EXPECT_EQ(image.BinOf(M_PI - 1e-9), image.num_bins - 1);
  EXPECT_EQ(image.BinOf(std::nextafter(M_PI, 0.0)), wrapped(std::nextafter(M_PI, 0.0)));  // + pi rounds to 2 pi
  EXPECT_EQ(image.BinOf(0.0), image.num_bins / 2);
  EXPECT_EQ(image.BinOf(-0.5 * image.bin_width), image.num_bins / 2 - 1);
  EXPECT_EQ(image.BinOf(3 * M_PI + 0.1), image.BinOf(-M_PI + 0.1));
  EXPECT_EQ(image.BinOf(-5 * M_PI - 0.1), image.BinOf(M_PI - 0.1));
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> angle(-4 * M_PI, 4 * M_PI);
  for (int i = 0; i < 100000; ++i) {
    const double a = angle(rng);
    ASSERT_EQ(image.BinOf(a), wrapped(a)) << a;
  }
  for (double a = -M_PI - 1e-3; a <= M_PI + 1e-3; a += image.bin_width) {  // the bins' edges
    for (const double e : {std::nextafter(a, -10.0), a, std::nextafter(a, 10.0)}) ASSERT_EQ(image.BinOf(e), wrapped(e)) << e;
  }
}

TEST(SeeThrough, PlacesATruckOfWhichOnlyTheRearIsSeen) {
  const Scene s = Cast();
  std::string error;
  EstimatorParams without;
  without.see_through.enabled = false;
  const std::unique_ptr<PoseEstimator> plain = CreateEstimator("lfm-given-size", without, &error);
  const std::unique_ptr<PoseEstimator> checked = CreateEstimator("lfm-given-size", EstimatorParams{}, &error);
  ASSERT_TRUE(plain && checked) << error;
  double worst_plain = 0.0, worst_checked = 0.0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    Rng a(seed), b(seed);
    const PoseEstimate p = plain->Estimate(s.truck_points, s.scan, a);
    const PoseEstimate e = checked->Estimate(s.truck_points, s.scan, b);
    ASSERT_TRUE(p.ok() && e.ok()) << p.reason << e.reason;
    EXPECT_EQ(p.checks & kSeeThroughCheck, 0u);
    EXPECT_NE(e.checks & kSeeThroughCheck, 0u);
    EXPECT_NE(e.checks & kFlipCheck, 0u);  // the scan's virtual scan is there
    EXPECT_TRUE(e.has_size);
    EXPECT_EQ(e.length, 10.0);
    // The side's direction is plain in both; only the slide along it is in doubt.
    EXPECT_LT(OrientationError(e.pose.yaw, M_PI_2), 2 * kDeg);
    worst_plain = std::max(worst_plain, std::hypot(p.pose.x - 20.0, p.pose.y + 20.0));
    worst_checked = std::max(worst_checked, std::hypot(e.pose.x - 20.0, e.pose.y + 20.0));
  }
  std::printf("truck seen over its last 4 m: worst position error %.2f m without the check, %.2f m with it\n",
              worst_plain, worst_checked);
  EXPECT_GT(worst_plain, 1.0);  // the likelihood field alone cannot tell
  EXPECT_LT(worst_checked, 0.05);
}

TEST(SeeThrough, GivenSizeNeedsASize) {
  std::string error;
  const std::unique_ptr<PoseEstimator> est = CreateEstimator("lfm-given-size", EstimatorParams{}, &error);
  ASSERT_TRUE(est) << error;
  Cluster c;
  for (int i = 0; i < 50; ++i) c.points.emplace_back(10.0f + 0.05f * i, 2.0f, 0.0f);
  Rng rng(1);
  PoseEstimate e = est->Estimate(c, rng);
  EXPECT_EQ(e.status, Status::kError);
  EXPECT_NE(e.reason.find("recognition"), std::string::npos) << e.reason;
  c.length = 1.0;
  c.width = 2.0;  // wider than long
  e = est->Estimate(c, rng);
  EXPECT_EQ(e.status, Status::kError);
  EXPECT_NE(e.reason.find("width <= length"), std::string::npos) << e.reason;
  c.length = 4.8;
  c.width = 1.8;
  e = est->Estimate(c, rng);
  ASSERT_TRUE(e.ok()) << e.reason;
  EXPECT_EQ(e.width, 1.8);
}

TEST(SeeThrough, RangeImageRejectsBadInput) {
  RangeImageParams p;
  p.bin_width_deg = 0.0;
  std::string error;
  EXPECT_FALSE(p.Validate(&error));
  EXPECT_NE(error.find("bin_width_deg"), std::string::npos) << error;
  EXPECT_THROW(BuildRangeImage({{1, 1, 1}}, {}, {0, 0}, RangeImageParams{}), std::invalid_argument);
  EstimatorParams e;
  e.see_through.step = 0;
  EXPECT_FALSE(e.Validate(&error));
  EXPECT_NE(error.find("SeeThroughParams::step"), std::string::npos) << error;
}

}  // namespace
}  // namespace velopose::estimator
