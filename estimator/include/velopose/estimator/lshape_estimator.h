#pragma once
// The rivals that fit a free-size rectangle to the points alone: search-based L-shape fitting
// (method `lshape`), the same with a size prior per vehicle class (`lshape-corrected`) and the
// bare min-area rectangle (`minarea`). None needs a seed, a fixed model size or the virtual
// scan; all report the size (has_size), yaw along the side they call the length.

#include <optional>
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
  double theta = 0.0;        // [rad], the best heading (of the sweep and its refinement), in [0, pi/2)
  double score = 0.0;        // the criterion's value at theta (larger is better)
  std::size_t angles = 0;    // headings scored
};

// X. Zhang, W. Xu, C. Dong, J. Dolan, "Efficient L-Shape Fitting for Vehicle Detection Using
// Laser Scanners", IEEE IV 2017, Algorithm 1 (search-based rectangle fitting) with the criterion
// of Algorithm 2 (area), 3 (closeness) or 4 (variance), and the golden-section refinement of
// LShapeParams::refine. `points` (the ground-plane projection) must not be empty.
LShapeFit FitLShape(const PointsXY& points, const LShapeParams& params);

// The cluster's outline as a 2D laser scanner would see it from `sensor`: per bearing bin of
// `bin_deg` degrees, the point nearest the sensor in xy (one per bin that holds any; in bearing
// order). Points over the vehicle (roof, bonnet, through the glass) and its far side lie behind
// the near faces at the same bearing and drop out. bin_deg <= 0 returns the points.
PointsXY OutlinePoints(const PointsXY& points, const Eigen::Vector2d& sensor, double bin_deg);

// What the L-shape methods fit: the heading by FitLShape on OutlinePoints (LShapeParams::
// outline_bin_deg; on every point when it is 0 or the outline has fewer than 3 points), the
// rectangle at that heading holding every point. `points` must not be empty.
LShapeFit FitLShapeSeenFrom(const PointsXY& points, const Eigen::Vector2d& sensor, const LShapeParams& params);

// What CorrectSize did (SizePriorParams says the rule).
struct SizeCorrection {
  // Index into SizePriorParams::classes: the class that told the axes apart, else the first that
  // admits the box; -1 when none admits it.
  int vehicle_class = -1;
  bool corrected = false;      // false: the axes could not be told apart, the box is unchanged
  bool turned = false;         // the length is the fitted box's shorter side: yaw turned by 90 degrees
  Pose2 pose;                  // yaw along the length, in (-pi/2, pi/2]
  double length = 0.0, width = 0.0;  // [m]
};

// The size prior of `lshape-corrected` applied to a fitted box (centre and yaw along `length`,
// `width` across) seen from `sensor`.
SizeCorrection CorrectSize(const Pose2& pose, double length, double width, const Eigen::Vector2d& sensor,
                           const SizePriorParams& params);

// The points FitLShapeSeenFrom fits the heading to: the outline (LShapeParams::outline_bin_deg)
// unless it is off or holds fewer than outline_min_points, then every point.
PointsXY LShapeHeadingPoints(const PointsXY& points, const Eigen::Vector2d& sensor, const LShapeParams& params);

// The face fit of `lshape-corrected` (FaceFitParams says the rule) of a size-corrected box:
// `face_points` are the points scored (LShapeHeadingPoints), `points` every point (the box's
// extent). Returns the correction with the new heading, centre and size (unchanged when it was
// not corrected or `face_points` is empty); `headings`, when given, the number scored.
SizeCorrection FitVisibleFaces(const PointsXY& face_points, const PointsXY& points, const Eigen::Vector2d& sensor,
                               const SizeCorrection& corrected, const SizePriorParams& prior,
                               const FaceFitParams& params, std::size_t* headings = nullptr);

// The points the rectangle fits (lshape, lshape-corrected, minarea, pca) take: the valid
// points, not voxelised, at least max(min_points, 3) of them.
PointRule RectangleFitPointRule(const EstimatorParams& params);

// Method `lshape`: FitLShapeSeenFrom on the valid points, not voxelised (every return counts, as
// the paper scores laser points), from the cluster's sensor origin. Deterministic; the generator
// is not used.
class LShapeEstimator final : public PoseEstimator {
 public:
  // Throws std::invalid_argument with Validate()'s message for invalid params.
  explicit LShapeEstimator(const EstimatorParams& params);

  std::string name() const override { return "lshape"; }
  bool reads_range_image() const override { return false; }
  const EstimatorParams& params() const { return params_; }

 protected:
  std::optional<PointRule> point_rule() const override { return RectangleFitPointRule(params_); }
  PoseEstimate EstimateFromPoints(const Cluster& cluster, const ScanContext& scan, const PreparedPoints& points,
                                  Rng& rng) const override;

 private:
  EstimatorParams params_;
};

// Method `lshape-corrected`: FitLShape as `lshape`, then CorrectSize from the cluster's sensor
// origin, then FitVisibleFaces on the points the heading was fitted to (for clusters of
// FaceFitParams::min_points or more). Deterministic; the generator is not used.
class CorrectedLShapeEstimator final : public PoseEstimator {
 public:
  // Throws std::invalid_argument with Validate()'s message for invalid params.
  explicit CorrectedLShapeEstimator(const EstimatorParams& params);

  std::string name() const override { return "lshape-corrected"; }
  bool reads_range_image() const override { return false; }
  const EstimatorParams& params() const { return params_; }

 protected:
  std::optional<PointRule> point_rule() const override { return RectangleFitPointRule(params_); }
  PoseEstimate EstimateFromPoints(const Cluster& cluster, const ScanContext& scan, const PreparedPoints& points,
                                  Rng& rng) const override;

 private:
  EstimatorParams params_;
};

// Method `minarea`: the LFM paper's Algorithm 1, line 1 alone (MinAreaRectPose, OpenCV's rotating
// calipers) on the valid, not voxelised points: the baseline the Scaling Series starts from.
// Like the L-shape methods it calls the rectangle's longer side the length (PoseEstimate::length)
// and gives the yaw along it.
class MinAreaEstimator final : public PoseEstimator {
 public:
  // Throws std::invalid_argument with Validate()'s message for invalid params.
  explicit MinAreaEstimator(const EstimatorParams& params);

  std::string name() const override { return "minarea"; }
  bool reads_range_image() const override { return false; }
  const EstimatorParams& params() const { return params_; }

 protected:
  std::optional<PointRule> point_rule() const override { return RectangleFitPointRule(params_); }
  PoseEstimate EstimateFromPoints(const Cluster& cluster, const ScanContext& scan, const PreparedPoints& points,
                                  Rng& rng) const override;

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
  std::optional<PointRule> point_rule() const override { return RectangleFitPointRule(params_); }
  PoseEstimate EstimateFromPoints(const Cluster& cluster, const ScanContext& scan, const PreparedPoints& points,
                                  Rng& rng) const override;

 private:
  EstimatorParams params_;
};

}  // namespace velopose::estimator
