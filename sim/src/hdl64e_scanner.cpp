// Hdl64eScanner: one spin as named steps. The vehicles paired and placed in the Embree scene
// (spin_motion.h, embree_scene.h), the surfaces they show (surface_table.h), the chunks traced
// in parallel (chunk_tracer.h, with the ray table of ray_table.h, the draws of noise_draws.h and
// the return model of return_lanes.h), the returns put in firing order, and the ground truth
// (ground_truth.h).
#include "velopose/sim/hdl64e_scanner.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <stdexcept>

#include "chunk_tracer.h"
#include "embree_scene.h"
#include "ground_truth.h"
#include "lane_form.h"
#include "ray_table.h"
#include "spin_motion.h"
#include "surface_table.h"

namespace velopose::sim {

struct Hdl64eScanner::ChunkSlots {
  std::vector<ChunkReturns> slot;
};

struct Hdl64eScanner::BarePackets {
  PlanarPose ego;
  std::vector<RTCRay16> rays;  // aligned by RTCRay16's own alignas(64)
};

Hdl64eScanner::Hdl64eScanner(Hdl64eModel model, const StaticWorld& world)
    : model_(std::move(model)),
      world_(world),
      scene_(std::make_unique<EmbreeScene>(world)),
      rays_(std::make_unique<RayTable>(model_)),
      lane_form_(kDefaultLaneForm) {}

Hdl64eScanner::~Hdl64eScanner() = default;

void SetLaneForm(Hdl64eScanner* scanner, LaneForm form) {
  if (form == LaneForm::kSse && !kHaveSse) throw std::invalid_argument("LaneForm::kSse: this build has no SSE");
  scanner->lane_form_ = form;
}

std::size_t Hdl64eScanner::TraceBare(int threads) {
  const int columns = rays_->columns();
  constexpr std::size_t kBeams = RayTable::kBeams;
  const std::size_t packets = static_cast<std::size_t>((columns + 3) / 4) * (kBeams / 4);
  if (!bare_ || bare_->ego.x != last_ego_.x || bare_->ego.y != last_ego_.y || bare_->ego.yaw != last_ego_.yaw) {
    bare_ = std::make_unique<BarePackets>();
    bare_->ego = last_ego_;
    bare_->rays.resize(packets);
    const PlanarPose sensor = Compose(last_ego_, model_.mount());
    const Eigen::Matrix3d R = Eigen::AngleAxisd(sensor.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Vector3d T(sensor.x, sensor.y, model_.params().mount_height);
    std::size_t k = 0;
    for (int c0 = 0; c0 < columns; c0 += 4) {
      for (std::size_t b0 = 0; b0 < kBeams; b0 += 4, ++k) {
        RTCRay16& r = bare_->rays[k];
        for (int lane = 0; lane < 16; ++lane) {
          // The same sensor-frame rays as Spin traces, from the table built once.
          const float* t = rays_->At(std::min(c0 + lane / 4, columns - 1), b0 + static_cast<std::size_t>(lane % 4));
          const Eigen::Vector3d o =
              R * Eigen::Vector3d(t[RayTable::kOriginX], t[RayTable::kOriginY], t[RayTable::kOriginZ]) + T;
          const Eigen::Vector3d d =
              R * Eigen::Vector3d(t[RayTable::kDirectionX], t[RayTable::kDirectionY], t[RayTable::kDirectionZ]);
          r.org_x[lane] = static_cast<float>(o.x());
          r.org_y[lane] = static_cast<float>(o.y());
          r.org_z[lane] = static_cast<float>(o.z());
          r.dir_x[lane] = static_cast<float>(d.x());
          r.dir_y[lane] = static_cast<float>(d.y());
          r.dir_z[lane] = static_cast<float>(d.z());
          r.tnear[lane] = 0.f;
          r.tfar[lane] = static_cast<float>(model_.params().max_range);
          r.time[lane] = 0.f;
          r.mask[lane] = 0xFFFFFFFFu;
          r.id[lane] = 0;
          r.flags[lane] = 0;
        }
      }
    }
  }
  RTCScene scene = scene_->scene();
  std::vector<std::size_t> hits(packets);
  tbb::task_arena& arena = scene_->Arena(threads);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, packets, 64), [&](const tbb::blocked_range<std::size_t>& r) {
      const FlushDenormals ftz;
      alignas(64) int valid[16];
      std::fill(valid, valid + 16, -1);
      for (std::size_t k = r.begin(); k != r.end(); ++k) {
        alignas(64) RTCRayHit16 rh;
        rh.ray = bare_->rays[k];
        IntersectCoherent16(scene, valid, &rh);
        std::size_t n = 0;
        for (int lane = 0; lane < 16; ++lane) n += rh.hit.geomID[lane] != RTC_INVALID_GEOMETRY_ID;
        hits[k] = n;
      }
    });
  });
  std::size_t total = 0;
  for (std::size_t h : hits) total += h;
  return total;
}

