// velopose-bench-sim: one full 10 Hz spin of a crossroads-sized scene (ground, 20 buildings,
// 100 moving vehicles, as boxes or as shaped bodies) with labels, noise and motion on 2 threads,
// beside the bare Embree loop over the same rays and scene (16-wide coherent packets, nothing
// else) as the limit.
//   velopose-bench-sim --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <cmath>

#include <benchmark/benchmark.h>

#include "velopose/io/calibration_yaml.h"
#include "velopose/sim/hdl64e_scanner.h"

namespace velopose::sim {
namespace {

// Two 4-lane roads crossing at the origin, buildings in the four corners, 100 vehicles on the
// lanes moving at 8-14 m/s, the ego at the centre.
struct Crossroads {
  StaticWorld world;
  WorldState start, end;
  explicit Crossroads(bool shaped) {
    for (int q = 0; q < 4; ++q) {
      const double sx = q % 2 ? 1 : -1, sy = q / 2 ? 1 : -1;
      for (int k = 0; k < 5; ++k) {
        const double x0 = sx * (12 + 14 * k), y0 = sy * (12 + 3 * k);
        const double x1 = x0 + sx * 11, y1 = y0 + sy * (10 + 4 * (k % 3));
        world.buildings.push_back({{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}, 8.0 + 3 * k, 0.35});
      }
    }
    end.time = 0.1;
    for (std::uint32_t i = 0; i < 100; ++i) {
      VehicleBox v;
      v.id = i + 1;
      const bool along_x = i % 2 == 0;
      const double lane = ((i / 2) % 4 - 1.5) * 3.5;
      const double s = -95.0 + 190.0 * ((i * 37) % 100) / 100.0;
      const double dir = lane > 0 ? 1 : -1;
      v.pose = along_x ? PlanarPose{s, lane, dir > 0 ? 0 : M_PI} : PlanarPose{lane, s, dir > 0 ? M_PI_2 : -M_PI_2};
      v.length = 4.2 + (i % 5) * 0.4;
      v.height = 1.4 + (i % 7 == 0 ? 1.6 : 0.0);
      if (shaped) v.body = BodyShapeFor("", i % 7 == 0 ? "bus" : "car", v.length, v.width, v.height);
      start.vehicles.push_back(v);
      const double ds = (8.0 + (i % 7)) * 0.1 * dir;
      if (along_x) v.pose.x += ds;
      else v.pose.y += ds;
      end.vehicles.push_back(v);
    }
  }
};

// range(0): threads; range(1): 1 = noise, drop-out and the detection limit on (the default), 0 = off,
// 2 = noise and drop-out on with the calibrated return model (return_model.h); range(2): 1 = shaped
// bodies (body.h), 0 = boxes.
void BM_FullSpin(benchmark::State& state) {
  const Crossroads c(state.range(2) != 0);
  Hdl64eParams params;
  params.range_noise = params.dropout = params.detection_threshold = state.range(1) != 0;
  if (state.range(1) == 2) params.returns.kind = ReturnModelKind::kCalibrated;
  Hdl64eScanner scanner(Hdl64eModel(io::LoadCalibration("64e_s2-nominal"), params), c.world);
  std::uint64_t seed = 0;
  std::size_t points = 0;
  Scan scan;  // reused from spin to spin, as a simulation loop would
  for (auto _ : state) {
    scanner.Spin(c.start, c.end, seed++, &scan, 0, static_cast<int>(state.range(0)));
    points = scan.points.size();
    benchmark::DoNotOptimize(scan.points.data());
  }
  state.counters["points"] = static_cast<double>(points);
  state.counters["spins_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// range(0): threads; range(1): 1 = shaped bodies, 0 = boxes.
void BM_BareEmbreeLoop(benchmark::State& state) {
  const Crossroads c(state.range(1) != 0);
  Hdl64eScanner scanner(Hdl64eModel(io::LoadCalibration("64e_s2-nominal"), Hdl64eParams{}), c.world);
  scanner.Spin(c.start, c.end, 0, 0, 1);  // places the vehicles
  std::size_t hits = 0;
  for (auto _ : state) hits = scanner.TraceBare(static_cast<int>(state.range(0)));
  state.counters["hits"] = static_cast<double>(hits);
  state.counters["spins_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

BENCHMARK(BM_FullSpin)
    ->Args({2, 1, 0})->Args({1, 1, 0})->Args({2, 0, 0})->Args({2, 2, 0})->Args({1, 2, 0})->Args({2, 1, 1})->Args({2, 2, 1})
    ->Args({1, 2, 1})
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BareEmbreeLoop)->Args({2, 0})->Args({1, 0})->Args({2, 1})->Args({1, 1})->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace velopose::sim

BENCHMARK_MAIN();
