#include "spin_motion.h"

#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

namespace velopose::sim {

std::vector<SpinVehicle> PairVehicles(const WorldState& start, const WorldState& end, bool motion) {
  std::vector<SpinVehicle> vehicles;
  std::map<std::uint32_t, const VehicleBox*> at_end;
  for (const VehicleBox& v : end.vehicles) at_end[v.id] = &v;
  std::map<std::uint32_t, bool> seen;
  for (const VehicleBox& v : start.vehicles) {
    // Label 0 is the ground's and the scenery's; every vehicle needs a label of its own and a box.
    if (v.id == 0) throw std::invalid_argument("VehicleBox::id must be > 0 (0 labels the ground and scenery)");
    if (seen[v.id]) throw std::invalid_argument("VehicleBox::id " + std::to_string(v.id) + " appears twice");
    seen[v.id] = true;
    if (!(v.length > 0 && v.width > 0 && v.height > 0) || !std::isfinite(v.length + v.width + v.height)) {
      throw std::invalid_argument("VehicleBox " + std::to_string(v.id) + ": length, width and height must be > 0");
    }
    if (!std::isfinite(v.pose.x + v.pose.y + v.pose.yaw)) {
      throw std::invalid_argument("VehicleBox " + std::to_string(v.id) + ": pose must be finite");
    }
    const auto it = at_end.find(v.id);
    if (it != at_end.end() && !std::isfinite(it->second->pose.x + it->second->pose.y + it->second->pose.yaw)) {
      throw std::invalid_argument("VehicleBox " + std::to_string(v.id) + ": pose must be finite");
    }
    vehicles.push_back({v, motion && it != at_end.end() ? it->second->pose : v.pose});
  }
  return vehicles;
}

}  // namespace velopose::sim
