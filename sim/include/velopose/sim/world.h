#pragma once
// The world the sensor sees: static geometry built once, and a WorldState per instant that
// says where the ego and the vehicles are. The sensor does not care where the motion comes from
// (SUMO, a script, a test).

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "velopose/sim/body.h"
#include "velopose/sim/types.h"

namespace velopose::sim {

// A vehicle: a box standing on the ground from z = 0 to its height, centred on `pose` (its
// ground truth), traced as that box or as a body fitted to it.
struct VehicleBox {
  std::uint32_t id = 0;     // > 0: the label of its points
  std::string sumo_id;      // the traffic simulator's name for it, if any
  std::string type;         // car, van, bus, truck, ... (a SUMO vType id)
  std::string vclass;       // its SUMO vClass (passenger, delivery, bus, truck, ...), if known
  double length = 4.8;      // [m] along its heading
  double width = 1.8;       // [m]
  double height = 1.5;      // [m]
  PlanarPose pose;          // world frame: box centre and heading
  double reflectivity = 0.5;  // diffuse reflectivity of its body (paint) in (0, 1]
  // Its appearance under the calibrated return model (return_model.h, VehicleAppearance), as
  // fractions of the height, on the side faces: glass from glass_from to glass_to, tyres and
  // bumpers (trim) below trim_to. The ideal model ignores them.
  double glass_from = 0.60, glass_to = 0.95, trim_to = 0.30;
  // The geometry the rays meet (body.h): the box itself, or a body of a class fitted to the box.
  // The box stays the ground truth either way; a shaped body's materials replace the bands.
  BodyShape body = BodyShape::kBox;
};

// A box of static scenery (label 0): walls, kiosks, parked containers.
struct StaticBox {
  PlanarPose pose;
  double length = 1.0, width = 1.0, height = 1.0;  // [m]
  double reflectivity = 0.4;
};

// A building: a simple polygon footprint (world frame, either winding) extruded from the
// ground to `height` (label 0).
struct Building {
  std::vector<Eigen::Vector2d> footprint;
  double height = 10.0;  // [m]
  double reflectivity = 0.4;
};

struct StaticWorld {
  double ground_reflectivity = 0.15;  // asphalt
  double ground_half_extent = 2000.0;  // [m], the ground is a square of this half side at z = 0
  std::vector<StaticBox> boxes;
  std::vector<Building> buildings;
};

// Everything that moves, at one instant.
struct WorldState {
  double time = 0.0;  // [s]
  PlanarPose ego;     // the ego vehicle's pose in the world (the sensor is mounted on it)
  std::vector<VehicleBox> vehicles;
};

// The box's footprint corners, counter-clockwise, in the world frame.
std::vector<Eigen::Vector2d> Footprint(const PlanarPose& pose, double length, double width);

}  // namespace velopose::sim
