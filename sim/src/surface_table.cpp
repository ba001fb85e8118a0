#include "surface_table.h"

#include <algorithm>
#include <cmath>

namespace velopose::sim {

SurfaceTable::SurfaceTable(const std::vector<SpinVehicle>& vehicles, const std::vector<const std::uint8_t*>& materials,
                           const std::vector<unsigned>& instance_ids, unsigned static_instance, bool motion) {
  for (unsigned id : instance_ids) rows_.resize(std::max<std::size_t>(rows_.size(), id + 1));
  rows_.resize(std::max<std::size_t>(rows_.size(), static_instance + 1));
  for (std::size_t k = 0; k < vehicles.size(); ++k) {
    const SpinVehicle& v = vehicles[k];
    const double yaw = v.box.pose.yaw, turn = motion ? WrapAngle(v.end.yaw - yaw) : 0.0;
    rows_[instance_ids[k]] = {v.box.id,
                              static_cast<float>(v.box.reflectivity),
                              static_cast<float>(std::cos(yaw)),
                              static_cast<float>(std::sin(yaw)),
                              static_cast<float>(turn),
                              static_cast<int>(k),
                              static_cast<float>(v.box.trim_to * v.box.height),
                              static_cast<float>(v.box.glass_from * v.box.height),
                              static_cast<float>(v.box.glass_to * v.box.height),
                              materials[k]};
  }
  rows_[static_instance] = Surface{};
}

}  // namespace velopose::sim
