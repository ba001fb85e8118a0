#include "velopose/eval/estimate_json.h"

#include <chrono>
#include <cmath>
#include <memory>

#include "velopose/estimator/virtual_scan.h"
#include "velopose/io/input_file.h"

namespace velopose::eval {
namespace {

// JSON has no NaN or Inf: null for them.
nlohmann::json Number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace

estimator::ScanContext VirtualScanContext(const std::vector<Eigen::Vector3f>& obstacle_points,
                                          const Eigen::Vector2d& origin) {
  estimator::ScanContext scan;
  scan.virtual_scan = std::make_shared<estimator::VirtualScan>(
      estimator::BuildVirtualScan(obstacle_points, origin, estimator::VirtualScanParams{}));
  return scan;
}

nlohmann::json EstimateToJson(const estimator::PoseEstimate& e, const std::string& method, double elapsed_ms) {
  nlohmann::json line;
  line["method"] = io::ValidUtf8(method);
  line["status"] = e.ok() ? "ok" : "error";
  line["reason"] = e.ok() ? std::string() : io::ValidUtf8(std::string(estimator::ToString(e.status)) + ": " + e.reason);
  if (e.ok()) {
    line["x"] = Number(e.pose.x);
    line["y"] = Number(e.pose.y);
    line["yaw"] = Number(e.pose.yaw);
    line["score"] = Number(e.score);
    if (e.has_size) {
      line["length"] = Number(e.length);
      line["width"] = Number(e.width);
    }
  }
  line["num_points"] = e.num_points;
  line["num_dropped"] = e.num_dropped;
  line["num_used"] = e.num_used;
  line["checks"] = estimator::CheckNames(e.checks);
  line["elapsed_ms"] = elapsed_ms;
  return line;
}

nlohmann::json EstimateCluster(const estimator::PoseEstimator& est, const estimator::Cluster& cluster,
                               const estimator::ScanContext& scan, std::uint64_t seed) {
  estimator::Rng rng(seed);
  const auto t0 = std::chrono::steady_clock::now();
  const estimator::PoseEstimate e = est.Estimate(cluster, scan, rng);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return EstimateToJson(e, est.name(), ms);
}

}  // namespace velopose::eval
