// The chunk tracer: a chunk's 16 packets of 16 rays packed from the ray table, traced with
// Embree, their draws made and the return model applied (chunk_tracer.h). The four-lane steps
// come in two forms, SseLanes and ScalarLanes, which give the same bits (lane_form.h).
#include "chunk_tracer.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "embree_scene.h"
#include "noise_draws.h"

namespace velopose::sim {
namespace {

// The sensor's pose in the world at each column of a chunk (the ego moves during the spin).
struct ColumnPoses {
  float cos_yaw[kColumnsPerChunk], sin_yaw[kColumnsPerChunk];
  float origin[kColumnsPerChunk][3];
  double spin_fraction[kColumnsPerChunk];  // firing time / spin duration
};

ColumnPoses PosesOf(const SpinContext& ctx, int c0) {
  ColumnPoses poses;
  const int columns = ctx.rays->columns();
  for (int k = 0; k < kColumnsPerChunk; ++k) {
    poses.spin_fraction[k] = ctx.model->firing_time(std::min(c0 + k, columns - 1)) / ctx.model->spin_duration();
    const PlanarPose sensor = ctx.sensor.Planar(poses.spin_fraction[k]);
    poses.cos_yaw[k] = static_cast<float>(std::cos(sensor.yaw));
    poses.sin_yaw[k] = static_cast<float>(std::sin(sensor.yaw));
    poses.origin[k][0] = static_cast<float>(sensor.x);
    poses.origin[k][1] = static_cast<float>(sensor.y);
    poses.origin[k][2] = static_cast<float>(ctx.sensor.mount_height);
  }
  return poses;
}

// Four beams of one column (`t` = RayTable::At(column, b0)) and where the sensor was when the
// column fired: Pack turns and moves them into lanes first..first+3 of a packet.
struct ColumnRays {
  const float* t;
  float cos_yaw, sin_yaw, x, y, z;
  float tfar, time;  // tfar < 0 disables the lanes
};

// Four lanes at a time with SSE.
struct SseLanes {
#if defined(__SSE2__)
  using Normals = __m128[4];
  static void Pack(const ColumnRays& r, int first, RTCRayHit16* rh) {
    const float* t = r.t;
    const __m128 ox = _mm_loadu_ps(t + RayTable::kOriginX), oy = _mm_loadu_ps(t + RayTable::kOriginY);
    const __m128 oz = _mm_loadu_ps(t + RayTable::kOriginZ);
    const __m128 dx = _mm_loadu_ps(t + RayTable::kDirectionX), dy = _mm_loadu_ps(t + RayTable::kDirectionY);
    const __m128 dz = _mm_loadu_ps(t + RayTable::kDirectionZ);
    const __m128 c = _mm_set1_ps(r.cos_yaw), sn = _mm_set1_ps(r.sin_yaw);
    _mm_storeu_ps(&rh->ray.org_x[first], _mm_add_ps(_mm_sub_ps(_mm_mul_ps(c, ox), _mm_mul_ps(sn, oy)), _mm_set1_ps(r.x)));
    _mm_storeu_ps(&rh->ray.org_y[first], _mm_add_ps(_mm_add_ps(_mm_mul_ps(sn, ox), _mm_mul_ps(c, oy)), _mm_set1_ps(r.y)));
    _mm_storeu_ps(&rh->ray.org_z[first], _mm_add_ps(oz, _mm_set1_ps(r.z)));
    _mm_storeu_ps(&rh->ray.dir_x[first], _mm_sub_ps(_mm_mul_ps(c, dx), _mm_mul_ps(sn, dy)));
    _mm_storeu_ps(&rh->ray.dir_y[first], _mm_add_ps(_mm_mul_ps(sn, dx), _mm_mul_ps(c, dy)));
    _mm_storeu_ps(&rh->ray.dir_z[first], dz);
    _mm_storeu_ps(&rh->ray.tnear[first], _mm_setzero_ps());
    _mm_storeu_ps(&rh->ray.tfar[first], _mm_set1_ps(r.tfar));
    _mm_storeu_ps(&rh->ray.time[first], _mm_set1_ps(r.time));
  }
  static void Draw(const std::uint64_t (&bits)[16], bool range_noise, Normals& z) {
    if (range_noise) {
      NormalDraws16Sse(bits, z);
    } else {
      for (__m128& v : z) v = _mm_setzero_ps();
    }
  }
  static void Returns(const ReturnConstants& c, const HitLanes& h, const LaneInputs& in, const Normals& z, int k,
                      LaneReturns* out) {
    ReturnLanesSse(c, h, in, z[k], out);
  }
#endif
};

// One lane at a time, the same float operations in the same order.
struct ScalarLanes {
  using Normals = float[4][4];
  static void Pack(const ColumnRays& r, int first, RTCRayHit16* rh) {
    for (int j = 0; j < 4; ++j) {
      const float* t = r.t + j;
      const float ox = t[RayTable::kOriginX], oy = t[RayTable::kOriginY], oz = t[RayTable::kOriginZ];
      const float dx = t[RayTable::kDirectionX], dy = t[RayTable::kDirectionY], dz = t[RayTable::kDirectionZ];
      const int lane = first + j;
      rh->ray.org_x[lane] = r.cos_yaw * ox - r.sin_yaw * oy + r.x;
      rh->ray.org_y[lane] = r.sin_yaw * ox + r.cos_yaw * oy + r.y;
      rh->ray.org_z[lane] = oz + r.z;
      rh->ray.dir_x[lane] = r.cos_yaw * dx - r.sin_yaw * dy;
      rh->ray.dir_y[lane] = r.sin_yaw * dx + r.cos_yaw * dy;
      rh->ray.dir_z[lane] = dz;
      rh->ray.tnear[lane] = 0.f;
      rh->ray.tfar[lane] = r.tfar;
      rh->ray.time[lane] = r.time;
    }
  }
  static void Draw(const std::uint64_t (&bits)[16], bool range_noise, Normals& z) {
    if (range_noise) {
      NormalDraws16Scalar(bits, z);
    } else {
      std::fill(&z[0][0], &z[0][0] + 16, 0.f);
    }
  }
  static void Returns(const ReturnConstants& c, const HitLanes& h, const LaneInputs& in, const Normals& z, int k,
                      LaneReturns* out) {
    ReturnLanesScalar(c, h, in, z[k], out);
  }
};

// The 16 rays of packet (c0.., b0..) into `rh`: lanes 4k..4k+3 are beams b0..b0+3 of column
// c0 + k; columns past the spin's end are disabled in `valid`.
template <class Lanes>
void PackPacket(const SpinContext& ctx, const ColumnPoses& poses, int c0, std::size_t b0, RTCRayHit16* rh, int* valid) {
  const int columns = ctx.rays->columns();
  const float max_range = ctx.returns.max_range;
  for (int k = 0; k < kColumnsPerChunk; ++k) {
    const int column = c0 + k;
    const bool active = column < columns;
    for (int j = 0; j < 4; ++j) valid[4 * k + j] = active ? -1 : 0;
    const ColumnRays r{ctx.rays->At(active ? column : columns - 1, b0),
                       poses.cos_yaw[k],
                       poses.sin_yaw[k],
                       poses.origin[k][0],
                       poses.origin[k][1],
                       poses.origin[k][2],
                       active ? max_range : -1.0f,
                       ctx.motion ? static_cast<float>(poses.spin_fraction[k]) : 0.0f};
    Lanes::Pack(r, 4 * k, rh);
  }
  for (int lane = 0; lane < 16; ++lane) {
    rh->ray.mask[lane] = 0xFFFFFFFFu;
    rh->ray.id[lane] = static_cast<unsigned>(lane);
    rh->ray.flags[lane] = 0;
  }
}

// Lanes first..first+3 of a traced packet: what each hit (the static mesh's reflectivity per
// triangle, a vehicle's its own; 0 for a miss) and its draws. Embree gives the normal in the
// instanced scene's frame: the world's for the static mesh, the unit box's or the body mesh's
// for a vehicle, turned by its yaw at the firing time in the return model.
LaneInputs GatherLanes(const SpinContext& ctx, const RTCRayHit16& rh, int first, const std::uint64_t* bits) {
  LaneInputs in;
  for (int j = 0; j < 4; ++j) {
    const int lane = first + j;
    const bool hit = rh.hit.geomID[lane] != RTC_INVALID_GEOMETRY_ID;
    const Surface* s = &(*ctx.surfaces)[hit ? rh.hit.instID[0][lane] : ctx.static_instance];
    in.surface[j] = s;
    in.reflectivity[j] = !hit ? 0.f : s->reflectivity >= 0 ? s->reflectivity : ctx.static_reflectivity[rh.hit.primID[lane]];
    in.bits[j] = bits[j];
  }
  return in;
}

HitLanes HitsOf(const RTCRayHit16& rh, int first) {
  return {&rh.ray.tfar[first],  &rh.hit.Ng_x[first],  &rh.hit.Ng_y[first],    &rh.hit.Ng_z[first], &rh.ray.dir_x[first],
          &rh.ray.dir_y[first], &rh.ray.dir_z[first], &rh.ray.org_z[first], &rh.hit.primID[first]};
}

// The next chunk's rays (6 kB of the 3 MB table) into the cache while this one is traced, a
// 16th with each packet: a thread's chunks are consecutive ranges, so it is most often the
// thread's next.
class NextChunkPrefetch {
 public:
  NextChunkPrefetch(const RayTable& rays, int c0) {
    const int next_columns = std::max(0, std::min(kColumnsPerChunk, rays.columns() - c0 - kColumnsPerChunk));
    const int next_c0 = next_columns > 0 ? c0 + kColumnsPerChunk : c0;  // stays inside the table
    next_ = reinterpret_cast<const char*>(rays.Column(next_c0));
    lines_ = next_columns * static_cast<int>(RayTable::kColumnFloats * sizeof(float)) / 64;
  }
  // The share of packet b0 (of 16): six cache lines.
  void Packet(std::size_t b0) const {
    for (int line = static_cast<int>(b0) * 6 / 4, last = std::min(lines_, line + 6); line < last; ++line) {
      __builtin_prefetch(next_ + 64 * line, 0, 3);
    }
  }

