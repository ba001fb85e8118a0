#include "velopose/estimator/likelihood_field_model.h"

#include <algorithm>
#include <cmath>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace velopose::estimator {
namespace {

constexpr int kMaxBreakpoints = 16;

// P(X <= t) for X ~ N(mean, sigma^2): the 1D factor of every quarter-plane integral in Eq. 4.
inline double Phi(double t, double mean, double inv_sqrt2_sigma) {
  return 0.5 * (1.0 + std::erf((t - mean) * inv_sqrt2_sigma));
}

// Offsets of a visible band from its edge at inflation w: `inner` into the box, `outer` out of
// it (LikelihoodFieldParams::BandPlacement), widened by w on both sides (Section III-B).
struct BandOffsets {
  double inner;
  double outer;
};
BandOffsets BandOffsetsFor(const LikelihoodFieldParams& p, double c, double w) {
  using Placement = LikelihoodFieldParams::BandPlacement;
  // k = a_o^2 - a_i^2 puts the optimum of the smoothed weight profile across the edge on it.
  const double k = 2.0 * p.sigma * p.sigma * std::log((c - p.c_outside) / (c - p.c_inside));
  switch (p.band_placement) {
    case Placement::kOutside:
      return {w, std::sqrt(k) + w};
    case Placement::kBalanced: {
      const double diff = k / p.visible_band;  // a_o - a_i, with a_o + a_i = Delta
      return {0.5 * (p.visible_band - diff) + w, 0.5 * (p.visible_band + diff) + w};
    }
    case Placement::kStraddle:
      break;
  }
  return {0.5 * p.visible_band + w, 0.5 * p.visible_band + w};
}

RegionLayout BuildLayout(const std::vector<LikelihoodFieldModel::WeightedRect>& regions) {
  RegionLayout layout;
  for (const auto& r : regions) {
    layout.xs.insert(layout.xs.end(), {r.rect.x0, r.rect.x1});
    layout.ys.insert(layout.ys.end(), {r.rect.y0, r.rect.y1});
  }
  for (auto* v : {&layout.xs, &layout.ys}) {
    std::sort(v->begin(), v->end());
    v->erase(std::unique(v->begin(), v->end()), v->end());
  }
  const std::size_t nx = layout.xs.size() - 1;
  const std::size_t ny = layout.ys.size() - 1;
  layout.weights.assign(nx * ny, 0.0);
  // Paint in order at each cell's centre: cells never straddle a region edge.
  for (std::size_t i = 0; i < nx; ++i) {
    const double cx = 0.5 * (layout.xs[i] + layout.xs[i + 1]);
    for (std::size_t j = 0; j < ny; ++j) {
      const double cy = 0.5 * (layout.ys[j] + layout.ys[j + 1]);
      for (const auto& r : regions) {
        if (cx > r.rect.x0 && cx < r.rect.x1 && cy > r.rect.y0 && cy < r.rect.y1) {
          layout.weights[i * ny + j] = r.weight;
        }
      }
    }
  }
  return layout;
}

}  // namespace

double QuarterPlaneIntegral(const Eigen::Vector2d& q, const Eigen::Vector2d& corner, double sigma) {
  // Eq. 4: 1/4 (1 + erf((x_i - x_a) / (sqrt 2 sigma))) (1 + erf((y_i - y_a) / (sqrt 2 sigma))).
  const double s = 1.0 / (std::sqrt(2.0) * sigma);
  return 0.25 * (1.0 + std::erf((q.x() - corner.x()) * s)) * (1.0 + std::erf((q.y() - corner.y()) * s));
}

double RectangleIntegral(const Eigen::Vector2d& q, const Rect& r, double sigma) {
  const double i_d = QuarterPlaneIntegral(q, {r.x0, r.y0}, sigma);
  const double i_b = QuarterPlaneIntegral(q, {r.x1, r.y1}, sigma);
  const double i_a = QuarterPlaneIntegral(q, {r.x1, r.y0}, sigma);
  const double i_c = QuarterPlaneIntegral(q, {r.x0, r.y1}, sigma);
  return i_d + i_b - i_a - i_c;  // Eq. 4
}

