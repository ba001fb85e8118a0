#pragma once
// The paper's estimator (method `lfm`): the likelihood-field vehicle model of Section III-A,
// annealed as in III-B, searched by the Scaling Series of Algorithm 1 from the min-area
// rectangle.

#include <map>
#include <memory>
#include <mutex>
#include <utility>
#include <vector>

#include "velopose/estimator/likelihood_field_model.h"
#include "velopose/estimator/point_preparation.h"
#include "velopose/estimator/pose_estimator.h"

namespace velopose::estimator {

class LikelihoodFieldEstimator final : public PoseEstimator {
 public:
  // Throws std::invalid_argument with Validate()'s message for invalid params. Builds the
  // models of every annealing level and, if enabled, their precomputed fields (once; ~0.1 s).
  explicit LikelihoodFieldEstimator(const EstimatorParams& params);

  std::string name() const override { return "lfm"; }

  // DoEstimate with the flip check on or off (params.h, FlipCheckParams); lfm-sized runs its
  // classes without it and checks the class it keeps.
  PoseEstimate EstimateWith(const Cluster& cluster, Rng& rng, bool flip_check) const;

  // Eq. 2 in log form: alpha * sum_i sum_j c_j I(q_i^V, R_j) for `pose` at annealing `level`
  // (0 .. N-1 relaxed, N real), exact (erf) or from the precomputed field.
  double LogLikelihood(const PointsXY& points, const Eigen::Vector2d& sensor_origin, const Pose2& pose, int level,
                       bool exact) const;

  const EstimatorParams& params() const { return params_; }
  const LikelihoodFieldModel& model(int level) const { return models_[level]; }
  int num_levels() const { return static_cast<int>(models_.size()); }
  double alpha() const { return alpha_; }

 protected:
  PoseEstimate DoEstimate(const Cluster& cluster, Rng& rng) const override;

 private:
  // The see-through check (params.h, SeeThroughParams); returns the poses it scored.
  std::size_t SeeThroughShift(const Cluster& cluster, const PointsXY& points, const PoseScorer& score,
                              ScalingSeriesResult* result) const;

  EstimatorParams params_;
  ScalingSeries search_;
  ScalingSeries flip_search_;  // the flip check's second search (params.h, FlipCheckParams)
  double alpha_;
  std::vector<LikelihoodFieldModel> models_;  // one per level
  std::vector<PrecomputedField> fields_;      // one per level when use_precomputed_field
};

// Method `lfm-sized`: the paper's estimator once per size class (params.h, SizeClassParams); of
// the classes that explain the points, the one the height evidence favours most per area (the
// smallest when heights do not tell). Reports the class's L x W as the size.
class SizedLikelihoodFieldEstimator final : public PoseEstimator {
 public:
  explicit SizedLikelihoodFieldEstimator(const EstimatorParams& params);
  std::string name() const override { return "lfm-sized"; }

 protected:
  PoseEstimate DoEstimate(const Cluster& cluster, Rng& rng) const override;

 private:
  EstimatorParams params_;
  std::vector<std::unique_ptr<LikelihoodFieldEstimator>> per_class_;  // smallest area first
  std::vector<SizeClass> classes_;                                     // the same order
};

// Method `lfm-given-size`: the paper's estimator with the L x W a recognition step gives
// (Cluster::length, width) instead of the fixed 4.8 x 1.8 m: Algorithm 1 as published, which
// takes L as input. Separates the pose error from the size error; without a size the answer is
// Status::kError. One LikelihoodFieldEstimator per size seen (to the millimetre), built on first
// use (~0.1 s) and kept; thread-safe.
class GivenSizeLikelihoodFieldEstimator final : public PoseEstimator {
 public:
  explicit GivenSizeLikelihoodFieldEstimator(const EstimatorParams& params);
  std::string name() const override { return "lfm-given-size"; }

 protected:
  PoseEstimate DoEstimate(const Cluster& cluster, Rng& rng) const override;

 private:
  const LikelihoodFieldEstimator& ForSize(double length, double width) const;

  EstimatorParams params_;
  mutable std::mutex mutex_;
  mutable std::map<std::pair<long, long>, std::unique_ptr<LikelihoodFieldEstimator>> per_size_;
};

// Algorithm 1, line 1: the min-area rectangle of the xy points, its yaw along the longer side.
// Returns false for an empty set.
bool MinAreaRectPose(const PointsXY& points, Pose2* pose, double* long_side, double* short_side);

}  // namespace velopose::estimator
