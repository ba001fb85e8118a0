// velopose-synthetic-accuracy [PARAMS.yaml ...]: the estimator (method lfm) over the synthetic
// grid of the tests (tests/support/synthetic_cluster.h: 864 ideal 4.8 x 1.8 x 1.5 m boxes at
// 5-40 m, 2 cm range noise), one Markdown table row per parameter file ("defaults" if none).
// docs/estimator.md and docs/results.md quote its output.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "support/stats.h"
#include "support/synthetic_cluster.h"
#include "velopose/estimator/lfm_estimator.h"
#include "velopose/io/estimator_params_yaml.h"

using namespace velopose;
using namespace velopose::estimator;

using synthetic::Mean;
using synthetic::Quantile;

int main(int argc, char** argv) {
  std::vector<std::string> files(argv + 1, argv + argc);
  if (files.empty()) files.push_back("");
  const std::vector<synthetic::BoxTarget> targets = synthetic::TargetGrid();
  std::vector<Cluster> clusters;
  Rng scan_rng(7);
  for (const auto& t : targets) clusters.push_back(synthetic::SyntheticCluster(t, {}, scan_rng));
  std::printf("| parameters | position mean / median / p95 (m) | orientation mean / median / p95 (deg) | "
              "under 5 deg | flips (> 45 deg) | ms per estimate (median) |\n|---|---|---|---|---|---|\n");
  for (const std::string& file : files) {
    EstimatorParams params;
    try {
      if (!file.empty()) params = io::LoadEstimatorParams(file);
    } catch (const io::InputError& e) {
      std::fprintf(stderr, "%s\n", e.what());
      return 2;
    }
    const LikelihoodFieldEstimator est(params);
    std::vector<double> pos, deg, ms;
    for (std::size_t i = 0; i < targets.size(); ++i) {
      Rng rng(100 + i);
      const auto t0 = std::chrono::steady_clock::now();
      const PoseEstimate e = est.Estimate(clusters[i], rng);
      ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      const Pose2& truth = targets[i].pose;
      pos.push_back(e.ok() ? std::hypot(e.pose.x - truth.x, e.pose.y - truth.y) : INFINITY);
      deg.push_back(e.ok() ? OrientationError(e.pose.yaw, truth.yaw) * 180 / M_PI : 90.0);
    }
    const double under5 = std::count_if(deg.begin(), deg.end(), [](double d) { return d < 5; }) * 100.0 / deg.size();
    const auto flips = std::count_if(deg.begin(), deg.end(), [](double d) { return d > 45; });
    std::printf("| %s | %.3f / %.3f / %.3f | %.2f / %.2f / %.2f | %.1f %% | %ld of %zu | %.2f |\n",
                file.empty() ? "defaults" : file.c_str(), Mean(pos), Quantile(pos, 0.5), Quantile(pos, 0.95), Mean(deg),
                Quantile(deg, 0.5), Quantile(deg, 0.95), under5, static_cast<long>(flips), deg.size(),
                Quantile(ms, 0.5));
    std::fflush(stdout);
  }
  return 0;
}
