#pragma once
// Method `lfm-sized`: the paper's estimator with the vehicle's size chosen among size classes.

#include <memory>
#include <optional>
#include <vector>

#include "velopose/estimator/lfm_estimator.h"

namespace velopose::estimator {

// Method `lfm-sized`: the paper's estimator once per size class (params.h, SizeClassParams); of
// the classes that explain the points, the one the height evidence favours most per area (the
// smallest when heights do not tell). Reports the class's L x W as the size.
class SizedLikelihoodFieldEstimator final : public PoseEstimator {
 public:
  explicit SizedLikelihoodFieldEstimator(const EstimatorParams& params);
  std::string name() const override { return "lfm-sized"; }

 protected:
  std::optional<PointRule> point_rule() const override;
  PoseEstimate EstimateFromPoints(const Cluster& cluster, const ScanContext& scan, const PreparedPoints& points,
                                  Rng& rng) const override;

 private:
  EstimatorParams params_;
  std::vector<std::unique_ptr<LikelihoodFieldEstimator>> per_class_;  // smallest area first
  std::vector<SizeClass> classes_;                                     // the same order
};

}  // namespace velopose::estimator
