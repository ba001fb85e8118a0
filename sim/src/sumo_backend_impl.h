// The body of SumoBackend, written once against VELOPOSE_SUMO_NS (libsumo or libtraci: the
// two share their API). Included by exactly one .cpp per namespace, after its SUMO header.
#include <cmath>
#include <cstdlib>
#include <map>
#include <stdexcept>
#include <string>

#include "sumo_backend.h"

namespace velopose::sim {
namespace {

class Backend final : public SumoBackend {
 public:
  double Time() override { return VELOPOSE_SUMO_NS::Simulation::getTime(); }
  double DeltaT() override { return VELOPOSE_SUMO_NS::Simulation::getDeltaT(); }
  void Step() override { VELOPOSE_SUMO_NS::Simulation::step(); }
  int MinExpected() override { return VELOPOSE_SUMO_NS::Simulation::getMinExpectedNumber(); }
  std::vector<SumoVehicleState> Vehicles() override {
    std::vector<SumoVehicleState> out;
    for (const std::string& id : VELOPOSE_SUMO_NS::Vehicle::getIDList()) {
      const auto p = VELOPOSE_SUMO_NS::Vehicle::getPosition(id);
      const std::string type = VELOPOSE_SUMO_NS::Vehicle::getTypeID(id);
      auto vclass = vclass_of_type_.find(type);  // a type's class never changes: asked once
      if (vclass == vclass_of_type_.end()) {
        vclass = vclass_of_type_.emplace(type, VELOPOSE_SUMO_NS::VehicleType::getVehicleClass(type)).first;
      }
      out.push_back({id, type, vclass->second, p.x, p.y, VELOPOSE_SUMO_NS::Vehicle::getAngle(id),
                     VELOPOSE_SUMO_NS::Vehicle::getLength(id), VELOPOSE_SUMO_NS::Vehicle::getWidth(id),
                     VELOPOSE_SUMO_NS::Vehicle::getHeight(id)});
    }
    return out;
  }
  std::vector<Building> Buildings() override {
    std::vector<Building> out;
    for (const std::string& id : VELOPOSE_SUMO_NS::Polygon::getIDList()) {
      if (VELOPOSE_SUMO_NS::Polygon::getType(id) != "building") continue;
      Building b;
      for (const auto& p : VELOPOSE_SUMO_NS::Polygon::getShape(id).value) b.footprint.emplace_back(p.x, p.y);
      if (b.footprint.size() > 3 && b.footprint.front() == b.footprint.back()) b.footprint.pop_back();
      const std::string h = VELOPOSE_SUMO_NS::Polygon::getParameter(id, "height");
      char* end = nullptr;
      b.height = h.empty() ? 10.0 : std::strtod(h.c_str(), &end);
      if (!h.empty() && (*end != '\0' || !(b.height > 0) || !std::isfinite(b.height))) {
        throw std::invalid_argument("polygon '" + id + "': height must be a positive number, got '" + h + "'");
      }
      if (b.footprint.size() < 3) throw std::invalid_argument("polygon '" + id + "': fewer than three points");
      out.push_back(b);
    }
    return out;
  }
  void Close() override { VELOPOSE_SUMO_NS::Simulation::close(); }

 private:
  std::map<std::string, std::string> vclass_of_type_;
};

}  // namespace
}  // namespace velopose::sim
