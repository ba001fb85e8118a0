#pragma once
// The tracker on a user's own sequence (`velopose track`): per scan the ground removed, the
// obstacle points grouped by Euclidean clustering, the clusters a vehicle could be kept (their
// footprint and height), the sensor's motion registered from the obstacles (ego_motion.h), and
// the tracker (estimator/tracker.h) stepped with them. Or, for clusters the user cut, the
// tracker stepped with those.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "velopose/estimator/params.h"
#include "velopose/estimator/tracker.h"
#include "velopose/eval/ego_motion.h"
#include "velopose/eval/segmentation.h"

namespace velopose::eval {

struct ScanTrackingParams {
  ClusteringParams clustering;
  // A cluster goes to the tracker when its min-area rectangle is at most max_length x max_width
  // [m] and its highest point stands min_height-max_height [m] above the ground (a 12 m bus and
  // 2.55 m of width, with margin; not a wall, a kerb or a tree's crown).
  double max_length = 14.0;
  double max_width = 3.5;
  double min_height = 0.8;
  double max_height = 4.5;
  int min_points = 10;     // and holds at least this many points
  bool ego_motion = true;  // register the sensor's motion from the scans; else it stands at the origin
  EgoMotionParams ego;

  bool Validate(std::string* error) const;  // a message naming the first bad field
};

// One frame's outcome: the sensor's pose (world: the first scan's frame), the clusters found and
// those given to the tracker, the live tracks (world frame).
struct ScanTrackingFrame {
  estimator::Pose2 sensor;
  int clusters = 0;
  int candidates = 0;
  std::vector<estimator::Track> tracks;
};

class ScanTracker {
 public:
  // Throws std::invalid_argument for invalid params (the field named).
  ScanTracker(const ScanTrackingParams& params, const estimator::TrackerParams& tracker,
              const estimator::EstimatorParams& estimator);

  // A full scan (sensor frame, ground included) at `time` [s]; every draw from `rng`. `sensor`:
  // the sensor's pose in the world when known (odometry), else registered (params.ego_motion) or
  // the origin.
  ScanTrackingFrame AddScan(const std::vector<Eigen::Vector3f>& xyz, double time, estimator::Rng& rng,
                            const estimator::Pose2* sensor = nullptr);
  // Clusters already cut (sensor frame, ground excluded; the ground's z under them `ground_z`, NaN
  // when unknown: the lowest point) at `time`, the sensor at the origin.
  ScanTrackingFrame AddClusters(const std::vector<std::vector<Eigen::Vector3f>>& clusters, double ground_z,
                                double time, estimator::Rng& rng);

 private:
  // `ground_z`: the ground's z under the sensor (sensor frame), for the virtual scan's slice.
  ScanTrackingFrame Step(std::vector<estimator::Cluster> clusters, const std::vector<Eigen::Vector3f>& obstacles,
                         double ground_z, const estimator::Pose2& sensor, double time, int found,
                         estimator::Rng& rng);

  ScanTrackingParams params_;
  estimator::Tracker tracker_;
  std::optional<EgoMotion> ego_;
};

}  // namespace velopose::eval
