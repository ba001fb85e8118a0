#pragma once
// Vehicle bodies: what the sensor's rays meet of a vehicle. A shaped body is a closed triangle
// mesh built from the vehicle's length, width, height and class: corners rounded in plan view,
// the hood, cabin and boot profile, glass (windscreen, side and rear windows), wheels in dark
// arches, the gap under the body, mirrors. It fits the vehicle's box (the ground truth, SUMO's and
// KITTI's convention) and touches it on all six sides. docs/sensor.md ("Vehicle bodies") has the
// proportions and where they come from.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace velopose::sim {

// The geometry a vehicle is traced as: its box, or a body of one of these classes.
enum class BodyShape : std::uint8_t {
  kBox,        // the box itself (paint, with the return model's height bands)
  kSedan,      // passenger car with a boot: hood, cabin, boot
  kHatchback,  // passenger car with a tailgate (hatchbacks, SUVs, estates): the roof to the rear
  kVan,        // delivery van: short hood, steep windscreen, one tall box
  kTruck,      // a cab and a cargo box on a chassis
  kBus,        // city bus: a rounded box with a band of windows
};

// "box", "sedan", "hatchback", "van", "truck", "bus"; Parse returns false for anything else.
const char* ToString(BodyShape shape);
bool ParseBodyShape(const std::string& text, BodyShape* shape);

// The nearest body class of a vehicle: by its SUMO vClass (passenger, delivery, truck, trailer,
// bus, coach, ...) when given, else by its type name (KITTI's Car, Van, Truck, Tram; a SUMO vType
// id containing one of the class words), and for cars by its proportions (height over 1.6 m or
// shorter than 4.2 m: a hatchback/SUV). Never kBox.
BodyShape BodyShapeFor(const std::string& vclass, const std::string& type, double length, double width, double height);

// What a triangle of a body is made of, for the return model (return_model.h's materials).
enum class BodyMaterial : std::uint8_t {
  kPaint,  // the vehicle's body paint (VehicleBox::reflectivity)
  kGlass,  // windows: the glass reflectivity and return probability
  kTrim,   // tyres, dark wheel arches, black bumpers, sills and grilles
};

// A body in the vehicle's frame: x forward, y left, z up from the ground, the box's centre at
// x = y = 0, so that the box is [-length/2, length/2] x [-width/2, width/2] x [0, height].
struct BodyMesh {
  std::vector<std::array<float, 3>> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;  // counter-clockwise seen from outside
  std::vector<BodyMaterial> materials;                 // one per triangle
  // The mesh is a union of closed parts (the body shell, the wheels, the mirrors, a truck's cab
  // and box): part k is triangles [part_begin[k], part_begin[k + 1]).
  std::vector<std::uint32_t> part_begin;
  // Its silhouette in the top view: the convex hull of its vertices in the ground plane,
  // counter-clockwise, with vertices that move it by less than 5 mm dropped (within 1 cm of the hull).
  std::vector<std::array<double, 2>> outline;
};

// The body of `shape` (not kBox) fitted to a box of length x width x height [m]. Throws
// std::invalid_argument for kBox or a size that is not positive and finite.
BodyMesh BuildBodyMesh(BodyShape shape, double length, double width, double height);

}  // namespace velopose::sim
