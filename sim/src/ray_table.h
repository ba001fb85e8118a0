#pragma once
// The beams' rays in the sensor frame for every column of a spin (internal to velopose::sim).

#include <cstddef>
#include <vector>

#include "velopose/sim/hdl64e_model.h"

namespace velopose::sim {

// Every beam's origin and direction in the sensor frame at every column, the same for every
// spin. Structure of arrays per column: six rows of 64 floats (origin x, y, z, direction x, y,
// z), so that four consecutive beams of one row are one 16-byte load.
class RayTable {
 public:
  static constexpr int kBeams = 64;
  // Where a beam's values lie, in floats from At(column, beam).
  static constexpr std::size_t kOriginX = 0 * kBeams;
  static constexpr std::size_t kOriginY = 1 * kBeams;
  static constexpr std::size_t kOriginZ = 2 * kBeams;
  static constexpr std::size_t kDirectionX = 3 * kBeams;
  static constexpr std::size_t kDirectionY = 4 * kBeams;
  static constexpr std::size_t kDirectionZ = 5 * kBeams;
  static constexpr std::size_t kColumnFloats = 6 * kBeams;  // one column's block

  // Throws std::invalid_argument unless the model has 64 beams.
  explicit RayTable(const Hdl64eModel& model);

  int columns() const { return columns_; }
  // Beam `beam` of column `column`: its origin x; the other values at the offsets above.
  const float* At(int column, std::size_t beam) const {
    return &table_[static_cast<std::size_t>(column) * kColumnFloats + beam];
  }
  // Column `column`'s block of kColumnFloats floats.
  const float* Column(int column) const { return At(column, 0); }

 private:
  int columns_;
  std::vector<float> table_;
};

}  // namespace velopose::sim
