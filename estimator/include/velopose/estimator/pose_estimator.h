#pragma once
// The interface every pose estimator shares (the paper's method and the ones it is compared
// against), and the factory that names them for `--method`.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "velopose/estimator/params.h"
#include "velopose/estimator/point_preparation.h"
#include "velopose/estimator/scaling_series.h"
#include "velopose/estimator/types.h"

namespace velopose::estimator {

// Callers call Estimate, which times the method, fills num_points and turns an exception into
// Status::kError, so every method reports alike. A method implements either DoEstimate (it
// takes the cluster as given) or point_rule and EstimateFromPoints: Estimate then prepares the
// cluster's points by the rule, fills num_dropped and num_used, answers Status::kTooFewPoints
// below the rule's min_points, and hands the prepared points to EstimateFromPoints.
class PoseEstimator {
 public:
  virtual ~PoseEstimator() = default;
  // The name `--method` selects it by.
  virtual std::string name() const = 0;
  // Whether DoEstimate may read ScanContext::range_image (a caller can skip building one when
  // no method does). True unless a method says otherwise: a plugin's may.
  virtual bool reads_range_image() const { return true; }
  // Estimates the pose of the vehicle whose points are `cluster`, in the scan `scan` tells of.
  // Never throws for bad points: empty, degenerate or non-finite input gives a status and a
  // reason. Every random draw comes from `rng`: the same generator state and input give the same
  // estimate, bit for bit (`seconds` aside).
  PoseEstimate Estimate(const Cluster& cluster, const ScanContext& scan, Rng& rng) const;
  // The same for a cluster alone (no virtual scan, no range image).
  PoseEstimate Estimate(const Cluster& cluster, Rng& rng) const { return Estimate(cluster, ScanContext{}, rng); }

 protected:
  // The rule for the points the method fits; none (the default) leaves the cluster to DoEstimate.
  virtual std::optional<PointRule> point_rule() const { return std::nullopt; }
  // The estimate from the cluster as given (a method without a point rule). The default throws
  // std::logic_error.
  virtual PoseEstimate DoEstimate(const Cluster& cluster, const ScanContext& scan, Rng& rng) const;
  // The estimate from `points`, the cluster's points prepared by point_rule(), at least its
  // min_points valid (a method with a point rule). The default throws std::logic_error.
  virtual PoseEstimate EstimateFromPoints(const Cluster& cluster, const ScanContext& scan,
                                          const PreparedPoints& points, Rng& rng) const;
  // What Estimate does around a method's answer `body()`, for a subclass that offers another
  // entry point: the wall time in `seconds`, num_points, an exception turned into kError.
  PoseEstimate Guarded(const Cluster& cluster, const std::function<PoseEstimate()>& body) const;
};

// Makes a user's estimator from the parameters (which it may ignore).
using EstimatorFactory = std::function<std::unique_ptr<PoseEstimator>(const EstimatorParams&)>;

// Adds a method under `name` for CreateEstimator and EstimatorNames, e.g. from a static
// initialiser in the user's code (docs/exec-protocol.md, "In C++"):
//   static const bool registered = velopose::estimator::RegisterEstimator(
//       "mine", [](const velopose::estimator::EstimatorParams&) { return std::make_unique<Mine>(); });
// Returns false (and registers nothing) for an empty name, one that starts with "exec:", or one
// already taken. Thread-safe.
bool RegisterEstimator(const std::string& name, EstimatorFactory factory);

// The methods CreateEstimator knows: the built-in ones in a stable order, then the registered
// ones in the order of registration.
std::vector<std::string> EstimatorNames();

// Makes the estimator called `method` with `params` (validated here). Returns nullptr and sets
// `error` for an unknown name or invalid parameters.
std::unique_ptr<PoseEstimator> CreateEstimator(const std::string& method, const EstimatorParams& params,
                                               std::string* error);

}  // namespace velopose::estimator
