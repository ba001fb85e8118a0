#pragma once
// The paper's Table I metrics and more, per method, overall and by bucket (range, xy occlusion,
// vehicle type), from one record per estimate.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "velopose/estimator/types.h"

namespace velopose::eval {

// One estimate of one vehicle in one frame by one method, with its truth.
struct EstimateRecord {
  int frame = 0;
  std::uint32_t object_id = 0;
  std::string sumo_id, type;
  std::string method;
  double range = 0;           // [m], sensor to box centre, xy
  bool xy_occluded = false;
  std::size_t num_points = 0;  // points in the cluster
  int num_segments = 1;        // clusters merged into it
  estimator::Pose2 truth;      // sensor frame, at the reference time
  double true_length = 0, true_width = 0;
  // The truth's velocity over the ground [m/s] in the sensor frame's axes (labels' velocity_world
  // turned by the sensor's yaw) and yaw rate [rad/s].
  double true_vx = 0, true_vy = 0, true_yaw_rate = 0;
  std::uint64_t track_id = 0;  // track: methods: the track that gave the estimate; 0 otherwise
  estimator::PoseEstimate estimate;
  // Filled by ScoreRecord: NaN unless the estimate is ok.
  double position_error = 0;     // [m], distance between box centres
  double orientation_error = 0;  // [rad], modulo pi, in [0, pi/2]
  // [rad], modulo 2 pi, in [0, pi], when the estimate has a heading (PoseEstimate::has_heading);
  // NaN otherwise.
  double heading_error = 0;
  // [m/s], |estimated - true velocity| and |estimated - true speed|, when the estimate has a
  // velocity (PoseEstimate::has_velocity); NaN otherwise.
  double velocity_error = 0, speed_error = 0;
};

// The orientation errors told apart [deg]: near 0 is under kNearDeg, near 90 (an axis swap: the
// length put along the width) within kNearDeg of 90, near 180 (a heading turned end for end)
// within kNearDeg of 180.
constexpr double kNearDeg = 10.0;

// Sets the errors of `r` from its estimate and truth.
void ScoreRecord(EstimateRecord* r);

// What Table I reports, and what a regression gate wants. Errors are over the ok estimates;
// `failures` counts the rest (not_visible among them). A metric of an empty set (the errors and
// orientation_under_5deg when no estimate is ok) is NaN: null in JSON, "-" in the tables.
struct MetricSet {
  std::size_t count = 0;        // estimates asked for
  std::size_t ok = 0;
  std::size_t failures = 0;     // status not ok
  std::size_t not_visible = 0;  // of the failures, Status::kNotVisible
  double position_error_mean = 0, position_error_var = 0, position_error_median = 0, position_error_p95 = 0;
  double orientation_error_mean = 0, orientation_error_var = 0, orientation_error_median = 0,
         orientation_error_p95 = 0;
  double orientation_under_5deg = 0;  // share of ok estimates with orientation error < 5 degrees
  // Shares of the ok estimates by orientation error modulo pi: near 0 (< 10 degrees), near 90
  // (> 80 degrees: the axes swapped) and the rest; they add up to 1 (0 each without estimates).
  double orientation_near_0 = 0, orientation_near_90 = 0, orientation_other = 0;
  // The same by heading error modulo 2 pi, over the ok estimates that have a heading: near 0
  // (< 10), near 90 (80-100), near 180 (> 170 degrees: turned end for end) and the rest. NaN when
  // none has a heading (every built-in method: a rectangle's yaw is modulo pi).
  std::size_t with_heading = 0;
  double heading_near_0 = 0, heading_near_90 = 0, heading_near_180 = 0, heading_other = 0;
  // Share of all estimates asked for (failures count against it) within 0.5 m and 10 degrees.
  double within_0p5m_10deg = 0;
  // The size, over the ok estimates that report one (PoseEstimate::has_size) of vehicles whose
  // truth has one: length and width error, estimate minus truth [m], mean absolute and mean
  // (the bias; negative: too small). NaN when no estimate has a size (`lfm`, `petrovskaya`).
  std::size_t with_size = 0;
  double length_error_mean = 0, length_bias = 0, width_error_mean = 0, width_bias = 0;
  // The velocity, over the ok estimates that have one (track: methods): velocity and speed error
  // means [m/s], NaN when none has.
  std::size_t with_velocity = 0;
  double velocity_error_mean = 0, speed_error_mean = 0;
  // [ms] over the estimates whose time was measured; NaN when none was (evaluate --no-timing).
  double time_median_ms = 0, time_p95_ms = 0;
};

MetricSet Compute(const std::vector<const EstimateRecord*>& records);

struct MethodSummary {
  MetricSet overall;
  // track: methods: the times a vehicle's estimate came from another track than in its previous
  // estimated frame (CLEAR MOT's identity switches, over the vehicles with 2+ estimates), and the
  // vehicle-frames with a track; 0 for per-frame methods.
  std::size_t id_switches = 0, tracked_vehicle_frames = 0;
  // CLEAR MOT over the vehicle-frames asked for (every vehicle with min_points points): misses
  // (no ok estimate), identity switches, MOTA = 1 - (misses + id_switches) / asked. False
  // positives are not counted: the evaluation scores a method on the vehicles it asks for, and a
  // track on no vehicle is never asked, so this MOTA is an upper bound. MOTP is the mean position
  // error of the ok estimates [m]. Fragmentations: the times a vehicle's run of estimated frames
  // broke off (a frame asked and missed) and was picked up again later.
  std::size_t misses = 0, fragmentations = 0;
  double mota = 0, motp = 0;
  // Frames from a vehicle's first frame asked for to its first estimate within 0.5 m and 10
  // degrees (0: at once): mean and median over the vehicles that got one; how many never did.
  std::size_t vehicles = 0, never_good = 0;
  double frames_to_good_mean = 0, frames_to_good_median = 0;
  // Vehicles out of the asked set for kHiddenFrames (0.5 s) or more between two frames asked:
  // such gaps, and those after which the estimate came from the same track as before (track:
  // methods; both ends ok). `reacquired_share` is their ratio, NaN without gaps.
  std::size_t hidden_gaps = 0, reacquired_same_track = 0;
  double reacquired_share = 0;
  std::map<std::string, MetricSet> by_range;      // "0-10", "10-20", "20-40", "40+"
  std::map<std::string, MetricSet> by_occlusion;  // "xy_occluded", "visible"
  std::map<std::string, MetricSet> by_type;       // the vehicle types
};

// A gap in a vehicle's frames asked for of this many frames or more is a "hidden" stretch (0.5 s
// at 10 Hz).
constexpr int kHiddenFrames = 5;

// The range bucket of Table I's split: [0, 10), [10, 20), [20, 40), [40, inf) metres.
std::string RangeBucket(double range);

// Per method name.
std::map<std::string, MethodSummary> Summarize(const std::vector<EstimateRecord>& records);

}  // namespace velopose::eval