 private:
  const char* next_;
  int lines_;
};

// The glass returns of one packet (ReturnModelParams::cabin_depth): each point moves along its
// beam by a drawn depth behind the pane, or to the first surface behind the pane where that is
// nearer, found by a second trace of the packet's glass lanes from just past the pane.
class CabinReturns {
 public:
  // Lane `lane` of packet `rh`, whose point is out->found[k][ring], was glass.
  void Add(const SpinContext& ctx, const RTCRayHit16& rh, int lane, std::uint64_t bits, const float* ray, int k,
           std::size_t ring) {
    const float depth = CabinDepthDraw(bits, ctx.returns.cabin_depth);
    constexpr float kPast = 1e-3f;  // the second trace starts this far past the pane [m]
    const float tfar = rh.ray.tfar[lane];
    const int n = count_++;
    q_.ray.org_x[n] = rh.ray.org_x[lane];
    q_.ray.org_y[n] = rh.ray.org_y[lane];
    q_.ray.org_z[n] = rh.ray.org_z[lane];
    q_.ray.dir_x[n] = rh.ray.dir_x[lane];
    q_.ray.dir_y[n] = rh.ray.dir_y[lane];
    q_.ray.dir_z[n] = rh.ray.dir_z[lane];
    q_.ray.tnear[n] = tfar + kPast;
    q_.ray.tfar[n] = tfar + depth;
    q_.ray.time[n] = rh.ray.time[lane];
    q_.ray.mask[n] = 0xFFFFFFFFu;
    q_.ray.id[n] = 0;
    q_.ray.flags[n] = 0;
    q_.hit.geomID[n] = RTC_INVALID_GEOMETRY_ID;
    q_.hit.instID[0][n] = RTC_INVALID_GEOMETRY_ID;
    valid_[n] = q_.ray.tfar[n] > q_.ray.tnear[n] ? -1 : 0;
    pane_[n] = tfar;
    depth_[n] = depth;
    ray_[n] = ray;
    k_[n] = k;
    ring_[n] = ring;
  }

