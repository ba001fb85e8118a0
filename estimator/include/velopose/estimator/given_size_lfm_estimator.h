#pragma once
// Method `lfm-given-size`: the paper's estimator with the vehicle's size a recognition step gives.

#include <map>
#include <memory>
#include <mutex>
#include <utility>

#include "velopose/estimator/lfm_estimator.h"

namespace velopose::estimator {

// Method `lfm-given-size`: the paper's estimator with the L x W a recognition step gives
// (Cluster::length, width) instead of the fixed 4.8 x 1.8 m: Algorithm 1 as published, which
// takes L as input. Separates the pose error from the size error; without a size the answer is
// Status::kError. One LikelihoodFieldEstimator per size seen (to the millimetre), built on first
// use (~0.1 s) and kept; thread-safe.
class GivenSizeLikelihoodFieldEstimator final : public PoseEstimator {
 public:
  explicit GivenSizeLikelihoodFieldEstimator(const EstimatorParams& params);
  std::string name() const override { return "lfm-given-size"; }
  // The estimator for an L x W box (to the millimetre), built on first use and kept; thread-safe.
  // The tracker scores its particles with it.
  const LikelihoodFieldEstimator& ForSize(double length, double width) const;

 protected:
  // The size is checked before the points: no point rule, the size's estimator prepares them.
  PoseEstimate DoEstimate(const Cluster& cluster, const ScanContext& scan, Rng& rng) const override;

 private:
  EstimatorParams params_;
  mutable std::mutex mutex_;
  mutable std::map<std::pair<long, long>, std::unique_ptr<LikelihoodFieldEstimator>> per_size_;
};

}  // namespace velopose::estimator
