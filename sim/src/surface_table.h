#pragma once
// What a hit's instance id says about the surface (internal to velopose::sim).

#include <cstddef>
#include <cstdint>
#include <vector>

#include "spin_motion.h"

namespace velopose::sim {

// One row per Embree instance: the static world (label 0, reflectivity per triangle, no
// rotation) or a vehicle. One table for both keeps the per-hit code free of branches that the
// mix of ground, buildings and vehicles along a spin would mispredict.
struct Surface {
  std::uint32_t label = 0;
  float reflectivity = -1;  // < 0: the static mesh's, per triangle
  float cos0 = 1, sin0 = 0, turn = 0;  // yaw at the spin's start, and its change over the spin [rad]
  int vehicle = -1;         // index into the spin's vehicles, -1 for the static world
  // Calibrated return model: the heights [m] of the side faces' bands (trim below trim_z,
  // glass from glass_z0 to glass_z1); the static world has none.
  float trim_z = -1, glass_z0 = 1e30f, glass_z1 = 1e30f;
  // A shaped body's materials per triangle (BodyMaterial), in place of the bands; nullptr for a box.
  const std::uint8_t* materials = nullptr;
};
// reflectivity, cos0, sin0 and turn are loaded as one row of four floats.
static_assert(offsetof(Surface, turn) == offsetof(Surface, reflectivity) + 3 * sizeof(float), "Surface layout");

// The surfaces of one spin, indexed by instance id.
class SurfaceTable {
 public:
  // Vehicle k is Embree instance instance_ids[k]; materials[k] its body's triangle materials
  // (nullptr for a box); the static world is instance `static_instance`. Without `motion` no
  // vehicle turns.
  SurfaceTable(const std::vector<SpinVehicle>& vehicles, const std::vector<const std::uint8_t*>& materials,
               const std::vector<unsigned>& instance_ids, unsigned static_instance, bool motion);

  const Surface& operator[](unsigned instance) const { return rows_[instance]; }

 private:
  std::vector<Surface> rows_;
};

}  // namespace velopose::sim
