#pragma once
// Spin's work unit (internal to velopose::sim): one chunk of four columns traced with Embree,
// its rays' draws and the return model, into returns by column and ring.

#include <embree3/rtcore.h>

#include <cstdint>
#include <vector>

#include "lane_form.h"
#include "ray_table.h"
#include "return_lanes.h"
#include "spin_motion.h"
#include "surface_table.h"
#include "velopose/sim/hdl64e_model.h"
#include "velopose/sim/scan.h"

namespace velopose::sim {

// A chunk: 4 columns x 64 beams = 16 packets of 4 columns x 4 beams (coherent: they share an
// origin up to the lasers' offsets and point within 0.7 degrees of each other).
constexpr int kColumnsPerChunk = 4;

// A chunk's returns by column and ring: bit r of has[k] says whether ring r of column k
// returned, found[k][r] is then its point.
struct ChunkReturns {
  ScanPoint found[kColumnsPerChunk][RayTable::kBeams];
  std::uint64_t has[kColumnsPerChunk];
};

// Everything a chunk's trace reads, the same for every chunk of a spin.
struct SpinContext {
  const Hdl64eModel* model;
  RTCScene scene;
  const RayTable* rays;
  const SurfaceTable* surfaces;
  const float* static_reflectivity;  // per triangle of the static mesh
  unsigned static_instance;
  ReturnConstants returns;
  SensorPath sensor;
  std::uint64_t seed_key;  // SplitMix64(seed)
  bool motion, range_noise;
};

// Traces chunk `chunk` into `out` in the given form, and adds each vehicle's points and the sum
// of their firing columns to tally[2 k] and tally[2 k + 1].
void TraceChunk(LaneForm form, const SpinContext& context, int chunk, ChunkReturns* out, std::vector<std::uint64_t>* tally);

// The number of chunks of a spin of `columns` columns.
inline int ChunkCount(int columns) { return (columns + kColumnsPerChunk - 1) / kColumnsPerChunk; }

// The chunks' returns in firing order (chunk, column, ring) into `points`, in parallel in the
// caller's task arena.
void OrderReturns(const ChunkReturns* chunks, int count, std::vector<ScanPoint>* points);

}  // namespace velopose::sim
