#include "velopose/estimator/pose_estimator.h"

#include <algorithm>
#include <chrono>
#include <mutex>
#include <utility>
#include <stdexcept>

#include "velopose/estimator/lfm_estimator.h"
#include "velopose/estimator/lshape_estimator.h"
#include "velopose/estimator/petrovskaya_estimator.h"

namespace velopose::estimator {

PoseEstimate PoseEstimator::Estimate(const Cluster& cluster, Rng& rng) const {
  const auto t0 = std::chrono::steady_clock::now();
  PoseEstimate e;
  try {
    e = DoEstimate(cluster, rng);
  } catch (const std::exception& ex) {
    e = PoseEstimate{};
    e.status = Status::kError;
    e.reason = std::string("estimation failed: ") + ex.what();
  }
  e.num_points = cluster.points.size();
  e.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return e;
}

namespace {

std::vector<std::string> BuiltInNames() { return {"lfm", "lfm-sized", "lfm-given-size", "petrovskaya", "lshape", "lshape-corrected", "minarea", "pca"}; }

struct Registry {
  std::mutex mutex;
  std::vector<std::pair<std::string, EstimatorFactory>> methods;
};

Registry& TheRegistry() {
  static Registry r;  // constructed on first use: safe from other translation units' initialisers
  return r;
}

}  // namespace

bool RegisterEstimator(const std::string& name, EstimatorFactory factory) {
  if (name.empty() || name.rfind("exec:", 0) == 0 || !factory) return false;
  const std::vector<std::string> built_in = BuiltInNames();
  if (std::find(built_in.begin(), built_in.end(), name) != built_in.end()) return false;
  Registry& r = TheRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);
  for (const auto& [n, f] : r.methods) {
    if (n == name) return false;
  }
  r.methods.emplace_back(name, std::move(factory));
  return true;
}

std::vector<std::string> EstimatorNames() {
  std::vector<std::string> names = BuiltInNames();
  Registry& r = TheRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);
  for (const auto& [n, f] : r.methods) names.push_back(n);
  return names;
}

std::unique_ptr<PoseEstimator> CreateEstimator(const std::string& method, const EstimatorParams& params,
                                               std::string* error) {
  if (!params.Validate(error)) return nullptr;
  if (method == "lfm") return std::make_unique<LikelihoodFieldEstimator>(params);
  if (method == "lfm-sized") return std::make_unique<SizedLikelihoodFieldEstimator>(params);
  if (method == "lfm-given-size") return std::make_unique<GivenSizeLikelihoodFieldEstimator>(params);
  if (method == "petrovskaya") return std::make_unique<PetrovskayaEstimator>(params);
  if (method == "lshape") return std::make_unique<LShapeEstimator>(params);
  if (method == "lshape-corrected") return std::make_unique<CorrectedLShapeEstimator>(params);
  if (method == "minarea") return std::make_unique<MinAreaEstimator>(params);
  if (method == "pca") return std::make_unique<PcaBoxEstimator>(params);
  {
    EstimatorFactory factory;
    {
      Registry& r = TheRegistry();
      std::lock_guard<std::mutex> lock(r.mutex);
      for (const auto& [n, f] : r.methods) {
        if (n == method) factory = f;
      }
    }
    if (factory) {
      std::unique_ptr<PoseEstimator> e = factory(params);
      if (!e && error != nullptr) *error = "method '" + method + "': its factory made nothing";
      return e;
    }
  }
  if (error != nullptr) {
    *error = "unknown method '" + method + "' (known:";
    for (const std::string& n : EstimatorNames()) *error += " " + n;
    *error += ")";
  }
  return nullptr;
}

}  // namespace velopose::estimator