Eigen::Vector2d SensorInVehicleFrame(const Pose2& pose, const Eigen::Vector2d& sensor_origin) {
  // Eq. 3: q^V = R(theta)^T (q - (x, y)).
  const double c = std::cos(pose.yaw);
  const double s = std::sin(pose.yaw);
  const double dx = sensor_origin.x() - pose.x;
  const double dy = sensor_origin.y() - pose.y;
  return {c * dx + s * dy, -s * dx + c * dy};
}

Visibility VisibleSides(const Eigen::Vector2d& o, double length, double width) {
  // Edge y = +W/2 has centre (0, W/2) and normal (0, 1): visible iff (o - centre) . n > 0, i.e.
  // o.y > W/2; its mirror y = -W/2 iff o.y < -W/2. Likewise the width sides with o.x and L/2.
  int v = kNoSide;
  if (std::abs(o.y()) > 0.5 * width) v |= kLengthSide;
  if (std::abs(o.x()) > 0.5 * length) v |= kWidthSide;
  return static_cast<Visibility>(v);
}

double RegionLayout::WeightAt(const Eigen::Vector2d& p) const {
  if (p.x() <= xs.front() || p.x() >= xs.back() || p.y() <= ys.front() || p.y() >= ys.back()) {
    return 0.0;
  }
  const std::size_t i = std::upper_bound(xs.begin(), xs.end(), p.x()) - xs.begin() - 1;
  const std::size_t j = std::upper_bound(ys.begin(), ys.end(), p.y()) - ys.begin() - 1;
  return weights[i * (ys.size() - 1) + j];
}

LikelihoodFieldModel::LikelihoodFieldModel(const LikelihoodFieldParams& params, double inflation)
    : params_(params), inflation_(inflation) {
  const BandOffsets b = BandOffsetsFor(params_, params_.c_length_side, inflation);
  band_inner_ = b.inner;
  band_outer_ = b.outer;
  for (int v = 0; v < 4; ++v) layouts_[v] = BuildLayout(Regions(static_cast<Visibility>(v)));
}

std::vector<LikelihoodFieldModel::WeightedRect> LikelihoodFieldModel::Regions(Visibility vis) const {
  const LikelihoodFieldParams& p = params_;
  const double hx = 0.5 * p.length;
  const double hy = 0.5 * p.width;
  const double o = p.outside_band;
  const double w = inflation_;
  const BandOffsets b0 = BandOffsetsFor(p, p.c_length_side, w);
  const BandOffsets b1 = BandOffsetsFor(p, p.c_width_side, w);
  // Clip the (inflated) bands to the box plus the outside band (Fig. 3).
  const double in0 = std::min(b0.inner, p.width), out0 = std::min(b0.outer, o);
  const double in1 = std::min(b1.inner, p.length), out1 = std::min(b1.outer, o);
  const double end = std::min(w, o);
  const bool length_visible = vis & kLengthSide;
  const bool width_visible = vis & kWidthSide;

  std::vector<WeightedRect> regions;
  regions.push_back({{-hx - o, hx + o, -hy - o, hy + o}, p.c_outside});  // R3
  // Weight 0 between R3 and the hidden edges (params.h, hidden_edge_gap), and over the outer
  // corners beyond a visible band's end: a face's end points spill there, and with c3 they
  // score less than on the band of a longer side, which favours the 90-degree flip of a car
  // seen end-on. In the mirrored frame x = -L/2 and y = -W/2 are always hidden.
  const double g = std::min(p.hidden_edge_gap, o);
  if (g > 0) {
    const double gx1 = hx + (width_visible ? out1 : g), gy1 = hy + (length_visible ? out0 : g);
    regions.push_back({{-hx - g, gx1, -hy - g, gy1}, 0.0});
  }
  regions.push_back({{-hx, hx, -hy, hy}, p.c_inside});                   // R2
  // The bands end at the corners (plus w when inflated). Extending one round the corner, over
  // the other band's outer part, gives a broadside car's end points a stretch of band to slide
  // into as soon as the end face counts as visible: measured, a 0.1 m slide and a 2 degree turn.
  if (length_visible) regions.push_back({{-hx - end, hx + end, hy - in0, hy + out0}, p.c_length_side});  // R0
  if (width_visible) regions.push_back({{hx - in1, hx + out1, -hy - end, hy + end}, p.c_width_side});   // R1
  return regions;
}

