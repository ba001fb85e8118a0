#pragma once
// scenario.yaml: what a scenario folder (scenarios/NAME/) holds besides its SUMO sources.
//
//   sumo: {config: crossroads.sumocfg, nodes: crossroads.nod.xml, edges: crossroads.edg.xml}
//   sensor: {calibration: 64e_s2-nominal, height: 1.73, rate_hz: 10, return_model: calibrated}
//   appearance:                  # per vehicle type (VehicleBox::type); "default" for the others
//     default: {body: shaped, paints: [[0.70, 0.38], [0.08, 0.19]]}
//     truck: {body: box, glass_from: 0.45}  # keys not given keep the defaults (return_model.h)
//   # body: shaped (the default: a body of the vehicle's class, body.h's BodyShapeFor), box, or a class
//   # (sedan, hatchback, van, truck, bus); the paints and bands apply under return_model: calibrated,
//   # the bands only to box bodies.
//   ego: {vehicle: ego}            # a SUMO vehicle, or
//   # ego: {pose: [x, y, yaw]}     # static, or
//   # ego: {trajectory: {type: circle, center: [x, y], radii: [5, 10], directions: [cw, ccw],
//   #                    speed: 5, segment_seconds: 20}}   (radius: r, clockwise: true also work)
//   static_vehicles: [{id: target, pose: [x, y, yaw], length: 4.8, width: 1.8, height: 1.5}]
//   start_time: 0                # [s]
//   buildings: buildings.poly.xml  # SUMO polygons (sumo_polygons.h)
//   frames: 200
//   seed: 1

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "velopose/io/errors.h"
#include "velopose/sim/return_model.h"
#include "velopose/sim/trajectory.h"
#include "velopose/sim/world.h"

namespace velopose::io {

struct ScenarioConfig {
  std::string dir;            // the scenario folder
  std::string name;           // its folder name
  std::string sumo_config;    // absolute path, empty = no traffic
  std::string sumo_nodes, sumo_edges;  // netconvert sources (absolute), empty if the config has its net
  std::string calibration = "64e_s2-nominal";
  double sensor_height = 1.73;
  double rate_hz = 10.0;
  sim::ReturnModelKind return_model = sim::ReturnModelKind::kCalibrated;  // sensor.return_model
  // What each vehicle type looks like under the calibrated model; "default" for every other type.
  std::map<std::string, sim::VehicleAppearance> appearance;
  const sim::VehicleAppearance& AppearanceOf(const std::string& type) const;
  // appearance.<type>.body: "shaped" (the default), "box" or a class name, per type.
  std::map<std::string, std::string> bodies;
  // The geometry vehicle `v` is traced as, by its type's body setting.
  sim::BodyShape BodyOf(const sim::VehicleBox& v) const;
  std::string ego_vehicle;                 // SUMO id, or empty
  std::optional<sim::PlanarPose> ego_pose;  // static ego
  std::optional<sim::CircleTrajectory> ego_trajectory;
  std::vector<sim::VehicleBox> static_vehicles;  // sumo_id holds the name given
  std::string buildings;      // a SUMO .poly.xml (absolute), or empty
  double start_time = 0;  // [s]: the first scan at or after it (and after the ego enters)
  int frames = 200;
  std::uint64_t seed = 1;
};

// Every vehicle type traced as `body` ("shaped", "box" or a class name), the scenario's per-type
// settings replaced; `what` names the option in the error (InputError) for another value.
void SetBodies(ScenarioConfig* c, const std::string& body, const std::string& what);
// The bodies as run.json records them: {"default": "shaped"} or the per-type settings.
std::map<std::string, std::string> BodiesOf(const ScenarioConfig& c);

// Reads DIR/scenario.yaml. Throws InputError naming the file, the line and the key for
// anything missing, mistyped, unknown or pointing at a file that does not exist.
ScenarioConfig LoadScenario(const std::string& dir);

}  // namespace velopose::io
