#pragma once
// What one spin produces: the points (sensor frame, each with its firing time and the label of
// what it hit) and the exact ground truth of every vehicle.

#include <cstdint>
#include <string>
#include <vector>

#include "velopose/sim/body.h"
#include "velopose/sim/types.h"

namespace velopose::sim {

struct ScanPoint {
  float x, y, z;        // sensor frame at the point's firing time [m]
  float intensity;      // 0-255, as the unit reports it
  std::uint16_t ring;   // 0 = lowest laser
  float time;           // firing time since the start of the spin [s]
  std::uint32_t label;  // 0 ground and static scenery, else the vehicle's id
};

struct SensorPose {
  double x = 0, y = 0, z = 0, yaw = 0;  // the sensor origin in the world [m], heading [rad]
};

struct ObjectTruth {
  std::uint32_t id = 0;
  std::string sumo_id, type;
  double length = 0, width = 0, height = 0;
  BodyShape body = BodyShape::kBox;  // the geometry its points came from (body.h); the box is the truth
  // Box centre and heading at the mean firing time of the object's points (the spin's start
  // if it has none), in the sensor frame at that time and in the world.
  PlanarPose pose, pose_world;
  double reference_time = 0;  // that mean firing time, since the spin's start [s]
  PlanarPose pose_end, pose_end_world;  // the same at the spin's end
  // Its motion over the spin, in the world: velocity [m/s] and yaw rate [rad/s, counter-clockwise].
  // A vehicle moves from its pose at the spin's start to its pose at the end at a constant rate,
  // so these hold from start to end; 0 for a vehicle without motion.
  double vx_world = 0, vy_world = 0, yaw_rate = 0;
  std::size_t num_points = 0;
  double range = 0;          // distance from the sensor to the box centre in the xy plane [m]
  bool xy_occluded = false;  // design.md: hidden in the top view at every bearing, yet with points
};

struct GroundTruth {
  std::int64_t frame = 0;
  double time_start = 0, time_end = 0;  // [s], the world's clock
  SensorPose sensor_pose_world;         // at time_start
  SensorPose sensor_pose_end_world;     // at time_end
  std::vector<ObjectTruth> objects;     // every vehicle of the world state, with points or not
};

struct Scan {
  std::vector<ScanPoint> points;  // in firing order: column by column, ring by ring
  GroundTruth truth;
};

}  // namespace velopose::sim
