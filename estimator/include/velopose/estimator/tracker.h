#pragma once
// Beyond the paper, its future work ("we will combine the likelihood-field-based vehicle
// measurement model and the particle filter to track the dynamic vehicles"): vehicles tracked
// over the frames of a sequence. Per track a particle filter over (x, y, heading, speed, yaw
// rate) in the world frame with a constant-turn-rate-and-velocity motion model; the measurement
// model is the likelihood field of Eq. 1-4 (the real level) of the track's box; a track is born
// from a per-frame estimate (Algorithm 1, by the birth method), with particles at both of the
// box's headings: the motion tells them apart. docs/estimator.md, "Tracking", has the reasoning.

#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "velopose/estimator/given_size_lfm_estimator.h"
#include "velopose/estimator/params.h"
#include "velopose/estimator/pose_estimator.h"
#include "velopose/estimator/scaling_series.h"
#include "velopose/estimator/types.h"

namespace velopose::estimator {

enum class TrackState { kTentative, kConfirmed, kCoasting };
const char* ToString(TrackState state);

struct Track {
  std::uint64_t id = 0;   // 1, 2, ... in order of birth
  TrackState state = TrackState::kTentative;
  double time = 0.0;      // [s] the instant the pose is for (the cluster's mean firing time)
  Pose2 pose;             // world frame; yaw a heading in (-pi, pi] (its sign as heading_known says)
  bool heading_known = false;
  // [m/s] world frame: the motion of the reported positions (TrackerParams::velocity_window),
  // else the mean over every particle on the box's axis (both headings).
  double vx = 0.0, vy = 0.0;
  double speed = 0.0;  // [m/s]: |(vx, vy)| from the positions, else the particles' on the heading's side
  double yaw_rate = 0.0;      // [rad/s]
  double length = 0.0, width = 0.0;  // [m], the box the measurement model scores
  double position_sigma = 0.0;       // [m], the particles' spread about the pose
  int age = 0;                       // frames since birth
  int hits = 0;                      // frames with a cluster
  double last_hit_time = 0.0;        // [s]
  int cluster = -1;                  // this frame's cluster (index into the frame's), -1 when coasting
};

// One frame for the tracker: its clusters in the sensor frame, the sensor's pose in the world at
// the spin's start and end (the points fired between), the world time of the start and the
// spin's duration.
struct TrackerFrame {
  double time = 0.0;      // [s]
  double duration = 0.1;  // [s]
  Pose2 sensor_start, sensor_end;
  std::vector<Cluster> clusters;
  ScanContext scan;
};

class Tracker {
 public:
  // Throws std::invalid_argument for invalid params or an unknown birth method.
  Tracker(const TrackerParams& params, const EstimatorParams& estimator);

  // Advances every track to the frame, associates the clusters, updates, births and ends
  // tracks. Returns the live tracks (tentative ones too), in id order. Every random draw comes
  // from `rng`: the same frames and generator give the same tracks.
  std::vector<Track> Step(const TrackerFrame& frame, Rng& rng);

  const TrackerParams& params() const { return params_; }

 private:
  struct Particle {
    double x, y, heading, speed, yaw_rate;
    bool standing;  // TrackerParams::stop_rate
  };
  struct State {
    Track track;
    std::vector<Particle> particles;
    double particle_time = 0.0;  // [s] the instant the particles are for
    // The world centroid of the last cluster, its instant, and its velocity from the hit before
    // (TrackerParams::reacquire_gate); NaN where unknown.
    Eigen::Vector2d centroid{std::nan(""), std::nan("")};
    double centroid_time = 0.0;
    Eigen::Vector2d centroid_velocity{std::nan(""), std::nan("")};
    // The positions of the last hits (time, x, y), the newest last: as each update left them (a
    // track born again draws its particles' speeds from them), and as the track reported them
    // (born again, the birth's; the reported velocity comes from them).
    std::vector<Eigen::Vector3d> updated;
    std::vector<Eigen::Vector3d> reported;
    // The birth method's length for the vehicle, and the longest extents of its clusters' points
    // along the track's axis (TrackerParams::max_length_growth), longest first.
    double class_length = 0.0;
    std::vector<double> longest;
  };
  // The length the track takes: its class's, grown to its clusters' extents.
  double SeenLength(const State& s) const;
  // Records the cluster's extent along the track's axis and grows the box to SeenLength.
  void Grow(State* s, const Cluster& cluster, const Pose2& sensor) const;
  // The velocity [m/s] the updated positions give (a line fit over those within
  // TrackerParams::reacquire_time of the newest), NaN with fewer than 3.
  Eigen::Vector2d UpdatedVelocity(const State& s) const;
  // The velocity [m/s] of the reported positions within TrackerParams::velocity_window of the
  // newest (per axis the median of every two's), NaN with too few.
  Eigen::Vector2d MotionVelocity(const State& s) const;
  // The track as Step returns it: its velocity, and where that says so its heading's sign, the
  // reported positions' motion (TrackerParams::velocity_window).
  Track Reported(const State& s) const;
  void SetCentroid(State* s, const Eigen::Vector2d& c, double t) const;
  static double Lag(const State& s);

  void Predict(State* s, double to_time, Rng& rng) const;
  // Weights the particles by the cluster, resamples them and sets the track's pose from them.
  void Update(State* s, const Cluster& cluster, const ScanContext& scan, const Pose2& sensor, Rng& rng) const;
  void Summarise(State* s, const std::vector<double>* weights) const;
  // A new track on the cluster, or, given `again`, that track born again on it with its id.
  // False where the birth method places nothing.
  bool Birth(const Cluster& cluster, const TrackerFrame& frame, int index, Rng& rng, State* again = nullptr);
  // The track's reported pose searched on the cluster's points (TrackerParams::local_iterations).
  void Refine(State* s, const PreparedPoints& prep, const Cluster& cluster, const ScanContext& scan,
              const Pose2& sensor, Rng& rng) const;
  void Resize(State* s, const Cluster& cluster, const ScanContext& scan, const Pose2& sensor, Rng& rng) const;

  TrackerParams params_;
  EstimatorParams estimator_params_;
  std::unique_ptr<PoseEstimator> birth_;
  GivenSizeLikelihoodFieldEstimator models_;  // the measurement model per box size
  ScalingSeries turn_search_;                  // a birth's turned hypothesis (as the flip check's search)
  ScalingSeries local_;                        // the reported pose's search
  std::vector<State> states_;
  std::vector<State> lost_;  // ended tracks kept for their vehicle's return (TrackerParams::lost_time)
  std::uint64_t next_id_ = 1;
};

}  // namespace velopose::estimator
