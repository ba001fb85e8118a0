#pragma once
// The paper's estimator (method `lfm`): the likelihood-field vehicle model of Section III-A,
// annealed as in III-B, searched by the Scaling Series of Algorithm 1 from the min-area
// rectangle.

#include <optional>
#include <vector>

#include "velopose/estimator/likelihood_field_model.h"
#include "velopose/estimator/point_preparation.h"
#include "velopose/estimator/pose_estimator.h"

namespace velopose::estimator {

// The points the likelihood-field methods fit: max_abs_coordinate, voxel_size,
// voxel_weight_exponent, max_points and min_points of `params`.
PointRule LikelihoodFieldPointRule(const EstimatorParams& params);

// The flip check's second search (params.h, FlipCheckParams): the search's, within
// flip_check.yaw_radius of the pose turned by 90 degrees.
ScalingSeriesParams FlipSearchParams(const EstimatorParams& params);
// `pose` (a length x width box) moved `along` its length away from the sensor where its width
// side is seen, and `across` it away from the sensor where its length side is seen (Section
// III-A's visibility rule); negative values move towards the sensor.
Pose2 MovedFromTheSidesSeen(const Pose2& pose, const Eigen::Vector2d& sensor_origin, double length, double width,
                            double along, double across);
// Where the flip check's second search starts: `pose` (a length x width box) turned by 90
// degrees and moved so that the faces the sensor sees lie on the turned box's sides (a box
// across a face seen end-on becomes a box behind it).
Pose2 TurnedKeepingTheSidesSeen(const Pose2& pose, const Eigen::Vector2d& sensor_origin, double length, double width);

class LikelihoodFieldEstimator final : public PoseEstimator {
 public:
  // Throws std::invalid_argument with Validate()'s message for invalid params. Builds the
  // models of every annealing level and, if enabled, their precomputed fields (once; ~0.1 s).
  explicit LikelihoodFieldEstimator(const EstimatorParams& params);

  std::string name() const override { return "lfm"; }

  // The estimate from the cluster's points prepared by point_rule(), at least its min_points
  // valid, with the flip check on or off (params.h, FlipCheckParams); lfm-sized runs its
  // classes without it and checks the class it keeps. num_points, num_dropped and num_used are
  // left to the caller.
  PoseEstimate EstimateWith(const Cluster& cluster, const ScanContext& scan, const PreparedPoints& points, Rng& rng,
                            bool flip_check) const;

  // EstimateWith's steps, in order (lfm-sized searches each class, then checks only the one it
  // keeps). Search: Algorithm 1 from the min-area rectangle (lines 1-12), no check.
  ScalingSeriesResult Search(const Cluster& cluster, const PreparedPoints& points, Rng& rng) const;
  // Search's run before its first iteration (Algorithm 1, lines 1-2), to be stepped with
  // ScorerOf; Search is StartSearch stepped to its end.
  ScalingSeriesRun StartSearch(const PreparedPoints& points) const;
  // Eq. 2 of `points` at a pose and annealing level, as the searches score them.
  PoseScorer ScorerOf(const Cluster& cluster, const PreparedPoints& points) const;
  // The flip check (params.h, FlipCheckParams) on a search's answer `r`, drawing from `rng` as the
  // search left it: false when it cannot run (no virtual scan in `scan`); `turned` says whether
  // it replaced `r`. Adds the poses it scored to `evaluated`.
  bool FlipCheck(const Cluster& cluster, const ScanContext& scan, const PreparedPoints& points, Rng& rng,
                 ScalingSeriesResult* r, bool* turned, std::size_t* evaluated) const;
  // The see-through check on `r` (when the scan has a range image and the cluster its ground),
  // then, for a model with a raked front, the front check (params.h, FrontCheckParams), then
  // the estimate: `evaluated` plus the poses the checks scored, `checks` plus their bits.
  PoseEstimate Finish(const Cluster& cluster, const ScanContext& scan, const PreparedPoints& points,
                      ScalingSeriesResult r, std::size_t evaluated, std::uint32_t checks) const;

  // Eq. 2 in log form: alpha * sum_i sum_j c_j I(q_i^V, R_j) for `pose` at annealing `level`
  // (0 .. N-1 relaxed, N real), exact (erf) or from the precomputed field.
  double LogLikelihood(const PointsXY& points, const Eigen::Vector2d& sensor_origin, const Pose2& pose, int level,
                       bool exact) const;

  const EstimatorParams& params() const { return params_; }
  const LikelihoodFieldModel& model(int level) const { return models_[level]; }
  int num_levels() const { return static_cast<int>(models_.size()); }
  double alpha() const { return alpha_; }

 protected:
  std::optional<PointRule> point_rule() const override { return LikelihoodFieldPointRule(params_); }
  PoseEstimate EstimateFromPoints(const Cluster& cluster, const ScanContext& scan, const PreparedPoints& points,
                                  Rng& rng) const override;

 private:
  // The front check (params.h, FrontCheckParams) on `pose`: false when it cannot run.
  bool FrontShift(const Cluster& cluster, const RangeImage& image, Pose2* pose) const;
  // The see-through check (params.h, SeeThroughParams); returns the poses it scored.
  std::size_t SeeThroughShift(const Cluster& cluster, const RangeImage& image, const PointsXY& points,
                              const PoseScorer& score, ScalingSeriesResult* result) const;

  EstimatorParams params_;
  ScalingSeries search_;
  ScalingSeries flip_search_;  // the flip check's second search (params.h, FlipCheckParams)
  double alpha_;
  std::vector<LikelihoodFieldModel> models_;  // one per level
  std::vector<PrecomputedField> fields_;      // one per level when use_precomputed_field
};

// Algorithm 1, line 1: the min-area rectangle of the xy points, its yaw along the longer side.
// Returns false for an empty set.
bool MinAreaRectPose(const PointsXY& points, Pose2* pose, double* long_side, double* short_side);

}  // namespace velopose::estimator

// The paper's estimator with the vehicle's size estimated or given: one include gives all three.
#include "velopose/estimator/given_size_lfm_estimator.h"
#include "velopose/estimator/sized_lfm_estimator.h"
