// Timing of the paper's estimator (method lfm) at its default parameters (M = 20, N = 8), and
// of every method CreateEstimator knows (EstimatorNames(): the LFM with its flip check, lfm-sized,
// petrovskaya, lshape, minarea) on the same clusters; with the tools, BM_CrowdedFrame/<method>
// on a recorded scan (bench_frame.cpp).
//   velopose-bench-estimator --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "support/synthetic_cluster.h"
#ifdef VELOPOSE_BENCH_FRAME
#include "bench_frame.h"
#endif
#include "velopose/estimator/lfm_estimator.h"
#include "velopose/estimator/pose_estimator.h"
#include "velopose/estimator/virtual_scan.h"

namespace velopose::estimator {
namespace {

// A car-sized box seen at the corner, at the range where it returns about n points, trimmed
// to exactly n by a seeded shuffle: what a cluster of n points looks like in a real scan.
Cluster ClusterOf(std::size_t n) {
  static std::map<std::size_t, Cluster> cache;
  if (auto it = cache.find(n); it != cache.end()) return it->second;
  for (double range = 60.0; range > 3.0; range *= 0.97) {
    synthetic::BoxTarget t;
    t.pose = {range * std::cos(0.3), range * std::sin(0.3), 0.3 + 0.6};
    Rng rng(n);
    Cluster c = synthetic::SyntheticCluster(t, synthetic::SyntheticScanParams{}, rng);
    if (c.points.size() >= n) {
      for (std::size_t i = c.points.size() - 1; i > 0; --i) std::swap(c.points[i], c.points[rng() % (i + 1)]);
      c.points.resize(n);
      return cache[n] = c;
    }
  }
  return {};
}

const LikelihoodFieldEstimator& Estimator(bool exact) {
  static const LikelihoodFieldEstimator fast{EstimatorParams{}};
  static const LikelihoodFieldEstimator slow{[] {
    EstimatorParams p;
    p.use_precomputed_field = false;
    return p;
  }()};
  return exact ? slow : fast;
}

void Run(benchmark::State& state, bool exact) {
  const Cluster cluster = ClusterOf(static_cast<std::size_t>(state.range(0)));
  const LikelihoodFieldEstimator& est = Estimator(exact);
  std::uint64_t seed = 0;
  PoseEstimate e;
  for (auto _ : state) {
    Rng rng(seed++);
    e = est.Estimate(cluster, rng);
    benchmark::DoNotOptimize(e);
  }
  state.counters["points"] = static_cast<double>(e.num_points);
  state.counters["voxels"] = static_cast<double>(e.num_used);
  state.counters["poses"] = static_cast<double>(e.poses_evaluated);
}

void BM_EstimateField(benchmark::State& state) { Run(state, false); }
void BM_EstimateExact(benchmark::State& state) { Run(state, true); }
BENCHMARK(BM_EstimateField)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_EstimateExact)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond);

// ClusterOf(n) as a method gets it from a scan: with the virtual scan (petrovskaya scores its
// rays, lfm and lfm-sized decide their flip check with it) and the ground under it (lfm-sized
// reads the vehicle's height). The virtual scan is of the cluster's points alone, built once:
// a scan's is shared by all its clusters, so it is not part of one estimate's cost.
Cluster MethodClusterOf(std::size_t n, ScanContext* scan) {
  Cluster c = ClusterOf(n);
  scan->virtual_scan =
      std::make_shared<const VirtualScan>(BuildVirtualScan(c.points, c.sensor_origin, VirtualScanParams{}));
  c.ground_z = -synthetic::SyntheticScanParams{}.sensor_height;  // -1.73 m: z is relative to the sensor
  return c;
}

// A method by its `--method` name, at the default parameters, on the same clusters as the LFM.
void RunMethod(benchmark::State& state, const std::string& method) {
  ScanContext scan;
  const Cluster cluster = MethodClusterOf(static_cast<std::size_t>(state.range(0)), &scan);
  std::string error;
  const std::unique_ptr<PoseEstimator> est = CreateEstimator(method, EstimatorParams{}, &error);
  if (est == nullptr) {
    state.SkipWithError(error.c_str());
    return;
  }
  Rng rng(0);
  PoseEstimate e = est->Estimate(cluster, scan, rng);  // a method that fails here would time its error path
  if (e.status != Status::kOk) {
    error = method + ": " + ToString(e.status) + ": " + e.reason;
    state.SkipWithError(error.c_str());
    return;
  }
  for (auto _ : state) {
    e = est->Estimate(cluster, scan, rng);
    benchmark::DoNotOptimize(e);
  }
  state.counters["points"] = static_cast<double>(e.num_points);
  state.counters["voxels"] = static_cast<double>(e.num_used);
  state.counters["poses"] = static_cast<double>(e.poses_evaluated);
}

// BM_EstimateMethod/<method>/<points> for every method, so that a new one is timed without an edit
// here. Registered from main: EstimatorNames() lives in another translation unit.
void RegisterMethodBenchmarks() {
  for (const std::string& method : EstimatorNames()) {
    benchmark::RegisterBenchmark(("BM_EstimateMethod/" + method).c_str(),
                                 [method](benchmark::State& state) { RunMethod(state, method); })
        ->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond);
  }
}

// The hot path alone: one pose scored over the raw (not downsampled) points, per point.
void PointEvaluations(benchmark::State& state, bool exact) {
  const Cluster cluster = ClusterOf(1000);
  const PreparedPoints prep = PreparePoints(cluster, 0.0, 1e4);
  const LikelihoodFieldEstimator& est = Estimator(exact);
  const int real = est.num_levels() - 1;
  Pose2 pose{std::cos(0.3) * 15, std::sin(0.3) * 15, 0.9};
  for (auto _ : state) {
    pose.yaw += 1e-6;
    benchmark::DoNotOptimize(est.LogLikelihood(prep.points, cluster.sensor_origin, pose, real, exact));
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(prep.points.size()));
}
void BM_PointEvaluationField(benchmark::State& state) { PointEvaluations(state, false); }
void BM_PointEvaluationExact(benchmark::State& state) { PointEvaluations(state, true); }
BENCHMARK(BM_PointEvaluationField);
BENCHMARK(BM_PointEvaluationExact);

void BM_BuildFields(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(LikelihoodFieldEstimator(EstimatorParams{}));
}
BENCHMARK(BM_BuildFields)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace velopose::estimator

int main(int argc, char** argv) {
  velopose::estimator::RegisterMethodBenchmarks();
#ifdef VELOPOSE_BENCH_FRAME
  velopose::eval::RegisterFrameBenchmarks(&argc, argv);
#endif
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
