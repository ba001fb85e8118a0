#include "ray_table.h"

#include <stdexcept>

#include <Eigen/Core>

namespace velopose::sim {

RayTable::RayTable(const Hdl64eModel& model) : columns_(model.firings_per_spin()) {
  const std::vector<Beam>& beams = model.beams();
  if (beams.size() != kBeams) throw std::invalid_argument("Hdl64eScanner: the HDL-64E has 64 beams");
  table_.resize(static_cast<std::size_t>(columns_) * kColumnFloats);
  for (int c = 0; c < columns_; ++c) {
    for (std::size_t b = 0; b < beams.size(); ++b) {
      Eigen::Vector3d o, d;
      model.Ray(beams[b], c, &o, &d);
      float* t = &table_[static_cast<std::size_t>(c) * kColumnFloats + b];
      t[kOriginX] = static_cast<float>(o.x());
      t[kOriginY] = static_cast<float>(o.y());
      t[kOriginZ] = static_cast<float>(o.z());
      t[kDirectionX] = static_cast<float>(d.x());
      t[kDirectionY] = static_cast<float>(d.y());
      t[kDirectionZ] = static_cast<float>(d.z());
    }
  }
}

}  // namespace velopose::sim
