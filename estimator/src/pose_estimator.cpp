#include "velopose/estimator/pose_estimator.h"

#include <stdexcept>

#include "velopose/estimator/lfm_estimator.h"

namespace velopose::estimator {

std::vector<std::string> EstimatorNames() { return {"lfm"}; }

std::unique_ptr<PoseEstimator> CreateEstimator(const std::string& method, const EstimatorParams& params,
                                               std::string* error) {
  if (!params.Validate(error)) return nullptr;
  if (method == "lfm") return std::make_unique<LikelihoodFieldEstimator>(params);
  if (error != nullptr) {
    *error = "unknown method '" + method + "' (known:";
    for (const std::string& n : EstimatorNames()) *error += " " + n;
    *error += ")";
  }
  return nullptr;
}

}  // namespace velopose::estimator
