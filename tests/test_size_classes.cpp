// Method `lfm-sized` (params.h, SizeClassParams): which size class the height evidence of one scan
// picks when the likelihood field cannot tell the length. Scenes are cast by tests/support/box_scan.h
// (64 lasers evenly from -24.8 to +2 degrees), the vehicles the scenarios' types.
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "velopose/estimator/pose_estimator.h"
#include "support/box_scan.h"

namespace velopose::estimator {
namespace {

using test::Box;

struct Answer {
  double length = 0.0;
  double position_error = 0.0;
  std::uint32_t checks = 0;
};

Answer SizedAnswer(const test::BoxScan& cast, const Box& truth, const EstimatorParams& params = EstimatorParams{});

Answer SizedAnswer(const Cluster& cluster, const ScanContext& scan, const Box& truth,
                   const EstimatorParams& params = EstimatorParams{}) {
  std::string error;
  const std::unique_ptr<PoseEstimator> est = CreateEstimator("lfm-sized", params, &error);
  EXPECT_TRUE(est) << error;
  Rng rng(7);
  const PoseEstimate e = est->Estimate(cluster, scan, rng);
  EXPECT_TRUE(e.ok()) << e.reason;
  EXPECT_TRUE(e.has_size);
  return {e.length, std::hypot(e.pose.x - truth.pose.x, e.pose.y - truth.pose.y), e.checks};
}

Answer SizedAnswer(const test::BoxScan& cast, const Box& truth, const EstimatorParams& params) {
  return SizedAnswer(cast.target, cast.scan, truth, params);
}

// Facades round a square (half-side 84 m) as in the scenarios: the upper lasers, which point
// above the horizon, return from them, so the range image knows those rings' elevations.
std::vector<Box> Square(std::vector<Box> vehicles) {
  for (const double side : {-1.0, 1.0}) {
    vehicles.push_back({{84.0 * side, 0.0, M_PI_2}, 170.0, 1.0, 10.0});
    vehicles.push_back({{0.0, 84.0 * side, 0.0}, 170.0, 1.0, 10.0});
  }
  return vehicles;
}

// A vehicle end-on along the diagonal: its front face `range` m from the sensor.
Box EndOn(double range, double length, double width, double height) {
  const double d = range + 0.5 * length;
  return {{d * M_SQRT1_2, d * M_SQRT1_2, M_PI_4}, length, width, height};
}

// End-on only the front face shows (3.1 m of bus, 3.6 m of truck, both above the sensor): the
// likelihood field fits any class at least as wide (a van turned across the face too), and the
// smallest would win. The ring above the highest point passed over the front, which bounds the
// height to within one ring's spacing (0.37-0.45 m here): a 3.1 m front is a bus's (2.8-3.5 m),
// a 3.6 m one a truck's. Without the range image only the highest point is known, which at 50 m
// lies a ring's spacing below the bus's top: then a van turned across the face is kept.
TEST(SizeClasses, AFrontSeenEndOnTellsABusFromATruck) {
  for (const double range : {50.0, 60.0}) {
    const Box bus = EndOn(range, 12.0, 2.55, 3.1), truck = EndOn(range, 10.0, 2.5, 3.6);
    const test::BoxScan bus_front = test::CastBoxes(Square({bus}), 0, false);
    const test::BoxScan truck_front = test::CastBoxes(Square({truck}), 0, false);
    ASSERT_GT(bus_front.target.points.size(), 40u);
    const Answer b = SizedAnswer(bus_front, bus), t = SizedAnswer(truck_front, truck);
    EXPECT_NE(b.checks & kRayAboveHeight, 0u) << range;
    std::printf("end-on at %.0f m: bus taken for %.1f m (%.2f m off), truck for %.1f m (%.2f m off)\n", range,
                b.length, b.position_error, t.length, t.position_error);
    EXPECT_EQ(b.length, 12.0) << range;
    EXPECT_EQ(t.length, 10.0) << range;
    EXPECT_LT(b.position_error, 0.3) << range;
    EXPECT_LT(t.position_error, 0.3) << range;
    // Without the scan around it (KITTI, `velopose estimate`) only the cluster is known.
    ScanContext no_image = bus_front.scan;
    no_image.range_image.reset();
    const Answer alone = SizedAnswer(bus_front.target, no_image, bus);
    EXPECT_EQ(alone.checks & kRayAboveHeight, 0u) << range;
    std::printf("  without the range image: bus taken for %.1f m (%.2f m off)\n", alone.length, alone.position_error);
  }
}

// A 10 m truck at 28-33 m whose top (3.6 m) lies above the field of view (2.7 m there), of which
// a wall hides all but the last 4 m of side: a van explains the points, and the highest point
// (2.7 m) lies in the van's band, but only at its top: P(height >= 2.55 m) is 0.25 for a van
// (1.8-2.8 m) against 0.97 for a truck, more than the 2.3 times a truck's area makes up.
TEST(SizeClasses, ATopAboveTheFieldOfViewIsNotAVans) {
  const Box truck{{20.0, -20.0, M_PI_2}, 10.0, 2.5, 3.6};
  const Box wall{{7.74, -6.75, 0.853}, 2.56, 0.4, 4.0};
  const Answer a = SizedAnswer(test::CastBoxes({truck, wall}, 0, false), truck);
  std::printf("truck with its top above the field of view: taken for %.1f m (%.2f m off)\n", a.length,
              a.position_error);
  EXPECT_EQ(a.length, 10.0);
  EXPECT_LT(a.position_error, 0.3);
}

// A 2.3 m van 7-12 m away: its top is above the field of view too (at most 2.1 m there), but that
// is low in the van's band: still a van, not a truck and not a car (its points reach 2.0 m).
TEST(SizeClasses, AVanWhoseTopIsCutOffStaysAVan) {
  const Box van{{9.5, 3.0, 0.0}, 5.4, 2.0, 2.3};
  const Answer a = SizedAnswer(test::CastBoxes({van}, 0, false), van);
  EXPECT_EQ(a.length, 5.5);
  EXPECT_LT(a.position_error, 0.3);
}

// Cars: their roofs are below the sensor and seen; a 1.45 m roof is a small car's or a car's, and
// the likelihood field picks the length (a 3.7 m car seen along its side is a small car).
TEST(SizeClasses, ACarSeenAlongItsSideGetsItsClass) {
  const Box small{{12.0, 4.0, 0.0}, 3.7, 1.65, 1.45};
  const Box large{{12.0, 4.0, 0.0}, 4.95, 1.9, 1.6};
  EXPECT_EQ(SizedAnswer(test::CastBoxes({small}, 0, false), small).length, 4.0);
  EXPECT_EQ(SizedAnswer(test::CastBoxes({large}, 0, false), large).length, 4.8);
}

// A car-derived van (KITTI's tracked Van: 4.43 x 1.82 x 2.00 m) seen end-on at 35 m shows its rear
// and its 2 m roof: no car's height (1.2-1.8 m), a small van's (1.6-2.0), low in a van's band
// (1.8-2.8) at 1.4 times the area: a small van. A car seen end-on without a ground gives no
// height: the small van, whose footprint seen end-on is a car's, is not considered then (with it,
// its smaller area would win), and the car stays a car.
TEST(SizeClasses, ASmallVanNeedsItsHeight) {
  const Box small_van = EndOn(35.0, 4.43, 1.82, 2.0);
  const Answer v = SizedAnswer(test::CastBoxes(Square({small_van}), 0, false), small_van);
  EXPECT_EQ(v.length, 4.4);
  EXPECT_LT(v.position_error, 0.15);
  const Box car = EndOn(20.0, 4.8, 1.8, 1.5);
  test::BoxScan c = test::CastBoxes(Square({car}), 0, false);
  c.target.ground_z = std::numeric_limits<double>::quiet_NaN();
  c.scan.range_image.reset();
  EXPECT_EQ(SizedAnswer(c, car).length, 4.8);
  EstimatorParams any_height;
  for (SizeClass& k : any_height.size_classes.classes) k.needs_height = false;
  EXPECT_EQ(SizedAnswer(c, car, any_height).length, 4.4);
}

// SizeClassParams::shared_iterations: the classes share the first relaxed iterations, searched with
// the middle candidate's model (here the 4.4 m small van), and each takes the neighbourhoods over
// with their centres moved so that the visible sides stay put. Whatever the share, up to every
// relaxed iteration (only the real model's sampling per class, without the refinement and the
// see-through check that could walk a box into place), a 4.8 m car seen at its corner gets its
// class and its place. (This scene does not need the move: the last relaxed level's radius
// reaches the 0.2 m between the classes' corners. What the move is worth shows on the crowded
// crossroads, docs/estimator.md.)
TEST(SizeClasses, SharedIterationsHandEachClassItsVisibleSides) {
  for (const double yaw : {1.2, 2.78}) {  // the line of sight at 45 degrees to the car's axis
    const Box car{{11.0, 5.0, yaw}, 4.8, 1.8, 1.5};
    const test::BoxScan cast = test::CastBoxes({car}, 0, false);
    for (const int shared : {0, 4, 8}) {
      EstimatorParams p;
      p.size_classes.shared_iterations = shared;
      p.search.refine_evaluations = 0;
      p.see_through.enabled = false;
      const Answer a = SizedAnswer(cast, car, p);
      EXPECT_EQ(a.length, 4.8) << "yaw " << yaw << ", shared " << shared;
      EXPECT_LT(a.position_error, 0.1) << "yaw " << yaw << ", shared " << shared;
    }
  }
  EstimatorParams p;
  p.size_classes.shared_iterations = -1;
  std::string error;
  EXPECT_FALSE(p.Validate(&error));
  EXPECT_NE(error.find("SizeClassParams::shared_iterations"), std::string::npos) << error;
}

TEST(SizeClasses, RangeToleranceIsValidated) {
  EstimatorParams p;
  p.size_classes.range_tolerance = -1.0;
  std::string error;
  EXPECT_FALSE(p.Validate(&error));
  EXPECT_NE(error.find("SizeClassParams::range_tolerance"), std::string::npos) << error;
}

}  // namespace
}  // namespace velopose::estimator
