#include "velopose/estimator/pose_estimator.h"

#include <chrono>
#include <mutex>
#include <utility>
#include <stdexcept>

#include "velopose/estimator/lfm_estimator.h"
#include "velopose/estimator/lshape_estimator.h"
#include "velopose/estimator/petrovskaya_estimator.h"

namespace velopose::estimator {

PoseEstimate PoseEstimator::Guarded(const Cluster& cluster, const std::function<PoseEstimate()>& body) const {
  const auto t0 = std::chrono::steady_clock::now();
  PoseEstimate e;
  try {
    e = body();
  } catch (const std::exception& ex) {
    e = PoseEstimate{};
    e.status = Status::kError;
    e.reason = std::string("estimation failed: ") + ex.what();
  }
  e.num_points = cluster.points.size();
  e.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return e;
}

PoseEstimate PoseEstimator::Estimate(const Cluster& cluster, const ScanContext& scan, Rng& rng) const {
  const std::optional<PointRule> rule = point_rule();
  std::optional<PreparedPoints> prep;
  PoseEstimate e = Guarded(cluster, [&] {
    if (!rule) return DoEstimate(cluster, scan, rng);
    prep = PreparePoints(cluster, *rule);
    if (prep->num_valid >= rule->min_points) return EstimateFromPoints(cluster, scan, *prep, rng);
    PoseEstimate few;
    few.status = Status::kTooFewPoints;
    few.reason = TooFewPointsReason(*prep, rule->min_points);
    return few;
  });
  if (prep) {
    e.num_dropped = prep->num_dropped;
    e.num_used = prep->points.size();
  }
  return e;
}

PoseEstimate PoseEstimator::DoEstimate(const Cluster& /*cluster*/, const ScanContext& /*scan*/, Rng& /*rng*/) const {
  throw std::logic_error(name() + " implements neither DoEstimate nor EstimateFromPoints");
}

PoseEstimate PoseEstimator::EstimateFromPoints(const Cluster& /*cluster*/, const ScanContext& /*scan*/,
                                               const PreparedPoints& /*points*/, Rng& /*rng*/) const {
  throw std::logic_error(name() + " gives a point rule but implements no EstimateFromPoints");
}

namespace {

template <typename Method>
std::pair<std::string, EstimatorFactory> BuiltIn(const std::string& name) {
  return {name, [](const EstimatorParams& params) -> std::unique_ptr<PoseEstimator> {
            return std::make_unique<Method>(params);
          }};
}

// The methods by name: the built-in ones first, in a stable order, then the registered ones in
// the order of registration.
struct Registry {
  std::mutex mutex;
  std::vector<std::pair<std::string, EstimatorFactory>> methods{
      BuiltIn<LikelihoodFieldEstimator>("lfm"),
      BuiltIn<SizedLikelihoodFieldEstimator>("lfm-sized"),
      BuiltIn<GivenSizeLikelihoodFieldEstimator>("lfm-given-size"),
      BuiltIn<PetrovskayaEstimator>("petrovskaya"),
      BuiltIn<LShapeEstimator>("lshape"),
      BuiltIn<CorrectedLShapeEstimator>("lshape-corrected"),
      BuiltIn<MinAreaEstimator>("minarea"),
      BuiltIn<PcaBoxEstimator>("pca"),
  };
};

Registry& TheRegistry() {
  static Registry r;  // constructed on first use: safe from other translation units' initialisers
  return r;
}

}  // namespace

bool RegisterEstimator(const std::string& name, EstimatorFactory factory) {
  if (name.empty() || name.rfind("exec:", 0) == 0 || !factory) return false;
  Registry& r = TheRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);
  for (const auto& [n, f] : r.methods) {
    if (n == name) return false;
  }
  r.methods.emplace_back(name, std::move(factory));
  return true;
}

std::vector<std::string> EstimatorNames() {
  std::vector<std::string> names;
  Registry& r = TheRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);
  for (const auto& [n, f] : r.methods) names.push_back(n);
  return names;
}

std::unique_ptr<PoseEstimator> CreateEstimator(const std::string& method, const EstimatorParams& params,
                                               std::string* error) {
  if (!params.Validate(error)) return nullptr;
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
