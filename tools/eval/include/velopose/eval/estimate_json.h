#pragma once
// One cluster estimated as `velopose estimate` does it, and the JSON object it prints for it; shared by the command
// line and the Python module (velopose.estimate), so both give the same answer for the same points and seed.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "velopose/estimator/pose_estimator.h"
#include "velopose/estimator/types.h"

namespace velopose::eval {

// The scene of a cluster as `velopose estimate` gives it: the virtual scan of `obstacle_points` (the whole scan's
// non-ground points, or the cluster's own when it is alone) around `origin`, with the default VirtualScanParams; no
// range image.
estimator::ScanContext VirtualScanContext(const std::vector<Eigen::Vector3f>& obstacle_points,
                                          const Eigen::Vector2d& origin);

// The JSON object of estimate `e` by the method named `method`, taking `elapsed_ms` [ms]: method, status (ok|error),
// reason (empty when ok, else "STATUS: REASON"), x, y, yaw, score (when ok; null for a non-finite number), length and
// width (when ok and the method has a size), num_points, num_dropped, num_used, checks (their names), elapsed_ms.
// Text is valid UTF-8 (io::ValidUtf8).
nlohmann::json EstimateToJson(const estimator::PoseEstimate& e, const std::string& method, double elapsed_ms);

// Estimates `cluster` in `scan` with `est` and a generator seeded with `seed`, and returns EstimateToJson of the
// estimate, elapsed_ms the wall time of est.Estimate.
nlohmann::json EstimateCluster(const estimator::PoseEstimator& est, const estimator::Cluster& cluster,
                               const estimator::ScanContext& scan, std::uint64_t seed);

}  // namespace velopose::eval
