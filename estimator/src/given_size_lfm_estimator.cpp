#include "velopose/estimator/given_size_lfm_estimator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace velopose::estimator {

namespace {

// The size class whose footprint is nearest to length x width (the squared logs of the ratios
// summed): the recognition that gave the size tells the kind of vehicle too.
const SizeClass& NearestClass(const std::vector<SizeClass>& classes, double length, double width) {
  std::size_t best = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < classes.size(); ++k) {
    const double dl = std::log(length / classes[k].length), dw = std::log(width / classes[k].width);
    if (dl * dl + dw * dw < best_d) {
      best_d = dl * dl + dw * dw;
      best = k;
    }
  }
  return classes[best];
}

}  // namespace

GivenSizeLikelihoodFieldEstimator::GivenSizeLikelihoodFieldEstimator(const EstimatorParams& params)
    : params_(params) {
  std::string error;
  if (!params_.Validate(&error)) throw std::invalid_argument(error);
}

const LikelihoodFieldEstimator& GivenSizeLikelihoodFieldEstimator::ForSize(double length, double width) const {
  const std::pair<long, long> key{std::lround(length * 1000.0), std::lround(width * 1000.0)};
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = per_size_.find(key);
  if (it == per_size_.end()) {
    EstimatorParams p = params_;
    p.model.length = static_cast<double>(key.first) / 1000.0;
    p.model.width = static_cast<double>(key.second) / 1000.0;
    p.model.visible_band = std::min(p.model.visible_band, p.model.width);
    p.model.raked_front = NearestClass(params_.size_classes.classes, p.model.length, p.model.width).raked_front;
    it = per_size_.emplace(key, std::make_unique<LikelihoodFieldEstimator>(p)).first;
  }
  return *it->second;
}

PoseEstimate GivenSizeLikelihoodFieldEstimator::DoEstimate(const Cluster& cluster, const ScanContext& scan, Rng& rng) const {
  // Sizes a vehicle can have: 0.5-30 m long, 0.3-5 m wide, length the longer side.
  if (!(cluster.length >= 0.5 && cluster.length <= 30.0 && cluster.width >= 0.3 && cluster.width <= 5.0 &&
        cluster.width <= cluster.length)) {
    PoseEstimate e;
    e.status = Status::kError;
    e.reason = std::isfinite(cluster.length) || std::isfinite(cluster.width)
                   ? "needs a vehicle size with 0.5 <= length <= 30 m, 0.3 <= width <= 5 m, width <= length"
                   : "needs the vehicle's size from a recognition step (Cluster::length, Cluster::width)";
    return e;
  }
  const LikelihoodFieldEstimator& est = ForSize(cluster.length, cluster.width);
  PoseEstimate e = est.Estimate(cluster, scan, rng);
  e.has_size = true;
  e.length = est.params().model.length;
  e.width = est.params().model.width;
  return e;
}

}  // namespace velopose::estimator