  // The second trace of the lanes added, one packet; the points moved; the batch emptied.
  void Apply(const SpinContext& ctx, ChunkReturns* out) {
    if (count_ == 0) return;
    for (int n = count_; n < 16; ++n) valid_[n] = 0;
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    rtcIntersect16(valid_, ctx.scene, &context, &q_);
    for (int n = 0; n < count_; ++n) {
      float depth = depth_[n];
      if (valid_[n] != 0 && q_.hit.geomID[n] != RTC_INVALID_GEOMETRY_ID) depth = q_.ray.tfar[n] - pane_[n];
      ScanPoint& p = out->found[k_[n]][ring_[n]];
      p.x += depth * ray_[n][RayTable::kDirectionX];
      p.y += depth * ray_[n][RayTable::kDirectionY];
      p.z += depth * ray_[n][RayTable::kDirectionZ];
    }
    count_ = 0;
  }

 private:
  alignas(64) RTCRayHit16 q_;
  alignas(64) int valid_[16];
  float pane_[16], depth_[16];
  const float* ray_[16];
  int k_[16];
  std::size_t ring_[16];
  int count_ = 0;
};

template <class Lanes>
void TraceChunkIn(const SpinContext& ctx, int chunk, ChunkReturns* out, std::vector<std::uint64_t>* tally) {
  const FlushDenormals ftz;
  const int columns = ctx.rays->columns();
  const int c0 = chunk * kColumnsPerChunk;
  const NextChunkPrefetch prefetch(*ctx.rays, c0);
  const ColumnPoses poses = PosesOf(ctx, c0);
  std::uint64_t has[kColumnsPerChunk] = {0, 0, 0, 0};  // bit r: ring r returned
  CabinReturns cabin;
  for (std::size_t b0 = 0; b0 < RayTable::kBeams; b0 += 4) {
    prefetch.Packet(b0);
    alignas(64) RTCRayHit16 rh;
    alignas(64) int valid[16];
    PackPacket<Lanes>(ctx, poses, c0, b0, &rh, valid);
    IntersectCoherent16(ctx.scene, valid, &rh);
    // One counter-based draw per ray (beams are in ring order: ring = b0 + j), the noise's
    // normal quantiles for the 16 lanes at once.
    std::uint64_t bits[16];
    for (int k = 0; k < kColumnsPerChunk; ++k) {
      for (int j = 0; j < 4; ++j) bits[4 * k + j] = RayBits(ctx.seed_key, c0 + k, b0 + static_cast<std::size_t>(j));
    }
    typename Lanes::Normals normals;
    Lanes::Draw(bits, ctx.range_noise, normals);
    // The returns, four lanes (one column, beams b0..b0+3) at a time.
    for (int k = 0; k < kColumnsPerChunk; ++k) {
      const int column = c0 + k;
      if (column >= columns) break;
      const int first = 4 * k;
      // Four lanes that all missed (sky, or nothing within range) return nothing: skip their
      // lookups, draws and arithmetic. (All-ones is RTC_INVALID_GEOMETRY_ID.)
      if ((rh.hit.geomID[first] & rh.hit.geomID[first + 1] & rh.hit.geomID[first + 2] & rh.hit.geomID[first + 3]) ==
          RTC_INVALID_GEOMETRY_ID) {
        continue;
      }
      LaneInputs in = GatherLanes(ctx, rh, first, &bits[first]);
      in.spin_fraction = static_cast<float>(poses.spin_fraction[k]);
      in.rays = ctx.rays->At(column, b0);
      in.ring0 = static_cast<int>(b0);
      LaneReturns r;
      Lanes::Returns(ctx.returns, HitsOf(rh, first), in, normals, k, &r);
      if (r.mask == 0) continue;
      const float time = static_cast<float>(ctx.model->firing_time(column));
      for (int j = 0; j < 4; ++j) {
        if (!(r.mask & (1 << j))) continue;
        const std::size_t ring = b0 + static_cast<std::size_t>(j);
        const Surface& s = *in.surface[j];
        out->found[k][ring] = {r.x[j], r.y[j], r.z[j], r.intensity[j], static_cast<std::uint16_t>(ring), time, s.label};
        if ((r.glass & (1 << j)) && ctx.returns.cabin_depth > 0.f) cabin.Add(ctx, rh, first + j, in.bits[j], in.rays + j, k, ring);
        has[k] |= std::uint64_t{1} << ring;
        if (s.vehicle >= 0) {  // points and the sum of their firing columns, per vehicle
          ++(*tally)[2 * static_cast<std::size_t>(s.vehicle)];
          (*tally)[2 * static_cast<std::size_t>(s.vehicle) + 1] += static_cast<std::uint64_t>(column);
        }
      }
    }
    cabin.Apply(ctx, out);
  }
  for (int k = 0; k < kColumnsPerChunk; ++k) out->has[k] = has[k];
}

}  // namespace

void TraceChunk(LaneForm form, const SpinContext& context, int chunk, ChunkReturns* out, std::vector<std::uint64_t>* tally) {
#if defined(__SSE2__)
  if (form == LaneForm::kSse) return TraceChunkIn<SseLanes>(context, chunk, out, tally);
#else
  if (form == LaneForm::kSse) throw std::invalid_argument("LaneForm::kSse: this build has no SSE");
#endif
  TraceChunkIn<ScalarLanes>(context, chunk, out, tally);
}

void OrderReturns(const ChunkReturns* chunks, int count, std::vector<ScanPoint>* points) {
  // Each chunk's place from the counts before it, then the chunks put there in parallel.
  std::vector<std::size_t> offset(static_cast<std::size_t>(count) + 1, 0);
  for (int c = 0; c < count; ++c) {
    std::size_t n = 0;
    for (int k = 0; k < kColumnsPerChunk; ++k) n += static_cast<std::size_t>(__builtin_popcountll(chunks[c].has[k]));
    offset[static_cast<std::size_t>(c) + 1] = offset[static_cast<std::size_t>(c)] + n;
  }
  points->resize(offset.back());  // reuses the capacity of a Scan passed in again
  ScanPoint* const dst = points->data();
  tbb::parallel_for(tbb::blocked_range<int>(0, count, 32), [&](const tbb::blocked_range<int>& r) {
    for (int c = r.begin(); c != r.end(); ++c) {
      ScanPoint* to = dst + offset[static_cast<std::size_t>(c)];
      for (int k = 0; k < kColumnsPerChunk; ++k) {
        for (std::uint64_t bits = chunks[c].has[k]; bits != 0; bits &= bits - 1) *to++ = chunks[c].found[k][__builtin_ctzll(bits)];
      }
    }
  });
}

}  // namespace velopose::sim
