#pragma once
// A spin's ground truth (internal to velopose::sim): each vehicle's pose at its points' mean
// firing time, its points, and whether other footprints hide it in the top view (XyOccluded).

#include <array>
#include <cstdint>
#include <vector>

#include "spin_motion.h"
#include "velopose/sim/hdl64e_model.h"
#include "velopose/sim/scan.h"
#include "velopose/sim/world.h"

namespace velopose::sim {

struct SpinTruthInputs {
  const Hdl64eParams* params;  // rate_hz, firing_rate_hz
  const StaticWorld* world;    // the scenery's footprints occlude
  const std::vector<SpinVehicle>* vehicles;
  // Vehicle k's top-view outline in its body frame (BodyMesh::outline), nullptr for a box.
  std::vector<const std::vector<std::array<double, 2>>*> outlines;
  // Vehicle k's points and the sum of their firing columns.
  std::vector<std::uint64_t> points, column_sum;
  SensorPath sensor;
  double time_start, duration;  // [s]
  std::int64_t frame;
};

// The ground truth of one spin; the vehicles in parallel, in the caller's task arena.
GroundTruth SpinGroundTruth(const SpinTruthInputs& in);

}  // namespace velopose::sim
