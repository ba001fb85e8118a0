# velopose-bench-estimator: one estimate at the paper's parameters for 100, 1000 and 10000
# points, the exact erf model beside the precomputed field. docs/results.md quotes it.
add_executable(velopose-bench-estimator bench_estimator.cpp)
target_link_libraries(velopose-bench-estimator PRIVATE velopose::estimator velopose_test_support benchmark::benchmark
                      velopose_warnings)
add_test(NAME bench_estimator_runs
         COMMAND velopose-bench-estimator --benchmark_min_time=0.01 --benchmark_filter=Field/1000)
# BM_CrowdedFrame/<method> (bench_frame.cpp): one recorded crowded-crossroads scan, every vehicle
# estimated on one thread; it reads the scan with velopose::io and estimates with velopose::eval.
if(VELOPOSE_BUILD_TOOLS)
  target_sources(velopose-bench-estimator PRIVATE bench_frame.cpp)
  target_compile_definitions(velopose-bench-estimator PRIVATE VELOPOSE_BENCH_FRAME)
  target_link_libraries(velopose-bench-estimator PRIVATE velopose::eval velopose::io TBB::tbb)
  set(_frames ${CMAKE_CURRENT_BINARY_DIR}/crowded-frame)
  add_test(NAME bench_frame_scan
           COMMAND velopose simulate ${PROJECT_SOURCE_DIR}/scenarios/crowded-crossroads --frames 10
                   --out ${_frames} --overwrite)
  set_tests_properties(bench_frame_scan PROPERTIES FIXTURES_SETUP crowded_frame)
  add_test(NAME bench_frame_runs
           COMMAND velopose-bench-estimator --frame=${_frames}/scans/000009.pcd --benchmark_min_time=0.01
                   --benchmark_filter=CrowdedFrame)
  set_tests_properties(bench_frame_runs PROPERTIES FIXTURES_REQUIRED crowded_frame
                       FAIL_REGULAR_EXPRESSION "ERROR OCCURRED")
endif()

# velopose-bench-sim: a full HDL-64E spin of a crossroads beside the bare Embree loop.
if(VELOPOSE_BUILD_TOOLS)  # the calibration is read with velopose::io
  add_executable(velopose-bench-sim bench_sim.cpp)
  target_link_libraries(velopose-bench-sim PRIVATE velopose::sim velopose::io benchmark::benchmark velopose_warnings)
  add_test(NAME bench_sim_runs COMMAND velopose-bench-sim --benchmark_min_time=0.01 --benchmark_filter=/2/)
endif()

# velopose-bench-render: a 1280x720 picture of 100k points per view, and its PNG (docs/usage.md).
if(VELOPOSE_BUILD_TOOLS AND VELOPOSE_BUILD_RENDER)
  add_executable(velopose-bench-render bench_render.cpp)
  target_link_libraries(velopose-bench-render PRIVATE velopose::render benchmark::benchmark velopose_warnings)
  add_test(NAME bench_render_runs COMMAND velopose-bench-render --benchmark_min_time=0.01)
endif()
