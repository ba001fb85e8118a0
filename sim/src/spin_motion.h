#pragma once
// What moves during one spin: the vehicles, paired from its start and end states, and the
// sensor (internal to velopose::sim).

#include <vector>

#include "velopose/sim/scan.h"
#include "velopose/sim/types.h"
#include "velopose/sim/world.h"

namespace velopose::sim {

struct SpinVehicle {
  VehicleBox box;  // pose = at the spin's start
  PlanarPose end;  // at its end
  PlanarPose At(double s) const { return Interpolate(box.pose, end, s); }
};

// The vehicles of `start`, each paired by id with its pose in `end` (with `motion`; a vehicle
// absent from `end`, or every vehicle without motion, keeps its start pose). Throws
// std::invalid_argument for an id of 0, an id used twice, a box that is not positive or a pose
// that is not finite.
std::vector<SpinVehicle> PairVehicles(const WorldState& start, const WorldState& end, bool motion);

// The sensor over the spin: the ego interpolated from ego_start to ego_end, the sensor mounted on it.
struct SensorPath {
  PlanarPose ego_start, ego_end, mount;
  double mount_height;
  // The sensor's planar pose in the world at spin fraction s in [0, 1].
  PlanarPose Planar(double s) const { return Compose(Interpolate(ego_start, ego_end, s), mount); }
  SensorPose At(double s) const {
    const PlanarPose p = Planar(s);
    return SensorPose{p.x, p.y, mount_height, p.yaw};
  }
};

}  // namespace velopose::sim