Scan Hdl64eScanner::Spin(const WorldState& start, const WorldState& end, std::uint64_t seed, std::int64_t frame,
                         int threads) {
  Scan scan;
  Spin(start, end, seed, &scan, frame, threads);
  return scan;
}

void Hdl64eScanner::Spin(const WorldState& start, const WorldState& end, std::uint64_t seed, Scan* scan,
                         std::int64_t frame, int threads) {
  const Hdl64eParams& p = model_.params();
  const std::vector<SpinVehicle> vehicles = PairVehicles(start, end, p.motion);

  // The vehicles into the scene. The top-level commit runs in the spin's arena, so that
  // Embree's build tasks (TBB) stay on its threads instead of calling workers into the implicit
  // arena, where they would spin beside the trace that follows.
  std::vector<std::pair<VehicleBox, PlanarPose>> placed;
  for (const SpinVehicle& v : vehicles) placed.push_back({v.box, v.end});
  tbb::task_arena& arena = scene_->Arena(threads);
  std::vector<const EmbreeScene::Body*> bodies;
  arena.execute([&] { bodies = scene_->SetVehicles(placed); });
  last_ego_ = start.ego;
  std::vector<const std::uint8_t*> materials(vehicles.size(), nullptr);
  for (std::size_t k = 0; k < vehicles.size(); ++k) materials[k] = bodies[k] ? bodies[k]->materials.data() : nullptr;
  const SurfaceTable surfaces(vehicles, materials, scene_->instance_ids(), scene_->static_instance(), p.motion);

  // The calibrated return model's fading factor per ray from a quantile table, built once.
  const bool calibrated = p.returns.kind == ReturnModelKind::kCalibrated;
  if (calibrated && fading_table_.size() != (1u << kFadingBits)) fading_table_ = FadingQuantiles(p.returns, 1 << kFadingBits);
  const SensorPath sensor{start.ego, p.motion ? end.ego : start.ego, model_.mount(), p.mount_height};
  const SpinContext context{&model_,
                            scene_->scene(),
                            rays_.get(),
                            &surfaces,
                            scene_->static_reflectivity(),
                            scene_->static_instance(),
                            ReturnConstants::Of(model_, calibrated ? fading_table_.data() : nullptr),
                            sensor,
                            SplitMix64(seed),
                            p.motion,
                            p.range_noise};

  // The chunks in parallel, each into its own slot. Per thread: points and summed firing
  // columns per vehicle; integers, so the totals do not depend on which thread traced what.
  const int chunks = ChunkCount(rays_->columns());
  if (!slots_) slots_ = std::make_unique<ChunkSlots>();
  if (slots_->slot.size() < static_cast<std::size_t>(chunks)) slots_->slot.resize(static_cast<std::size_t>(chunks));
  ChunkReturns* const slot = slots_->slot.data();
  tbb::enumerable_thread_specific<std::vector<std::uint64_t>> tallies(std::vector<std::uint64_t>(2 * vehicles.size(), 0));
  const LaneForm form = lane_form_;
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, chunks, 8), [&](const tbb::blocked_range<int>& r) {
      std::vector<std::uint64_t>& tally = tallies.local();
      for (int c = r.begin(); c != r.end(); ++c) TraceChunk(form, context, c, &slot[c], &tally);
    });
  });
  arena.execute([&] { OrderReturns(slot, chunks, &scan->points); });

  SpinTruthInputs truth{&p, &world_, &vehicles, {}, std::vector<std::uint64_t>(vehicles.size(), 0),
                        std::vector<std::uint64_t>(vehicles.size(), 0), sensor, start.time, model_.spin_duration(), frame};
  for (std::size_t k = 0; k < vehicles.size(); ++k) truth.outlines.push_back(bodies[k] ? &bodies[k]->outline : nullptr);
  for (const std::vector<std::uint64_t>& t : tallies) {
    for (std::size_t k = 0; k < vehicles.size(); ++k) {
      truth.points[k] += t[2 * k];
      truth.column_sum[k] += t[2 * k + 1];
    }
  }
  arena.execute([&] { scan->truth = SpinGroundTruth(truth); });
}

}  // namespace velopose::sim
