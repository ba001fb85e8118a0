#pragma once
// The rivals that fit a free-size rectangle to the points alone: search-based L-shape fitting
// (method `lshape`) and the bare min-area rectangle (method `minarea`). Neither needs a seed, a
// fixed model size or the virtual scan; both report the fitted size (has_size).

#include <string>

#include "velopose/estimator/point_preparation.h"
#include "velopose/estimator/pose_estimator.h"

namespace velopose::estimator {

// One rectangle fitted by the L-shape search: what LShapeEstimator reports, exposed so tests
// can check a criterion's choice without the estimator's bookkeeping.
struct LShapeFit {
  Pose2 pose;                // rectangle centre, yaw along the longer side in (-pi/2, pi/2]
  double length = 0.0;       // [m], the longer side
  double width = 0.0;        // [m], the shorter side (0 for collinear points)
  double theta = 0.0;        // [rad], the best heading of the sweep, in [0, pi/2)
  double score = 0.0;        // the criterion's value at theta (larger is better)
  std::size_t angles = 0;    // headings scored
};

// X. Zhang, W. Xu, C. Dong, J. Dolan, "Efficient L-Shape Fitting for Vehicle Detection Using
// Laser Scanners", IEEE IV 2017, Algorithm 1 (search-based rectangle fitting) with the criterion
// of Algorithm 2 (area), 3 (closeness) or 4 (variance). `points` must not be empty.
LShapeFit FitLShape(const PointsXY& points, const LShapeParams& params);

// Method `lshape`: FitLShape on the valid points, not voxelised (every return counts, as the
// paper scores laser points). Deterministic; the generator is not used.
class LShapeEstimator final : public PoseEstimator {
 public:
  // Throws std::invalid_argument with Validate()'s message for invalid params.
  explicit LShapeEstimator(const EstimatorParams& params);

  std::string name() const override { return "lshape"; }
  bool reads_range_image() const override { return false; }
  const EstimatorParams& params() const { return params_; }

 protected:
  PoseEstimate DoEstimate(const Cluster& cluster, Rng& rng) const override;

 private:
  EstimatorParams params_;
};

// Method `minarea`: the LFM paper's Algorithm 1, line 1 alone (MinAreaRectPose, OpenCV's rotating
// calipers) on the valid, not voxelised points: the baseline the Scaling Series starts from.
class MinAreaEstimator final : public PoseEstimator {
 public:
  // Throws std::invalid_argument with Validate()'s message for invalid params.
  explicit MinAreaEstimator(const EstimatorParams& params);

  std::string name() const override { return "minarea"; }
  bool reads_range_image() const override { return false; }
  const EstimatorParams& params() const { return params_; }

 protected:
  PoseEstimate DoEstimate(const Cluster& cluster, Rng& rng) const override;

 private:
  EstimatorParams params_;
};

// Method `pca`: the rectangle along the principal axes of the xy points (the eigenvectors of
// their covariance, in double), sized by the points' extent along them: the simplest box fit,
// and the reference the exec: protocol's Python example re-implements
// (tools/examples/pca_estimator.py), so a test can check the two agree.
class PcaBoxEstimator final : public PoseEstimator {
 public:
  explicit PcaBoxEstimator(const EstimatorParams& params);
  std::string name() const override { return "pca"; }
  bool reads_range_image() const override { return false; }

 protected:
  PoseEstimate DoEstimate(const Cluster& cluster, Rng& rng) const override;

 private:
  EstimatorParams params_;
};

}  // namespace velopose::estimator