double LikelihoodFieldModel::PointScore(const Eigen::Vector2d& q, Visibility vis) const {
  const RegionLayout& l = layouts_[vis];
  const double s = 1.0 / (std::sqrt(2.0) * params_.sigma);
  const std::size_t nx = l.xs.size(), ny = l.ys.size();
  double dx[kMaxBreakpoints], dy[kMaxBreakpoints];
  // Separable Eq. 4: the probability mass of each cell is (Phi_x difference) x (Phi_y difference).
  double prev = Phi(l.xs[0], q.x(), s);
  for (std::size_t i = 1; i < nx; ++i) {
    const double cur = Phi(l.xs[i], q.x(), s);
    dx[i - 1] = cur - prev;
    prev = cur;
  }
  prev = Phi(l.ys[0], q.y(), s);
  for (std::size_t j = 1; j < ny; ++j) {
    const double cur = Phi(l.ys[j], q.y(), s);
    dy[j - 1] = cur - prev;
    prev = cur;
  }
  double sum = 0.0;
  for (std::size_t i = 0; i + 1 < nx; ++i) {
    double row = 0.0;
    for (std::size_t j = 0; j + 1 < ny; ++j) row += l.weights[i * (ny - 1) + j] * dy[j];
    sum += dx[i] * row;
  }
  return sum;
}

Eigen::Vector2d LikelihoodFieldModel::support_half_extent() const {
  return {0.5 * params_.length + params_.outside_band + 5 * params_.sigma,
          0.5 * params_.width + params_.outside_band + 5 * params_.sigma};
}

double PaperAlpha(const LikelihoodFieldParams& params) {
  const LikelihoodFieldModel model(params, 0.0);
  const RegionLayout& l = model.layout(kBothSides);
  double sum = 0.0;
  const std::size_t ny = l.ys.size() - 1;
  for (std::size_t i = 0; i + 1 < l.xs.size(); ++i) {
    for (std::size_t j = 0; j < ny; ++j) {
      const double c = l.weights[i * ny + j];
      sum += c * c * (l.xs[i + 1] - l.xs[i]) * (l.ys[j + 1] - l.ys[j]);
    }
  }
  return 1.0 / std::sqrt(sum);
}

PrecomputedField::PrecomputedField(const LikelihoodFieldModel& model, double resolution, FieldLookup lookup)
    : nearest_(lookup == FieldLookup::kNearest) {
  const Eigen::Vector2d half = model.support_half_extent();
  nx_ = static_cast<int>(std::ceil(2 * half.x() / resolution)) + 3;
  ny_ = static_cast<int>(std::ceil(2 * half.y() / resolution)) + 3;
  x0_ = static_cast<float>(-half.x() - resolution);
  y0_ = static_cast<float>(-half.y() - resolution);
  inv_resolution_ = static_cast<float>(1.0 / resolution);
  // The largest floats below nx - 1 and ny - 1: a clamped coordinate truncates to at most
  // nx - 2, so the bilinear read of cell (ix, ix + 1) stays in the grid for any grid size.
  max_gx_ = std::nextafter(static_cast<float>(nx_ - 1), 0.f);
  max_gy_ = std::nextafter(static_cast<float>(ny_ - 1), 0.f);
  const double s = 1.0 / (std::sqrt(2.0) * model.params().sigma);
  for (int v = 0; v < 4; ++v) {
    const RegionLayout& l = model.layout(static_cast<Visibility>(v));
    const std::size_t cx = l.xs.size() - 1, cy = l.ys.size() - 1;
    // Separable evaluation of PointScore over the grid: per column the x masses of each cell
    // column, per row the weighted y sums, then one dot product per grid node.
    std::vector<double> mass_x(static_cast<std::size_t>(nx_) * cx);
    for (int ix = 0; ix < nx_; ++ix) {
      const double x = x0_ + ix * resolution;
      for (std::size_t i = 0; i < cx; ++i) {
        mass_x[ix * cx + i] = Phi(l.xs[i + 1], x, s) - Phi(l.xs[i], x, s);
      }
    }
    std::vector<float>& grid = grids_[v];
    grid.assign(static_cast<std::size_t>(nx_) * ny_, 0.f);
    std::vector<double> row(cx);
    for (int iy = 1; iy + 1 < ny_; ++iy) {  // border rows and columns stay 0 (see Lookup)
      const double y = y0_ + iy * resolution;
      std::fill(row.begin(), row.end(), 0.0);
      for (std::size_t j = 0; j < cy; ++j) {
        const double my = Phi(l.ys[j + 1], y, s) - Phi(l.ys[j], y, s);
        for (std::size_t i = 0; i < cx; ++i) row[i] += l.weights[i * cy + j] * my;
      }
      for (int ix = 1; ix + 1 < nx_; ++ix) {
        double sum = 0.0;
        for (std::size_t i = 0; i < cx; ++i) sum += mass_x[ix * cx + i] * row[i];
        grid[static_cast<std::size_t>(iy) * nx_ + ix] = static_cast<float>(sum);
      }
    }
  }
}

