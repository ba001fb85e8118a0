#pragma once
// The frame benchmarks of velopose-bench-estimator (bench_frame.cpp): takes --frame=SCAN.pcd out
// of the arguments and registers BM_CrowdedFrame/<method>.

namespace velopose::eval {
void RegisterFrameBenchmarks(int* argc, char** argv);
}
