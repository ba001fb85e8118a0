#pragma once
// The sensor's motion from its scans alone, for sequences that come without the ego's poses (the
// shared KITTI tracking sequence has no oxts): each scan's obstacle points (the ground removed)
// registered onto the previous scan's by a 2D ICP in (x, y, yaw), the motions chained.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "velopose/estimator/types.h"

namespace velopose::eval {

struct EgoMotionParams {
  double voxel = 0.25;          // [m], the points are merged per xy cell of this size (centroids)
  double max_range = 40.0;      // [m], farther points are left out (sparse, and far walls move least)
  double min_z = -1.5;          // [m], sensor frame: the obstacle points kept lie between
  double max_z = 1.5;           // min_z and max_z (poles, walls, parked cars; not tree tops)
  double max_distance = 1.5;    // [m], correspondences within this at the first iteration,
  double final_distance = 0.3;  // shrinking to this by the last
  int iterations = 40;          // per pair of scans
  int min_inliers = 50;         // fewer correspondences: the pair keeps its guess

  // A message naming the first bad field (EgoMotionParams::...), else true.
  bool Validate(std::string* error) const;
};

// One pair's registration: `motion` is the current sensor's pose in the previous sensor's
// frame; `inliers` the correspondences of the last iteration, `rms` their distance [m].
struct Registration {
  estimator::Pose2 motion;
  std::size_t inliers = 0;
  double rms = 0.0;
  bool converged = false;  // enough correspondences; else `motion` is the guess
};

// The 2D ICP of `current` (obstacle points, sensor frame) onto `previous`, from `guess`.
Registration RegisterScans(const std::vector<Eigen::Vector3f>& previous, const std::vector<Eigen::Vector3f>& current,
                           const estimator::Pose2& guess, const EgoMotionParams& params);

// The sensor's poses along a sequence, the first scan's frame the world: scans[k]'s pose is
// poses[k - 1] composed with its registration onto scans[k - 1], each pair guessed from the
// pair before (constant velocity).
class EgoMotion {
 public:
  explicit EgoMotion(const EgoMotionParams& params);  // throws std::invalid_argument on bad params
  // The next scan's obstacle points; returns its pose.
  estimator::Pose2 Add(const std::vector<Eigen::Vector3f>& obstacles);
  const std::vector<estimator::Pose2>& poses() const { return poses_; }
  const std::vector<Registration>& registrations() const { return registrations_; }  // one per scan after the first

 private:
  EgoMotionParams params_;
  std::vector<Eigen::Vector3f> previous_;
  std::vector<estimator::Pose2> poses_;
  std::vector<Registration> registrations_;
};

}  // namespace velopose::eval