#if defined(__SSE2__)
namespace {

// Four points into a field's grid coordinates, clamped into the grid: A (p - t), then
// (q - origin) / resolution, the float operations of Lookup lane by lane.
struct GridCoordinates4 {
  __m128 m00, m01, m10, m11, tx, ty, x0, y0, inv, max_x, max_y;
  GridCoordinates4(float a00, float a01, float a10, float a11, float tx_, float ty_, float x0_, float y0_, float inv_,
                   float max_x_, float max_y_)
      : m00(_mm_set1_ps(a00)), m01(_mm_set1_ps(a01)), m10(_mm_set1_ps(a10)), m11(_mm_set1_ps(a11)),
        tx(_mm_set1_ps(tx_)), ty(_mm_set1_ps(ty_)), x0(_mm_set1_ps(x0_)), y0(_mm_set1_ps(y0_)), inv(_mm_set1_ps(inv_)),
        max_x(_mm_set1_ps(max_x_)), max_y(_mm_set1_ps(max_y_)) {}
  void operator()(const float* xs, const float* ys, __m128* gx, __m128* gy) const {
    const __m128 dx = _mm_sub_ps(_mm_loadu_ps(xs), tx);
    const __m128 dy = _mm_sub_ps(_mm_loadu_ps(ys), ty);
    const __m128 qx = _mm_add_ps(_mm_mul_ps(m00, dx), _mm_mul_ps(m01, dy));
    const __m128 qy = _mm_add_ps(_mm_mul_ps(m10, dx), _mm_mul_ps(m11, dy));
    const __m128 zero = _mm_setzero_ps();
    *gx = _mm_min_ps(_mm_max_ps(_mm_mul_ps(_mm_sub_ps(qx, x0), inv), zero), max_x);
    *gy = _mm_min_ps(_mm_max_ps(_mm_mul_ps(_mm_sub_ps(qy, y0), inv), zero), max_y);
  }
};

}  // namespace
#endif

double PrecomputedField::WeightedSumNearest(const float* xs, const float* ys, const float* ws, std::size_t n, float a00,
                                            float a01, float a10, float a11, float tx, float ty, Visibility vis) const {
  // Nodes at x0 + i * resolution: the nearest is the truncation of the grid coordinate taken from
  // half a cell lower; the clamp keeps it within the zero border as in Lookup.
  const float* grid = grids_[vis].data();
  const float x0 = x0_ - 0.5f / inv_resolution_, y0 = y0_ - 0.5f / inv_resolution_;
  std::size_t i = 0;
  float partial[4] = {0.f, 0.f, 0.f, 0.f};
#if defined(__SSE2__)
  // The same float operations as the scalar loop below, lane by lane.
  const GridCoordinates4 to_grid(a00, a01, a10, a11, tx, ty, x0, y0, inv_resolution_, max_gx_, max_gy_);
  const __m128i vnx = _mm_set1_epi32(nx_);
  __m128 acc = _mm_setzero_ps();
  alignas(16) std::int32_t idx[4];
  for (; i + 4 <= n; i += 4) {
    __m128 gx, gy;
    to_grid(xs + i, ys + i, &gx, &gy);
    const __m128i jx = _mm_cvttps_epi32(gx), jy = _mm_cvttps_epi32(gy);
    // iy * nx + ix in 32 bits (a grid holds far fewer than 2^31 nodes); SSE2 multiplies the
    // even lanes, so the odd ones are shifted down and multiplied apart.
    const __m128i even = _mm_mul_epu32(jy, vnx);
    const __m128i odd = _mm_mul_epu32(_mm_srli_si128(jy, 4), vnx);
    const __m128i rows = _mm_unpacklo_epi32(_mm_shuffle_epi32(even, _MM_SHUFFLE(0, 0, 2, 0)),
                                            _mm_shuffle_epi32(odd, _MM_SHUFFLE(0, 0, 2, 0)));
    _mm_store_si128(reinterpret_cast<__m128i*>(idx), _mm_add_epi32(rows, jx));
    const __m128 v = _mm_setr_ps(grid[idx[0]], grid[idx[1]], grid[idx[2]], grid[idx[3]]);
    acc = _mm_add_ps(acc, _mm_mul_ps(_mm_loadu_ps(ws + i), v));
  }
  _mm_storeu_ps(partial, acc);
#endif
  for (; i < n; ++i) {
    const float dx = xs[i] - tx, dy = ys[i] - ty;
    float gx = ((a00 * dx + a01 * dy) - x0) * inv_resolution_;
    float gy = ((a10 * dx + a11 * dy) - y0) * inv_resolution_;
    gx = gx < 0.f ? 0.f : (gx > max_gx_ ? max_gx_ : gx);
    gy = gy < 0.f ? 0.f : (gy > max_gy_ ? max_gy_ : gy);
    partial[i & 3] += ws[i] * grid[static_cast<std::size_t>(static_cast<int>(gy)) * nx_ + static_cast<int>(gx)];
  }
  return (static_cast<double>(partial[0]) + partial[1]) + (static_cast<double>(partial[2]) + partial[3]);
}

