// velopose-bench-render: one 1280x720 picture of a crossroads-sized scene (100k points, 50
// vehicles, 20 buildings, 16 lanes) per view with OSMesa's llvmpipe, and its PNG encoding.
//   velopose-bench-render --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <cmath>
#include <cstdlib>

#include <benchmark/benchmark.h>

#include "velopose/render/renderer.h"

namespace velopose::render {
namespace {

// Ground rings like an HDL-64E's lower block (64 rings x 1563 azimuths, about 100k points), the
// points of 50 vehicles on their sides, buildings in the four corners, two 4-lane roads.
RenderScene Crossroads() {
  RenderScene s;
  for (int i = 0; i < 50; ++i) {
    TruthBox v;
    v.id = i + 1;
    const bool along_x = i % 2 == 0;
    const double lane = ((i / 2) % 4 - 1.5) * 3.2, at = -60.0 + 120.0 * ((i * 37) % 50) / 50.0;
    v.x = along_x ? at : lane;
    v.y = along_x ? lane : at;
    v.yaw = along_x ? (lane > 0 ? M_PI : 0) : (lane > 0 ? -M_PI_2 : M_PI_2);
    v.xy_occluded = i % 5 == 0;
    s.vehicles.push_back(v);
    s.estimates.push_back({"lfm", v.id, v.x + 0.1, v.y, v.yaw + 0.02, 4.8, 1.8, 0, false, 0, 0, {}});
    s.estimates.push_back({"lshape", v.id, v.x, v.y - 0.1, v.yaw - 0.05, 4.6, 1.7, 0, false, 0, 0, {}});
  }
  const int rings = 64, columns = 1563;
  for (int r = 0; r < rings; ++r) {
    const double range = 4.0 + 0.6 * r + 0.01 * r * r;
    for (int c = 0; c < columns; ++c) {
      const double a = 2 * M_PI * c / columns;
      const std::uint32_t label = (c / 40) % 8 == 0 ? 1 + (c / 40) % 50 : 0;  // some on vehicles
      s.points.push_back({static_cast<float>(range * std::cos(a)), static_cast<float>(range * std::sin(a)),
                          label ? -1.0f : static_cast<float>(s.ground_z), label});
    }
  }
  for (int q = 0; q < 4; ++q) {
    const double sx = q % 2 ? 1 : -1, sy = q / 2 ? 1 : -1;
    for (int k = 0; k < 5; ++k) {
      const double x0 = sx * (12 + 14 * k), y0 = sy * (12 + 3 * k);
      const double x1 = x0 + sx * 11, y1 = y0 + sy * (10 + 4 * (k % 3));
      s.buildings.push_back({{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}, 8.0 + 3 * k});
    }
  }
  for (int l = 0; l < 4; ++l) {
    const double o = (l - 1.5) * 3.2;
    s.lanes.push_back({{{-200, o}, {-10, o}}, 3.2});
    s.lanes.push_back({{{10, o}, {200, o}}, 3.2});
    s.lanes.push_back({{{o, -200}, {o, -10}}, 3.2});
    s.lanes.push_back({{{o, 10}, {o, 200}}, 3.2});
  }
  s.road_areas.push_back({{-10, -10}, {10, -10}, {10, 10}, {-10, 10}});
  s.caption = "bench";
  return s;
}

void BM_Render(benchmark::State& state) {
  ::unsetenv("DISPLAY");
  const RenderScene scene = Crossroads();
  RenderParams params;
  params.view = static_cast<View>(state.range(0));
  Renderer renderer;
  renderer.Render(scene, params);  // the first frame compiles llvmpipe's shaders
  for (auto _ : state) benchmark::DoNotOptimize(renderer.Render(scene, params));
  state.SetLabel(std::string(ViewName(params.view)) + ", " + std::to_string(scene.points.size()) + " points");
}
BENCHMARK(BM_Render)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_EncodePng(benchmark::State& state) {
  ::unsetenv("DISPLAY");
  Renderer renderer;
  const Image image = renderer.Render(Crossroads(), RenderParams{});
  for (auto _ : state) benchmark::DoNotOptimize(EncodePng(image));
}
BENCHMARK(BM_EncodePng)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace velopose::render

BENCHMARK_MAIN();
