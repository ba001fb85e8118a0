// The tracker (tracker.h) on synthetic sequences: a box driving past a static sensor, its points
// cast analytically each frame (support/synthetic_cluster.h), against per-frame lfm-sized.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/synthetic_cluster.h"
#include "velopose/estimator/tracker.h"

namespace velopose::estimator {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kDt = 0.1;

struct Drive {
  double x0, y0, heading, speed, yaw_rate;
  double accel = 0.0;  // [m/s^2] along a straight drive (yaw_rate 0)
  double length = synthetic::BoxTarget{}.length, width = synthetic::BoxTarget{}.width,
         height = synthetic::BoxTarget{}.height;  // [m]
  double SpeedAt(double t) const { return speed + accel * t; }
  synthetic::BoxTarget At(double t) const {
    synthetic::BoxTarget b;
    double h = heading, x = x0, y = y0;
    if (std::abs(yaw_rate) > 1e-9) {
      x += speed / yaw_rate * (std::sin(heading + yaw_rate * t) - std::sin(heading));
      y += speed / yaw_rate * (std::cos(heading) - std::cos(heading + yaw_rate * t));
      h += yaw_rate * t;
    } else {
      x += (speed + 0.5 * accel * t) * std::cos(heading) * t;
      y += (speed + 0.5 * accel * t) * std::sin(heading) * t;
    }
    b.pose = {x, y, h};
    b.length = length;
    b.width = width;
    b.height = height;
    return b;
  }
};

struct FollowRun {
  std::vector<std::vector<Track>> frames;  // the tracks after each frame
  double track_position = 0, per_frame_position = 0;  // means over frames 10 on
  double heading_error_deg = 0;                       // mean, modulo 2 pi, frames 10 on
  double speed_error = 0;                             // mean, frames 10 on
  int ids = 0;                                        // distinct track ids that held the car
};

// `frames` frames of one car; the points of frame k are those of the car at the spin's middle.
FollowRun Follow(const Drive& d, int frames, std::uint64_t seed, const TrackerParams& params = {}) {
  Tracker tracker(params, EstimatorParams{});
  std::string error;
  const std::unique_ptr<PoseEstimator> per_frame = CreateEstimator("lfm-sized", EstimatorParams{}, &error);
  Rng rng(seed), cloud(seed + 1), per_frame_rng(seed + 2);
  FollowRun r;
  std::vector<std::uint64_t> ids;
  int n = 0;
  for (int k = 0; k < frames; ++k) {
    const double t = k * kDt;
    const synthetic::BoxTarget truth = d.At(t + 0.5 * kDt);
    TrackerFrame f;
    f.time = t;
    f.duration = kDt;
    f.clusters = {synthetic::SyntheticCluster(truth, synthetic::SyntheticScanParams{}, cloud)};
    f.clusters[0].ground_z = -synthetic::SyntheticScanParams{}.sensor_height;
    const std::vector<Track> tracks = tracker.Step(f, rng);
    r.frames.push_back(tracks);
    const PoseEstimate e = per_frame->Estimate(f.clusters[0], per_frame_rng);
    for (const Track& tr : tracks) {
      if (tr.cluster != 0) continue;
      if (ids.empty() || ids.back() != tr.id) ids.push_back(tr.id);
      if (k < 10) continue;
      ++n;
      r.track_position += std::hypot(tr.pose.x - truth.pose.x, tr.pose.y - truth.pose.y);
      r.per_frame_position += std::hypot(e.pose.x - truth.pose.x, e.pose.y - truth.pose.y);
      r.heading_error_deg += HeadingError(tr.pose.yaw, truth.pose.yaw) / kDeg;
      r.speed_error += std::abs(tr.speed - d.SpeedAt(t + 0.5 * kDt));
    }
  }
  r.ids = static_cast<int>(ids.size());
  if (n > 0) {
    r.track_position /= n;
    r.per_frame_position /= n;
    r.heading_error_deg /= n;
    r.speed_error /= n;
  }
  return r;
}

TEST(Tracker, FollowsACarDrivingPastAndLearnsItsHeadingAndSpeed) {
  // 12 m/s past the sensor, 8 m to its left, west to east; and the other way, farther.
  for (const Drive& d : {Drive{-20.0, 8.0, 0.0, 12.0, 0.0}, Drive{25.0, -15.0, M_PI, 9.0, 0.0},
                         Drive{10.0, -25.0, M_PI_2 + 0.3, 7.0, 0.15}}) {
    const FollowRun r = Follow(d, 35, 11);
    const Track& last = r.frames.back().at(0);
    std::printf("drive from (%.0f, %.0f) at %.0f m/s: track position %.3f m (per-frame lfm-sized %.3f m), "
                "heading %.2f deg, speed error %.2f m/s, %d track id(s); last: %s, sign %s\n",
                d.x0, d.y0, d.speed, r.track_position, r.per_frame_position, r.heading_error_deg, r.speed_error,
                r.ids, ToString(last.state), last.heading_known ? "known" : "unknown");
    EXPECT_EQ(r.ids, 1);
    EXPECT_EQ(last.state, TrackState::kConfirmed);
    EXPECT_TRUE(last.heading_known);
    EXPECT_LT(r.heading_error_deg, 5.0);  // modulo 2 pi: the sign from the motion
    EXPECT_LT(r.speed_error, 0.5);
    EXPECT_LT(r.track_position, 0.25);
  }
}

TEST(Tracker, AStandingCarKeepsItsSignUnknown) {
  const FollowRun r = Follow({12.0, 4.0, 0.4, 0.0, 0.0}, 20, 3);
  const Track& last = r.frames.back().at(0);
  EXPECT_EQ(last.state, TrackState::kConfirmed);
  EXPECT_FALSE(last.heading_known);
  EXPECT_LT(last.speed, 1.0);
  EXPECT_LT(OrientationError(last.pose.yaw, 0.4), 3 * kDeg);
}

// A car speeding up from 4 to 14 m/s at 2.5 m/s^2 along a street 8 m from the sensor: the
// particles' speeds follow it by their accel noise, a step behind; the reported positions' motion
// (TrackerParams::velocity_window), carried to the newest by its acceleration, keeps up.
TEST(Tracker, ASpeedingUpCarsVelocityKeepsUp) {
  const Drive d{-30.0, 8.0, 0.0, 4.0, 0.0, 2.5};
  TrackerParams particles_only;
  particles_only.velocity_window = 0.0;
  const FollowRun fit = Follow(d, 40, 7), particles = Follow(d, 40, 7, particles_only);
  std::printf("speeding up: speed error %.2f m/s from the positions, %.2f m/s from the particles; heading %.2f deg\n",
              fit.speed_error, particles.speed_error, fit.heading_error_deg);
  EXPECT_EQ(fit.ids, 1);
  EXPECT_LT(fit.speed_error, 0.3);
  EXPECT_LT(fit.speed_error, 0.5 * particles.speed_error);
  EXPECT_LT(fit.heading_error_deg, 5.0);
}

// A car 5.2 m long driving past the sensor's side at 8 m/s, tracked from the paper's fixed
// 4.8 m model (birth method lfm): its side seen whole, the track's length grows to it
// (TrackerParams::max_length_growth), and its box with it.
TEST(Tracker, ACarLongerThanItsModelGrowsToTheSideSeenWhole) {
  Drive d{-22.0, 9.0, 0.0, 8.0, 0.0};
  d.length = 5.2;
  TrackerParams grows, fixed;
  grows.birth_method = fixed.birth_method = "lfm";
  fixed.max_length_growth = 0.0;
  const FollowRun g = Follow(d, 40, 5, grows), f = Follow(d, 40, 5, fixed);
  const Track& last = g.frames.back().at(0);
  std::printf("a 5.2 m car: track length %.2f m (fixed %.2f m), position %.3f m (fixed %.3f m)\n", last.length,
              f.frames.back().at(0).length, g.track_position, f.track_position);
  EXPECT_EQ(g.ids, 1);
  EXPECT_NEAR(f.frames.back().at(0).length, 4.8, 1e-9);
  EXPECT_GE(last.length, 5.1 - 1e-9);
  EXPECT_LE(last.length, 5.2 + 1e-9);
  EXPECT_LT(g.track_position, 0.5 * f.track_position);
}

// A car at 15 m/s whose points were fired across the whole spin (as where the spin's start and
// end fall on it): each of its points cast at its own firing time, 1.35 m apart from the first
// to the last. Brought to one instant by the track's velocity, the box fits the car again.
double SmearedDriveError(bool compensate, std::uint64_t seed) {
  const Drive d{-25.0, 8.0, 0.0, 15.0, 0.0};
  TrackerParams params;
  params.compensate_spin = compensate;
  Tracker tracker(params, EstimatorParams{});
  Rng rng(seed), cloud(seed + 1);
  constexpr int kSlices = 10;
  double sum = 0.0;
  int n = 0;
  for (int k = 0; k < 30; ++k) {
    const double t = k * kDt;
    TrackerFrame f;
    f.time = t;
    f.duration = kDt;
    Cluster c;
    for (int j = 0; j < kSlices; ++j) {
      const double fired = (j + 0.5) * kDt / kSlices;
      const Cluster slice = synthetic::SyntheticCluster(d.At(t + fired), synthetic::SyntheticScanParams{}, cloud);
      for (std::size_t i = static_cast<std::size_t>(j); i < slice.points.size(); i += kSlices) {
        c.points.push_back(slice.points[i]);
        c.times.push_back(static_cast<float>(fired));
      }
    }
    c.ground_z = -synthetic::SyntheticScanParams{}.sensor_height;
    f.clusters = {c};
    const std::vector<Track> tracks = tracker.Step(f, rng);
    if (k < 10) continue;
    for (const Track& tr : tracks) {
      if (tr.cluster != 0) continue;
      const synthetic::BoxTarget truth = d.At(tr.time);  // the instant the track's pose is for
      sum += std::hypot(tr.pose.x - truth.pose.x, tr.pose.y - truth.pose.y);
      ++n;
    }
  }
  return n > 0 ? sum / n : INFINITY;
}

TEST(Tracker, PointsFiredAcrossTheSpinAreBroughtToOneInstant) {
  const double with = SmearedDriveError(true, 21), without = SmearedDriveError(false, 21);
  std::printf("15 m/s, points fired across the spin: track position %.3f m brought to one instant, %.3f m as fired\n",
              with, without);
  EXPECT_LT(with, 0.1);
  EXPECT_GT(without, 2.0 * with);
}

// A car driving past at 8 m/s, hidden for 2 s (no cluster in 20 frames: behind a bus) after
// 15 frames, then seen again for 10: its track coasts for 1 s and ends; kept lost for 3 s
// (TrackerParams::lost_time) it is found again with its id.
std::vector<std::uint64_t> IdsOfAHiddenCar(const TrackerParams& params) {
  const Drive d{-25.0, 9.0, 0.0, 8.0, 0.0};
  Tracker tracker(params, EstimatorParams{});
  Rng rng(3), cloud(4);
  std::vector<std::uint64_t> ids;
  for (int k = 0; k < 45; ++k) {
    TrackerFrame f;
    f.time = k * kDt;
    f.duration = kDt;
    if (k < 15 || k >= 35) {
      f.clusters = {synthetic::SyntheticCluster(d.At(f.time + 0.5 * kDt), synthetic::SyntheticScanParams{}, cloud)};
      f.clusters[0].ground_z = -synthetic::SyntheticScanParams{}.sensor_height;
    }
    for (const Track& t : tracker.Step(f, rng)) {
      if (t.cluster == 0 && (ids.empty() || ids.back() != t.id)) ids.push_back(t.id);
    }
  }
  return ids;
}

TEST(Tracker, ALostTrackIsFoundAgainWithItsId) {
  TrackerParams kept;
  kept.lost_time = 3.0;
  EXPECT_EQ(IdsOfAHiddenCar(kept).size(), 1u);
  EXPECT_EQ(IdsOfAHiddenCar(TrackerParams{}).size(), 2u);  // the default: a new track
}

TEST(Tracker, TheSameSeedGivesTheSameTracks) {
  const Drive d{-20.0, 8.0, 0.0, 12.0, 0.0};
  const FollowRun a = Follow(d, 15, 5), b = Follow(d, 15, 5);
  ASSERT_EQ(a.frames.size(), b.frames.size());
  for (std::size_t k = 0; k < a.frames.size(); ++k) {
    ASSERT_EQ(a.frames[k].size(), b.frames[k].size());
    for (std::size_t i = 0; i < a.frames[k].size(); ++i) {
      EXPECT_EQ(a.frames[k][i].pose.x, b.frames[k][i].pose.x);
      EXPECT_EQ(a.frames[k][i].vx, b.frames[k][i].vx);
    }
  }
}

TEST(Tracker, ParamsAreValidatedByName) {
  TrackerParams p;
  p.particles = 3;
  std::string error;
  EXPECT_FALSE(p.Validate(&error));
  EXPECT_NE(error.find("TrackerParams::particles"), std::string::npos) << error;
  p = TrackerParams{};
  p.max_decel = -1.0;
  EXPECT_FALSE(p.Validate(&error));
  EXPECT_NE(error.find("TrackerParams::max_decel"), std::string::npos) << error;
  p = TrackerParams{};
  p.birth_method = "no-such-method";
  EXPECT_THROW(Tracker(p, EstimatorParams{}), std::invalid_argument);
}

}  // namespace
}  // namespace velopose::estimator
