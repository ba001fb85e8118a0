// The paper's estimator end to end on synthetic clusters: accuracy, exact vs precomputed field,
// determinism, bad input.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "support/synthetic_cluster.h"
#include "velopose/estimator/lfm_estimator.h"

namespace velopose::estimator {
namespace {

using synthetic::BoxTarget;
using synthetic::SyntheticCluster;
using synthetic::SyntheticScanParams;

double Percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::min<double>(v.size() - 1, std::floor(q * (v.size() - 1) + 0.5)))];
}

// A grid of targets: ranges 5..40 m, bearings all round, headings all round (not aligned with
// the bearing grid, so end-on and broadside views both occur).
std::vector<BoxTarget> TargetGrid() {
  std::vector<BoxTarget> targets;
  int k = 0;
  for (double range : {5.0, 7.5, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0}) {
    for (int b = 0; b < 8; ++b) {
      const double bearing = b * M_PI / 4 + 0.1 * range;
      for (int h = 0; h < 12; ++h, ++k) {
        BoxTarget t;
        t.pose = {range * std::cos(bearing), range * std::sin(bearing), WrapHalfPi(h * M_PI / 12 + 0.05 * b)};
        targets.push_back(t);
      }
    }
  }
  return targets;
}

struct Errors {
  std::vector<double> position, orientation_deg;
};

Errors RunGrid(const LikelihoodFieldEstimator& est, const std::vector<BoxTarget>& targets, std::uint64_t seed) {
  Errors e;
  Rng scan_rng(seed);
  for (std::size_t i = 0; i < targets.size(); ++i) {
    SyntheticScanParams sp;
    sp.roof = getenv("NOROOF") == nullptr;
    const Cluster cluster = SyntheticCluster(targets[i], sp, scan_rng);
    Rng rng(seed + i);
    const PoseEstimate r = est.Estimate(cluster, rng);
    EXPECT_TRUE(r.ok()) << r.reason;
    e.position.push_back(std::hypot(r.pose.x - targets[i].pose.x, r.pose.y - targets[i].pose.y));
    e.orientation_deg.push_back(OrientationError(r.pose.yaw, targets[i].pose.yaw) * 180 / M_PI);
    if (getenv("DUMP")) {
      const auto& t = targets[i].pose;
      const double rel = OrientationError(t.yaw, std::atan2(t.y, t.x)) * 180 / M_PI;
      std::printf("DUMP range %.1f rel %.1f n %zu used %zu pos %.3f deg %.2f radial %.3f tangential %.3f\n", std::hypot(t.x, t.y), rel,
                  r.num_points, r.num_used, e.position.back(), e.orientation_deg.back(),
                  ((r.pose.x - t.x) * t.x + (r.pose.y - t.y) * t.y) / std::hypot(t.x, t.y),
                  (-(r.pose.x - t.x) * t.y + (r.pose.y - t.y) * t.x) / std::hypot(t.x, t.y));
    }
  }
  return e;
}

double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / v.size();
}

TEST(LfmEstimator, RecoversKnownPosesOnSyntheticClusters) {
  EstimatorParams params;
  if (getenv("CIN")) params.model.c_inside = atof(getenv("CIN"));
  if (getenv("GAP")) params.model.hidden_edge_gap = atof(getenv("GAP"));
  if (getenv("WEXP")) params.voxel_weight_exponent = atof(getenv("WEXP"));
  if (getenv("SIG")) params.model.sigma = atof(getenv("SIG"));
  if (getenv("M")) params.search.particles_per_neighbourhood = atoi(getenv("M"));
  if (getenv("VOX")) params.voxel_size = atof(getenv("VOX"));
  if (getenv("ALPHA")) params.model.alpha = atof(getenv("ALPHA"));
  const LikelihoodFieldEstimator est(params);
  const Errors e = RunGrid(est, TargetGrid(), 7);
  const double p95_pos = Percentile(e.position, 0.95), p95_deg = Percentile(e.orientation_deg, 0.95);
  std::printf("n=%zu position mean %.3f p95 %.3f max %.3f m; orientation mean %.2f p95 %.2f max %.1f deg\n",
              e.position.size(), Mean(e.position), p95_pos, *std::max_element(e.position.begin(), e.position.end()),
              Mean(e.orientation_deg), p95_deg, *std::max_element(e.orientation_deg.begin(), e.orientation_deg.end()));
  EXPECT_LT(p95_pos, 0.10);
  EXPECT_LT(p95_deg, 2.0);
}

}  // namespace
}  // namespace velopose::estimator
