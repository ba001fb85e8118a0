// BM_CrowdedFrame/<method>/threads:<n>: every vehicle of one recorded scan estimated by one
// method on n threads (1 and 2), as `velopose evaluate --threads n` does it (oracle segmentation, the scan's virtual scan, range
// image and ground), lshape beside the likelihood-field methods in the same run so that the
// ratio can be read on any machine. The scan is a `velopose simulate` frame:
//   velopose simulate scenarios/crowded-crossroads --frames 10 --out out/crowded-frames
//   velopose-bench-estimator --frame=out/crowded-frames/scans/000009.pcd --benchmark_filter=CrowdedFrame
// (its labels are read from ../labels/000009.json). Without --frame these benchmarks are skipped.
// --params=FILE times the methods under an estimator parameter file (velopose estimate
// --print-params) instead of the defaults.
// BM_RangeImage times building the scan's range image alone (every range-image method's share
// of its frame).
// track:lfm-sized sees the same scan again in every iteration (the same instant: its tracks are
// updated, none moves), so after the first its cost is that of updating a frame's tracks.
#include "bench_frame.h"

#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <oneapi/tbb/task_arena.h>

#include "velopose/estimator/range_image.h"
#include "velopose/eval/evaluator.h"
#include "velopose/io/estimator_params_yaml.h"
#include "velopose/io/point_cloud.h"
#include "velopose/io/scan_io.h"

namespace velopose::eval {
namespace {

struct Frame {
  sim::Scan scan;
  std::string error;  // why there is no frame
};

Frame& TheFrame() {
  static Frame f;
  return f;
}

estimator::EstimatorParams& TheParams() {
  static estimator::EstimatorParams p;
  return p;
}

std::string& TheParamsError() {  // why --params=FILE could not be read
  static std::string e;
  return e;
}

Frame LoadFrame(const std::string& pcd) {
  Frame f;
  try {
    const std::filesystem::path p(pcd);
    const std::filesystem::path labels = p.parent_path().parent_path() / "labels" / p.filename().replace_extension(".json");
    f.scan.points = io::CloudToScanPoints(io::ReadPcd(pcd), pcd);
    f.scan.truth = io::ReadLabelsJson(labels.string());
  } catch (const std::exception& e) {
    f.error = e.what();
  }
  return f;
}

void BM_CrowdedFrame(benchmark::State& state, const std::string& method) {
  const Frame& f = TheFrame();
  if (!TheParamsError().empty()) {
    state.SkipWithError(TheParamsError().c_str());
    return;
  }
  if (f.scan.points.empty()) {
    state.SkipWithError((f.error.empty() ? std::string("no --frame=SCAN.pcd given") : f.error).c_str());
    return;
  }
  // One evaluator per method for the whole run: the estimators' fields are built once, as in a
  // long evaluation, not in every timed batch.
  static std::map<std::string, std::unique_ptr<Evaluator>> evaluators;
  std::unique_ptr<Evaluator>& slot = evaluators[method];
  if (!slot) {
    EvaluatorParams params;
    params.methods = {method};
    params.estimator = TheParams();
    slot = std::make_unique<Evaluator>(params);
  }
  Evaluator& evaluator = *slot;
  const SegmentationParams oracle;
  tbb::task_arena arena(static_cast<int>(state.range(0)));
  std::size_t before = evaluator.records().size(), vehicles = 0;
  for (auto _ : state) {
    arena.execute([&] { evaluator.AddScan(f.scan, oracle, 1, f.scan.truth.frame); });
    vehicles = evaluator.records().size() - before;
    before = evaluator.records().size();
  }
  state.counters["vehicles"] = static_cast<double>(vehicles);
  state.counters["per_vehicle"] =
      benchmark::Counter(static_cast<double>(vehicles) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// BM_RangeImage: the scan's range image, built once per scan for the methods that read it (the
// see-through and front checks, lfm-sized's height evidence), as evaluate builds it.
void BM_RangeImage(benchmark::State& state) {
  const Frame& f = TheFrame();
  if (f.scan.points.empty()) {
    state.SkipWithError((f.error.empty() ? std::string("no --frame=SCAN.pcd given") : f.error).c_str());
    return;
  }
  std::vector<Eigen::Vector3f> xyz;
  std::vector<std::uint16_t> rings;
  for (const sim::ScanPoint& p : f.scan.points) {
    xyz.emplace_back(p.x, p.y, p.z);
    rings.push_back(p.ring);
  }
  const estimator::RangeImageParams params;
  for (auto _ : state) benchmark::DoNotOptimize(estimator::BuildRangeImage(xyz, rings, {0.0, 0.0}, params));
  state.counters["points"] = static_cast<double>(xyz.size());
}

}  // namespace

void RegisterFrameBenchmarks(int* argc, char** argv) {
  for (int i = 1; i < *argc;) {
    const bool frame = std::strncmp(argv[i], "--frame=", 8) == 0;
    const bool params = std::strncmp(argv[i], "--params=", 9) == 0;
    if (!frame && !params) {
      ++i;
      continue;
    }
    if (frame) TheFrame() = LoadFrame(argv[i] + 8);
    if (params) {
      try {
        TheParams() = io::LoadEstimatorParams(argv[i] + 9);
      } catch (const std::exception& e) {
        TheParamsError() = e.what();
      }
    }
    for (int j = i; j + 1 < *argc; ++j) argv[j] = argv[j + 1];
    --*argc;
  }
  benchmark::RegisterBenchmark("BM_RangeImage", BM_RangeImage)->Unit(benchmark::kMillisecond);
  for (const char* m : {"lshape", "lfm", "lfm-sized", "lfm-given-size", "track:lfm-sized"}) {
    benchmark::RegisterBenchmark((std::string("BM_CrowdedFrame/") + m).c_str(), BM_CrowdedFrame, std::string(m))
        ->ArgName("threads")
        ->Arg(1)
        ->Arg(2)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  }
}

}  // namespace velopose::eval
