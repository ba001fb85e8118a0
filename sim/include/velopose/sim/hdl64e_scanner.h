#pragma once
// Ray-casts one spin of the HDL-64E S2 in a world of ground, static scenery and moving vehicle
// boxes with Embree, motion during the spin included.

#include <cstdint>
#include <memory>
#include <vector>

#include "velopose/sim/hdl64e_model.h"
#include "velopose/sim/scan.h"
#include "velopose/sim/world.h"

namespace velopose::sim {

class EmbreeScene;
class RayTable;
enum class LaneForm : int;

class Hdl64eScanner {
 public:
  // Builds the static part of the Embree scene once. Throws std::runtime_error if Embree fails.
  Hdl64eScanner(Hdl64eModel model, const StaticWorld& world);
  ~Hdl64eScanner();
  Hdl64eScanner(const Hdl64eScanner&) = delete;
  Hdl64eScanner& operator=(const Hdl64eScanner&) = delete;

  // One spin from `start` to `end` (end.time - start.time should be the spin's duration; the
  // poses in between are interpolated, the rotation by slerp). A vehicle present in only one of
  // the two states keeps that pose for the whole spin. Noise comes from a counter-based
  // generator keyed by `seed` and the ray: the same seed gives the same bytes with any number
  // of `threads` (0 = all cores). Throws std::invalid_argument for a vehicle with id 0, an id
  // used twice, a box that is not positive or a pose that is not finite.
  Scan Spin(const WorldState& start, const WorldState& end, std::uint64_t seed, std::int64_t frame = 0,
            int threads = 0);
  // The same into `scan`, reusing its memory: a loop over frames that passes the same Scan
  // avoids allocating (and, on a VM, page-faulting) 3 MB per spin.
  void Spin(const WorldState& start, const WorldState& end, std::uint64_t seed, Scan* scan, std::int64_t frame = 0,
            int threads = 0);

  const Hdl64eModel& model() const { return model_; }

  // For benchmarks: the limit of the hardware. Traces the rays of one spin, from the ego's pose
  // at the last Spin's start, against the scene as that Spin placed it, in the same 16-wide
  // coherent packets and nothing else (rays prepared once and cached). Returns the hits.
  std::size_t TraceBare(int threads = 0);

 private:
  Hdl64eModel model_;
  StaticWorld world_;
  std::unique_ptr<EmbreeScene> scene_;
  PlanarPose last_ego_;
  struct ChunkSlots;
  std::unique_ptr<ChunkSlots> slots_;  // Spin's returns per work unit, reused across spins
  std::unique_ptr<RayTable> rays_;  // the beams' rays in the sensor frame, per column
  std::vector<float> fading_table_;  // the calibrated model's fading quantiles (return_model.h)
  struct BarePackets;
  std::unique_ptr<BarePackets> bare_;
  LaneForm lane_form_;  // SSE where the build has it, else scalar (sim/src/lane_form.h)
  friend void SetLaneForm(Hdl64eScanner* scanner, LaneForm form);
};

// design.md's xy-occlusion: `target`'s footprint is behind other footprints (`others`, world
// frame) at every bearing it spans from `sensor_xy`, sampled every `bearing_step` radians.
bool XyOccluded(const Eigen::Vector2d& sensor_xy, const std::vector<Eigen::Vector2d>& target,
                const std::vector<std::vector<Eigen::Vector2d>>& others, double bearing_step);

}  // namespace velopose::sim