double PrecomputedField::WeightedSum(const float* xs, const float* ys, const float* ws, std::size_t n, float a00,
                                     float a01, float a10, float a11, float tx, float ty, Visibility vis) const {
  if (nearest_) return WeightedSumNearest(xs, ys, ws, n, a00, a01, a10, a11, tx, ty, vis);
  std::size_t i = 0;
  float partial[4] = {0.f, 0.f, 0.f, 0.f};
#if defined(__SSE2__)
  // The same float operations as Lookup, lane by lane; the four lanes are summed in a fixed
  // order, so the result is deterministic.
  const float* grid = grids_[vis].data();
  const GridCoordinates4 to_grid(a00, a01, a10, a11, tx, ty, x0_, y0_, inv_resolution_, max_gx_, max_gy_);
  __m128 acc = _mm_setzero_ps();
  alignas(16) float fx_lane[4];
  alignas(16) std::int32_t ix[4], iy[4];
  for (; i + 4 <= n; i += 4) {
    __m128 gx, gy;
    to_grid(xs + i, ys + i, &gx, &gy);
    const __m128i jx = _mm_cvttps_epi32(gx), jy = _mm_cvttps_epi32(gy);
    const __m128 fx = _mm_sub_ps(gx, _mm_cvtepi32_ps(jx));
    const __m128 fy = _mm_sub_ps(gy, _mm_cvtepi32_ps(jy));
    _mm_store_si128(reinterpret_cast<__m128i*>(ix), jx);
    _mm_store_si128(reinterpret_cast<__m128i*>(iy), jy);
    _mm_store_ps(fx_lane, fx);
    alignas(16) float v00[4], v01[4], v10[4], v11[4];
    for (int k = 0; k < 4; ++k) {
      const float* r0 = grid + static_cast<std::size_t>(iy[k]) * nx_ + ix[k];
      v00[k] = r0[0];
      v01[k] = r0[1];
      v10[k] = r0[nx_];
      v11[k] = r0[nx_ + 1];
    }
    const __m128 c00 = _mm_load_ps(v00), c01 = _mm_load_ps(v01), c10 = _mm_load_ps(v10), c11 = _mm_load_ps(v11);
    const __m128 a = _mm_add_ps(c00, _mm_mul_ps(fx, _mm_sub_ps(c01, c00)));
    const __m128 b = _mm_add_ps(c10, _mm_mul_ps(fx, _mm_sub_ps(c11, c10)));
    const __m128 v = _mm_add_ps(a, _mm_mul_ps(fy, _mm_sub_ps(b, a)));
    acc = _mm_add_ps(acc, _mm_mul_ps(_mm_loadu_ps(ws + i), v));
  }
  _mm_storeu_ps(partial, acc);
#endif
  for (; i < n; ++i) {
    const float dx = xs[i] - tx, dy = ys[i] - ty;
    partial[i & 3] += ws[i] * Lookup(a00 * dx + a01 * dy, a10 * dx + a11 * dy, vis);
  }
  return (static_cast<double>(partial[0]) + partial[1]) + (static_cast<double>(partial[2]) + partial[3]);
}

}  // namespace velopose::estimator
